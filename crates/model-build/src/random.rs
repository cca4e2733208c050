//! Seeded random streams for builds: ChaCha8 keyed by (seed, purpose), so that a spec and seed
//! give the same built system on every machine, and each use of randomness in a build (where
//! particles go, how fast they move) draws from its own stream.

use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};

/// The purpose of the stream that places particles.
pub const PLACEMENT: u64 = 1;
/// The purpose of the stream that draws initial velocities.
pub const VELOCITIES: u64 = 2;

/// The stream of `seed` for `purpose`.
pub fn stream(seed: u64, purpose: u64) -> ChaCha8Rng {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    key[8..16].copy_from_slice(&purpose.to_le_bytes());
    key[16..].copy_from_slice(b"somersault build");
    ChaCha8Rng::from_seed(key)
}

/// A uniform number in [0, 1) from the top 53 bits of the next word.
pub fn uniform(r: &mut ChaCha8Rng) -> f64 {
    (r.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}
