//! The seeds of the experiment's random draws (randomised calibration, sweeps, re-splits):
//! each a stable hash of the experiment's seed and of what it draws for, so that a draw does
//! not depend on the thread, the shard or the order of the work.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use benchmark::describe::Setting;
use benchmark::seed::stable_hash;

/// The seed of `what` for `method` on the rows of `setting`.
pub(crate) fn seed_for(seed: u64, what: &str, method: &str, setting: Setting) -> u64 {
    seed_for_group(seed, what, method, setting.name())
}

/// The seed of `what` for `method` in a group of rows named `group` (a setting's name, or
/// [`crate::report::POOLED`]).
pub(crate) fn seed_for_group(seed: u64, what: &str, method: &str, group: &str) -> u64 {
    stable_hash(&[
        &seed.to_le_bytes(),
        what.as_bytes(),
        method.as_bytes(),
        group.as_bytes(),
    ])
}

/// The generator of `what` for `method` on the rows of `setting`.
pub(crate) fn rng_for(seed: u64, what: &str, method: &str, setting: Setting) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed_for(seed, what, method, setting))
}
