//! Fuzzes the experiment's configuration reader (`swpc experiment --config`): see
//! `swpc_fuzz::config` for the property.

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| swpc_fuzz::config(data));
