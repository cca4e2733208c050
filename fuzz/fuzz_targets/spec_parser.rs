//! Fuzz target: arbitrary bytes as a Hydra spec (with and without a `--set` override) must give
//! a spec or an error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = hydra::spec::HydraSpec::from_toml(text, "fuzz.toml", &[]);
        let mid = (0..=text.len() / 2)
            .rev()
            .find(|&i| text.is_char_boundary(i))
            .unwrap_or(0);
        let (head, tail) = text.split_at(mid);
        let _ = hydra::spec::HydraSpec::from_toml(tail, "fuzz.toml", &[head.to_string()]);
    }
});
