//! Verlet neighbour lists built from a cell list.
//!
//! The list holds, for every particle, every other particle within r_list = r_c + skin, sorted
//! by index. It stays valid until some particle has moved more than skin/2 since the build
//! (then no pair can have crossed from beyond r_list to within r_c). Building bins the
//! particles into cells of side ≥ r_list (a counting sort), then scans the 27 cells around each
//! particle, in parallel. Storage is a fixed stride per particle, grown only when a particle has
//! more neighbours than any before, so steady-state rebuilds do not allocate.

use crate::Vec3;
use crate::simbox::SimBox;
use rayon::prelude::*;

/// A full (both directions) neighbour list.
#[derive(Debug, Clone)]
pub struct NeighbourList {
    /// r_c + skin.
    pub list_radius: f64,
    /// Skin [length].
    pub skin: f64,
    stride: usize,
    counts: Vec<u32>,
    neighbours: Vec<u32>,
    reference: Vec<Vec3>,
    cell_of: Vec<u32>,
    cell_start: Vec<u32>,
    cell_members: Vec<u32>,
    cell_fill: Vec<u32>,
    cells: [usize; 3],
    builds: u64,
}

impl NeighbourList {
    /// An empty list for interaction range `cutoff` and `skin`.
    pub fn new(cutoff: f64, skin: f64) -> Self {
        Self {
            list_radius: cutoff + skin,
            skin,
            stride: 64,
            counts: Vec::new(),
            neighbours: Vec::new(),
            reference: Vec::new(),
            cell_of: Vec::new(),
            cell_start: Vec::new(),
            cell_members: Vec::new(),
            cell_fill: Vec::new(),
            cells: [0; 3],
            builds: 0,
        }
    }

    /// How many times the list was built.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// The neighbours of particle `i`, in increasing index order.
    #[inline(always)]
    pub fn of(&self, i: usize) -> &[u32] {
        let start = i * self.stride;
        &self.neighbours[start..start + self.counts[i] as usize]
    }

    /// True when the list must be rebuilt for positions `x`.
    pub fn stale(&self, x: &[Vec3], bx: &SimBox) -> bool {
        if self.reference.len() != x.len() {
            return true;
        }
        let limit = 0.25 * self.skin * self.skin;
        x.par_iter().zip(self.reference.par_iter()).any(|(a, b)| {
            let d = bx.delta(a, b);
            let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            // NaN positions also force a rebuild; the integrator reports them
            d2.is_nan() || d2 > limit
        })
    }

    /// Rebuilds the list if it is stale; returns whether it did.
    pub fn update(&mut self, x: &[Vec3], bx: &SimBox) -> bool {
        if self.stale(x, bx) {
            self.build(x, bx);
            true
        } else {
            false
        }
    }

    /// Builds the list for positions `x` (wrapped into the box along periodic axes).
    pub fn build(&mut self, x: &[Vec3], bx: &SimBox) {
        let n = x.len();
        self.builds += 1;
        self.reference.clear();
        self.reference.extend_from_slice(x);
        for k in 0..3 {
            self.cells[k] = ((bx.lengths[k] / self.list_radius).floor() as usize).max(1);
        }
        let [cx, cy, cz] = self.cells;
        let ncells = cx * cy * cz;
        // counting sort of particles into cells
        self.cell_of.resize(n, 0);
        self.cell_start.clear();
        self.cell_start.resize(ncells + 1, 0);
        for (i, p) in x.iter().enumerate() {
            let c = self.cell_index(p, bx);
            self.cell_of[i] = c as u32;
            self.cell_start[c + 1] += 1;
        }
        for c in 0..ncells {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.cell_members.resize(n, 0);
        self.cell_fill.clear();
        self.cell_fill.extend_from_slice(&self.cell_start);
        for i in 0..n {
            let c = self.cell_of[i] as usize;
            self.cell_members[self.cell_fill[c] as usize] = i as u32;
            self.cell_fill[c] += 1;
        }
        self.counts.resize(n, 0);
        loop {
            self.neighbours.resize(n * self.stride, 0);
            let stride = self.stride;
            let r2max = self.list_radius * self.list_radius;
            let (cells, cell_of, cell_start, cell_members) = (
                self.cells,
                &self.cell_of,
                &self.cell_start,
                &self.cell_members,
            );
            let most = self
                .neighbours
                .par_chunks_mut(stride)
                .zip(self.counts.par_iter_mut())
                .enumerate()
                .map(|(i, (row, count))| {
                    let mut m = 0usize;
                    let c = cell_of[i] as usize;
                    let home = [
                        c % cells[0],
                        (c / cells[0]) % cells[1],
                        c / (cells[0] * cells[1]),
                    ];
                    for_each_adjacent(home, cells, bx, |cell| {
                        let members =
                            &cell_members[cell_start[cell] as usize..cell_start[cell + 1] as usize];
                        for &j in members {
                            if j as usize == i {
                                continue;
                            }
                            let d = bx.delta(&x[i], &x[j as usize]);
                            if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < r2max {
                                if m < stride {
                                    row[m] = j;
                                }
                                m += 1;
                            }
                        }
                    });
                    if m <= stride {
                        row[..m].sort_unstable();
                    }
                    *count = m.min(stride) as u32;
                    m
                })
                .max()
                .unwrap_or(0);
            if most <= stride {
                break;
            }
            self.stride = most + most / 4 + 8;
        }
    }

    fn cell_index(&self, p: &Vec3, bx: &SimBox) -> usize {
        let mut idx = [0usize; 3];
        for k in 0..3 {
            let n = self.cells[k];
            let f = (p[k] / bx.lengths[k] * n as f64).floor();
            // out-of-box positions (non-periodic axes, or not yet wrapped) go to the edge cells;
            // NaN goes to cell 0 and is reported by the integrator
            idx[k] = if f >= n as f64 {
                n - 1
            } else if f > 0.0 {
                f as usize
            } else {
                0
            };
        }
        idx[0] + self.cells[0] * (idx[1] + self.cells[1] * idx[2])
    }
}

/// Calls `visit` once for each distinct cell adjacent to (or equal to) `home`.
#[inline]
fn for_each_adjacent(
    home: [usize; 3],
    cells: [usize; 3],
    bx: &SimBox,
    mut visit: impl FnMut(usize),
) {
    let mut seen = [usize::MAX; 27];
    let mut n_seen = 0;
    for dz in -1i64..=1 {
        let Some(z) = neighbour_cell(home[2], dz, cells[2], bx.periodic[2]) else {
            continue;
        };
        for dy in -1i64..=1 {
            let Some(y) = neighbour_cell(home[1], dy, cells[1], bx.periodic[1]) else {
                continue;
            };
            for dx in -1i64..=1 {
                let Some(xc) = neighbour_cell(home[0], dx, cells[0], bx.periodic[0]) else {
                    continue;
                };
                let cell = xc + cells[0] * (y + cells[1] * z);
                // with fewer than three cells along an axis, neighbours repeat
                if seen[..n_seen].contains(&cell) {
                    continue;
                }
                seen[n_seen] = cell;
                n_seen += 1;
                visit(cell);
            }
        }
    }
}

#[inline]
fn neighbour_cell(home: usize, delta: i64, n: usize, periodic: bool) -> Option<usize> {
    let c = home as i64 + delta;
    if (0..n as i64).contains(&c) {
        Some(c as usize)
    } else if periodic {
        Some(c.rem_euclid(n as i64) as usize)
    } else {
        None
    }
}
