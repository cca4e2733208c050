//! Fuzz target: arbitrary bytes as a network file must give a network or an error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = network::file::from_bytes(data, "fuzz.net");
});
