//! Fuzz target: arbitrary bytes as an MCAP trajectory must be read (recovering what it can) or
//! refused with an error, never a panic, by every model's reader and by the listing of any
//! model's channels.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = hydra::record::read_bytes(data, "fuzz.mcap");
    let _ = micelle::record::read_bytes(data, "fuzz.mcap");
    let _ = record::reader::list_bytes(data, "fuzz.mcap");
});
