//! Fuzz target: arbitrary bytes as an MCAP trajectory must be read (recovering what it can) or
//! refused with an error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = hydra::record::read_bytes(data, "fuzz.mcap");
});
