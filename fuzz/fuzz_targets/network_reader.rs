//! Fuzz target: arbitrary bytes as a network file must give a network or an error, never a
//! panic; and the same bytes as the payload of a correctly sealed file (past the checksum, so
//! that the decoder and the validation see them).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = hydra::network::file::from_bytes(data, "fuzz.net");
    let sealed = network::frame::seal(
        &hydra::network::file::MAGIC,
        hydra::network::file::FORMAT_VERSION,
        data,
    );
    let _ = hydra::network::file::from_bytes(&sealed, "fuzz.net");
});
