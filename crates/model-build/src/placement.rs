//! Random sequential addition: particles placed uniformly at random in a periodic box, each
//! kept only if it is at least a minimum separation from every one placed before (minimum
//! image), found on a grid of cells of at least that separation.

use crate::random::uniform;
use rand_chacha::ChaCha8Rng;

/// Placement gave up: too many attempts for the particles wanted.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlacementError {
    /// Placed so far.
    pub placed: usize,
    /// Wanted.
    pub wanted: usize,
    /// Attempts made.
    pub attempts: u64,
}

/// Places `n` particles in the periodic box `box_lengths`, at least `min_separation` apart,
/// drawing from `r`; `cells` is the grid per axis, each cell's edge at least the separation
/// (so that the 27 cells around a trial point hold every particle that could be too close).
/// Gives up after 1000 attempts per particle.
pub fn place(
    r: &mut ChaCha8Rng,
    box_lengths: [f64; 3],
    min_separation: f64,
    cells: [usize; 3],
    n: usize,
) -> Result<Vec<[f64; 3]>, PlacementError> {
    let l = box_lengths;
    let d = min_separation;
    let ncell = cells[0] * cells[1] * cells[2];
    let mut grid: Vec<Vec<u32>> = vec![Vec::new(); ncell];
    let mut x: Vec<[f64; 3]> = Vec::with_capacity(n);
    let cell_of = |p: &[f64; 3]| -> [usize; 3] {
        [0, 1, 2].map(|k| ((p[k] / l[k] * cells[k] as f64) as usize).min(cells[k] - 1))
    };
    let max_attempts = 1000 * n as u64 + 1000;
    let mut attempts = 0u64;
    while x.len() < n {
        attempts += 1;
        if attempts > max_attempts {
            return Err(PlacementError {
                placed: x.len(),
                wanted: n,
                attempts,
            });
        }
        let p = [uniform(r) * l[0], uniform(r) * l[1], uniform(r) * l[2]];
        let c = cell_of(&p);
        let mut ok = true;
        'search: for dz in -1i64..=1 {
            for dy in -1i64..=1 {
                for dx in -1i64..=1 {
                    let q = [
                        (c[0] as i64 + dx).rem_euclid(cells[0] as i64) as usize,
                        (c[1] as i64 + dy).rem_euclid(cells[1] as i64) as usize,
                        (c[2] as i64 + dz).rem_euclid(cells[2] as i64) as usize,
                    ];
                    for &j in &grid[q[0] + cells[0] * (q[1] + cells[1] * q[2])] {
                        let o = x[j as usize];
                        let mut r2 = 0.0;
                        for k in 0..3 {
                            let mut dk = p[k] - o[k];
                            dk -= l[k] * (dk / l[k]).round();
                            r2 += dk * dk;
                        }
                        if r2 < d * d {
                            ok = false;
                            break 'search;
                        }
                    }
                }
            }
        }
        if ok {
            grid[c[0] + cells[0] * (c[1] + cells[1] * c[2])].push(x.len() as u32);
            x.push(p);
        }
    }
    Ok(x)
}
