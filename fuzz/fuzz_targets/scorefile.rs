//! Fuzzes the score-file reader (`swpc conformal`'s JSON Lines input): see
//! `swpc_fuzz::scorefile` for the property.

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| swpc_fuzz::scorefile(data));
