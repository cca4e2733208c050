//! Counter-addressed Gaussian noise.
//!
//! The three normal numbers of particle `i` at step `n` are a function of (seed, n, i) only:
//! ChaCha8 keyed by the seed, stream `n`, words from `8 i` on (four 64-bit words per particle,
//! two Box–Muller pairs, the fourth number unused). A thread that handles particles `a..b`
//! opens one stream at `a` and reads on, so the numbers do not depend on how the particles are
//! split between threads, and a resumed run draws exactly what an uninterrupted one would.

use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};

/// 64-bit words consumed per particle and step.
const WORDS_PER_PARTICLE: u128 = 8;

/// The noise of one run.
#[derive(Debug, Clone)]
pub struct NoiseSource {
    key: [u8; 32],
}

impl NoiseSource {
    /// Noise for `seed`; `purpose` separates independent uses of one seed.
    pub fn new(seed: u64, purpose: u64) -> Self {
        let mut key = [0u8; 32];
        key[..8].copy_from_slice(&seed.to_le_bytes());
        key[8..16].copy_from_slice(&purpose.to_le_bytes());
        key[16..].copy_from_slice(b"somersault noise");
        Self { key }
    }

    /// The numbers of step `step`, starting at particle `first`.
    pub fn stream(&self, step: u64, first: usize) -> NoiseStream {
        let mut rng = ChaCha8Rng::from_seed(self.key);
        rng.set_stream(step);
        rng.set_word_pos(first as u128 * WORDS_PER_PARTICLE);
        NoiseStream(rng)
    }
}

/// Sequential access to the numbers of consecutive particles.
pub struct NoiseStream(ChaCha8Rng);

impl NoiseStream {
    /// Three independent standard normal numbers for the next particle.
    #[inline]
    pub fn normal3(&mut self) -> [f64; 3] {
        let (a, b) = box_muller(self.0.next_u64(), self.0.next_u64());
        let (c, _) = box_muller(self.0.next_u64(), self.0.next_u64());
        [a, b, c]
    }
}

/// Two standard normal numbers from two uniform 64-bit words.
#[inline]
fn box_muller(u: u64, v: u64) -> (f64, f64) {
    const SCALE: f64 = 1.0 / (1u64 << 53) as f64;
    // (0, 1]: the logarithm stays finite
    let u1 = ((u >> 11) + 1) as f64 * SCALE;
    let u2 = (v >> 11) as f64 * SCALE;
    let r = (-2.0 * u1.ln()).sqrt();
    let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
    (r * c, r * s)
}
