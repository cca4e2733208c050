//! Verlet neighbour lists built from a cell list.
//!
//! The list holds, for every particle i, every other particle j within r_c(t_i, t_j) + skin
//! (each type pair has its own cut-off), sorted by index. It stays valid until some particle
//! has moved more than skin/2 since the build (then no pair can have crossed from beyond its
//! list radius to within its cut-off). Building bins the particles into cells of side ≥ the
//! largest list radius (a counting sort), then scans the 27 cells around each particle, in
//! parallel. Storage is a fixed stride per particle, grown only when a particle has more
//! neighbours than any before, so steady-state rebuilds do not allocate.
//!
//! Each entry also stores the periodic image of j that is nearest to i at build time (a code
//! of 5 bits for the 27 image shifts, above the 27-bit index), so the force loop computes
//! x_i − x_j − shift without any minimum-image branches, and positions need folding back into
//! the box only when the list is rebuilt. Each row is sorted by (type, index), so the force
//! loop runs one segment per type with one potential and no per-pair type look-up.

use crate::Vec3;
use crate::simbox::SimBox;
use rayon::prelude::*;

/// A full (both directions) neighbour list.
#[derive(Debug, Clone)]
pub struct NeighbourList {
    /// r_c + skin.
    pub list_radius: f64,
    /// Skin \[length\].
    pub skin: f64,
    stride: usize,
    /// Per particle and type, the end of that type's segment in the row (rows are sorted by
    /// (type, index)); the last one is the row length.
    ends: Vec<u32>,
    neighbours: Vec<u32>,
    reference: Vec<Vec3>,
    cell_of: Vec<u32>,
    cell_start: Vec<u32>,
    cell_members: Vec<u32>,
    cell_fill: Vec<u32>,
    cells: [usize; 3],
    builds: u64,
    n_types: usize,
    radius2: Vec<f64>,
    shifts: [Vec3; 27],
}

/// Bits of an entry that hold the particle index.
pub const INDEX_BITS: u32 = 27;
/// Mask of the particle index in an entry.
pub const INDEX_MASK: u32 = (1 << INDEX_BITS) - 1;

/// The code of image shift (sx, sy, sz) ∈ {−1, 0, 1}³.
#[inline]
fn shift_code(s: [i64; 3]) -> u32 {
    ((s[0] + 1) + 3 * (s[1] + 1) + 9 * (s[2] + 1)) as u32
}

impl NeighbourList {
    /// An empty list for `n_types` particle types with cut-offs `cutoffs[a * n_types + b]`
    /// and `skin`.
    pub fn new(cutoffs: &[f64], n_types: usize, skin: f64) -> Self {
        let cutoff = cutoffs.iter().copied().fold(0.0, f64::max);
        Self {
            n_types,
            radius2: cutoffs.iter().map(|c| (c + skin) * (c + skin)).collect(),
            shifts: [[0.0; 3]; 27],
            list_radius: cutoff + skin,
            skin,
            stride: 64,
            ends: Vec::new(),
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

    /// Sets the build counter (when continuing a run).
    pub fn set_builds(&mut self, builds: u64) {
        self.builds = builds;
    }

    /// The positions the list was last built from.
    pub fn reference(&self) -> &[Vec3] {
        &self.reference
    }

    /// The image shift of entry code `code`: the separation is x_i − x_j − shift.
    #[inline(always)]
    pub fn shift(&self, code: u32) -> &Vec3 {
        &self.shifts[code as usize]
    }

    /// The entries of particle `i` (index in the low [`INDEX_BITS`] bits, shift code above),
    /// in increasing index order.
    #[inline(always)]
    pub fn of(&self, i: usize) -> &[u32] {
        let start = i * self.stride;
        &self.neighbours[start..start + self.ends[(i + 1) * self.n_types - 1] as usize]
    }

    /// The entries of particle `i` whose particle has type `t`, in increasing index order.
    #[inline(always)]
    pub fn of_type(&self, i: usize, t: usize) -> &[u32] {
        let start = i * self.stride;
        let row = &self.ends[i * self.n_types..(i + 1) * self.n_types];
        let from = if t == 0 { 0 } else { row[t - 1] as usize };
        &self.neighbours[start + from..start + row[t] as usize]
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
    pub fn update(&mut self, x: &[Vec3], types: &[u8], bx: &SimBox) -> bool {
        if self.stale(x, bx) {
            self.build(x, types, bx);
            true
        } else {
            false
        }
    }

    /// Builds the list for positions `x`, which must lie in the box along periodic axes (fold
    /// them first with [`SimBox::wrap`]).
    pub fn build(&mut self, x: &[Vec3], types: &[u8], bx: &SimBox) {
        let n = x.len();
        for (code, s) in self.shifts.iter_mut().enumerate() {
            let c = [code % 3, (code / 3) % 3, code / 9].map(|k| k as f64 - 1.0);
            *s = [0, 1, 2].map(|k| c[k] * bx.lengths[k]);
        }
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
        self.ends.resize(n * self.n_types, 0);
        loop {
            self.neighbours.resize(n * self.stride, 0);
            let stride = self.stride;
            let (cells, cell_of, cell_start, cell_members) = (
                self.cells,
                &self.cell_of,
                &self.cell_start,
                &self.cell_members,
            );
            let (radius2, n_types) = (&self.radius2, self.n_types);
            let most = self
                .neighbours
                .par_chunks_mut(stride)
                .zip(self.ends.par_chunks_mut(n_types))
                .enumerate()
                .map(|(i, (row, ends))| {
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
                        let row_radius2 = &radius2[types[i] as usize * n_types..];
                        for &j in members {
                            if j as usize == i {
                                continue;
                            }
                            let (xi, xj) = (&x[i], &x[j as usize]);
                            // positions lie within the box at build time: one image shift
                            // at most per axis (comparisons, not `round`, which is a library
                            // call on baseline x86-64)
                            let mut s = [0i64; 3];
                            let mut d2 = 0.0;
                            for k in 0..3 {
                                let mut d = xi[k] - xj[k];
                                if bx.periodic[k] {
                                    let l = bx.lengths[k];
                                    if d > 0.5 * l {
                                        s[k] = 1;
                                        d -= l;
                                    } else if d < -0.5 * l {
                                        s[k] = -1;
                                        d += l;
                                    }
                                }
                                d2 += d * d;
                            }
                            if d2 < row_radius2[types[j as usize] as usize] {
                                if m < stride {
                                    row[m] = j | (shift_code(s) << INDEX_BITS);
                                }
                                m += 1;
                            }
                        }
                    });
                    if m <= stride {
                        // by type, then index: the force loop runs one segment per type
                        row[..m].sort_unstable_by_key(|e| {
                            let j = e & INDEX_MASK;
                            (types[j as usize], j)
                        });
                        let mut at = 0;
                        for (t, end) in ends.iter_mut().enumerate() {
                            while at < m && types[(row[at] & INDEX_MASK) as usize] as usize == t {
                                at += 1;
                            }
                            *end = at as u32;
                        }
                    }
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
        let mut q = *p;
        bx.wrap(&mut q);
        for k in 0..3 {
            let n = self.cells[k];
            let f = (q[k] / bx.lengths[k] * n as f64).floor();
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
