//! Seeds that depend on what they name, never on the platform, the Rust version, the thread or
//! the order of work: every draw of the benchmark (a person's words, an episode's randomised
//! set rule, the episodes drawn for a floor, the re-splits) is seeded from one of these.

/// FNV-1a over parts (each followed by a 0xff separator so that ("ab", "c") and ("a", "bc")
/// differ), finished with SplitMix64.
pub fn stable_hash(parts: &[&[u8]]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for part in parts {
        for &b in part.iter().chain(std::iter::once(&0xff)) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    splitmix64(h)
}

fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hashes_are_stable_and_separate_their_parts() {
        assert_ne!(stable_hash(&[b"ab", b"c"]), stable_hash(&[b"a", b"bc"]));
        // A fixed value (FNV-1a with a 0xff separator, then SplitMix64, computed by hand): a
        // change of the hash would silently change every experiment.
        assert_eq!(stable_hash(&[b"swpc"]), 0xbaaa_f45e_c876_6b0f);
    }
}
