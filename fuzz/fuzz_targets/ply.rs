//! Fuzzes the region mesh (PLY) reader: any input gives a value or an error, never a panic,
//! and what is read writes back unchanged (see `swpc_fuzz::ply`).

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| swpc_fuzz::ply(data));
