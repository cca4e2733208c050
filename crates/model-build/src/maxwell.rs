//! Initial velocities from the Maxwell distribution at a temperature, with zero total momentum.

use crate::random::uniform;
use rand_chacha::ChaCha8Rng;

/// `n` velocities from the Maxwell distribution at k_BT = `kt` for particles of `mass`
/// (Box–Muller, from `r`), with the total momentum removed.
pub fn velocities(r: &mut ChaCha8Rng, n: usize, kt: f64, mass: f64) -> Vec<[f64; 3]> {
    let s = (kt / mass).sqrt();
    let mut normal = || {
        let u1 = 1.0 - uniform(r);
        let u2 = uniform(r);
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    };
    let mut v: Vec<[f64; 3]> = (0..n)
        .map(|_| [normal() * s, normal() * s, normal() * s])
        .collect();
    if n > 0 {
        let mut mean = [0.0; 3];
        for vi in &v {
            for k in 0..3 {
                mean[k] += vi[k] / n as f64;
            }
        }
        for vi in &mut v {
            for k in 0..3 {
                vi[k] -= mean[k];
            }
        }
    }
    v
}
