//! Dissipation beyond the per-bead isotropic Stokes drag of eq. 2.17, integrated by splitting:
//! Kelvin–Voigt dashpots in parallel with springs, and anisotropic (resistive-force) drag.
//!
//! # The forces
//! - **Dashpot** on the pair (i, j), direction r̂ = (x_i − x_j)/|x_i − x_j|, relative normal
//!   velocity u = (v_i − v_j)·r̂: F_i = −η u r̂, F_j = +η u r̂ (η in su of force per velocity).
//!   It conserves momentum and dissipates the power η u².
//! - **Anisotropic drag** on bead i with the local tube axis t̂ (ring centroids of the rings
//!   before and after the bead's ring; one-sided at the ends): F = −γ_t (v·t̂) t̂ − γ_n (v − (v·t̂) t̂),
//!   dissipating γ_t (v·t̂)² + γ_n |v − (v·t̂) t̂|².
//!
//! # The scheme (a Shardlow-type splitting)
//! With the positions held fixed, each of these forces is a linear decay of one velocity
//! component that has an exact solution:
//! - a dashpot: du/dt = −η w u with w = 1/m_i + 1/m_j (0 for an anchored bead), so over τ
//!   u → u e^{−η w τ}; the impulse μ (u − u e^{−η w τ}) (μ = 1/w) goes to i and j along r̂;
//! - a bead's drag: v·t̂ → (v·t̂) e^{−γ_t τ/m} and the normal part decays with e^{−γ_n τ/m}.
//!
//! A step of the integrator is D(Δt/2) ∘ V(Δt) ∘ D(Δt/2)ᵀ: a forward sweep of these exact
//! sub-flows over Δt/2 (per-bead drag, then the dashpots in list order) at x_n, the damped
//! velocity Verlet step V of the conservative forces (and of the isotropic drag it already
//! has), and the backward sweep (dashpots in reverse order, then the per-bead drag) at x_{n+1}.
//! Every sub-flow is exact, hence unconditionally stable whatever η Δt/m; the sub-flows of
//! different pairs do not commute, but the backward sweep is the adjoint of the forward one, so
//! the composition is symmetric and the step is second order (tested on the analytic
//! spring–dashpot oscillator, `tests/physics.rs`). Each sweep conserves momentum (a dashpot's
//! impulses are equal and opposite) and only removes kinetic energy, which it counts
//! ([`Dissipation::dissipated`]) for the energy bookkeeping.
//!
//! Architecture invariant: no I/O; the per-step sweeps do not allocate.

use crate::Vec3;

/// A dashpot between two beads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dashpot {
    /// First bead.
    pub i: u32,
    /// Second bead.
    pub j: u32,
    /// Coefficient η \[su: force per velocity\].
    pub eta: f64,
}

/// Anisotropic drag on beads arranged in rings along a tube.
#[derive(Debug, Clone, PartialEq)]
pub struct AxialDrag {
    /// Beads per ring (bead b is in ring b / ring_size).
    pub ring_size: usize,
    /// Drag along the local axis γ_t, per bead \[su\].
    pub tangential: Vec<f64>,
    /// Drag normal to the local axis γ_n, per bead \[su\].
    pub normal: Vec<f64>,
}

/// Precomputed per-pair update of one half-step sweep.
#[derive(Debug, Clone, Copy)]
struct PairUpdate {
    i: usize,
    j: usize,
    /// (1 − e^{−ηwτ}) (1/m_i)/w and the same with 1/m_j.
    a_i: f64,
    a_j: f64,
    /// ½ μ (1 − e^{−2ηwτ}): the kinetic energy removed per unit u².
    loss: f64,
}

/// The dissipative sub-flows of one run and their half-step coefficients.
#[derive(Debug, Clone)]
pub struct Dissipation {
    dashpots: Vec<Dashpot>,
    axial: Option<AxialDrag>,
    pairs: Vec<PairUpdate>,
    /// Per bead: (e^{−γ_t τ/m}, e^{−γ_n τ/m}); (1, 1) for anchored beads.
    bead_decay: Vec<[f64; 4]>,
    mass: Vec<f64>,
    tau: f64,
    /// Ring centroids (a work array of the sweeps).
    centroids: Vec<Vec3>,
    /// The tube axis at each ring (a work array of the drag sweep, from `centroids`).
    axes: Vec<Vec3>,
    /// Unit vector r̂ of every dashpot at the positions `normals_at` (the backward sweep of a
    /// step and the forward sweep of the next run at the same positions: computed once).
    normals: Vec<Vec3>,
    /// Work array of `update_normals`: |r|² of each dashpot, then 1/|r| (0 for |r| = 0).
    inverse_lengths: Vec<f64>,
    normals_at: Vec<Vec3>,
    dissipated: f64,
}

impl Dissipation {
    /// Dashpots and optional anisotropic drag for beads of these masses (anchored beads do not
    /// move: their inverse mass counts as 0).
    pub fn new(
        dashpots: Vec<Dashpot>,
        axial: Option<AxialDrag>,
        mass: &[f64],
        anchored: &[bool],
    ) -> Self {
        let mass = mass
            .iter()
            .zip(anchored)
            .map(|(&m, &a)| if a { f64::INFINITY } else { m })
            .collect();
        let rings = axial
            .as_ref()
            .map_or(0, |a| anchored.len() / a.ring_size.max(1));
        let dashpots = colour_order(dashpots, anchored.len());
        Self {
            dashpots,
            axial,
            pairs: Vec::new(),
            bead_decay: Vec::new(),
            mass,
            tau: f64::NAN,
            centroids: vec![[0.0; 3]; rings],
            axes: vec![[0.0; 3]; rings],
            normals: Vec::new(),
            inverse_lengths: Vec::new(),
            normals_at: Vec::new(),
            dissipated: 0.0,
        }
    }

    /// Holds these beads fixed from now on (infinite mass in the sweeps), as the integrator's
    /// [`crate::verlet::DampedVerlet::set_frozen`] does: a bead held only for a while (the basal
    /// ring while the pose relaxes) must get no velocity from a dashpot either.
    pub fn set_anchored(&mut self, mass: &[f64], anchored: &[bool]) {
        self.mass = mass
            .iter()
            .zip(anchored)
            .map(|(&m, &a)| if a { f64::INFINITY } else { m })
            .collect();
        self.tau = f64::NAN;
    }

    /// True when there is nothing to do.
    pub fn is_empty(&self) -> bool {
        self.dashpots.is_empty() && self.axial.is_none()
    }

    /// The dashpots.
    pub fn dashpots(&self) -> &[Dashpot] {
        &self.dashpots
    }

    /// The anisotropic drag, if any.
    pub fn axial(&self) -> Option<&AxialDrag> {
        self.axial.as_ref()
    }

    /// Kinetic energy removed by the sweeps so far \[su\].
    pub fn dissipated(&self) -> f64 {
        self.dissipated
    }

    /// Computes the coefficients of a sweep over `tau` (half the time step).
    fn prepare(&mut self, tau: f64) {
        if self.tau == tau {
            return;
        }
        self.tau = tau;
        let inv = |m: f64| if m.is_finite() { 1.0 / m } else { 0.0 };
        self.pairs = self
            .dashpots
            .iter()
            .map(|d| {
                let (i, j) = (d.i as usize, d.j as usize);
                let (wi, wj) = (inv(self.mass[i]), inv(self.mass[j]));
                let w = wi + wj;
                if w == 0.0 || d.eta == 0.0 {
                    return PairUpdate {
                        i,
                        j,
                        a_i: 0.0,
                        a_j: 0.0,
                        loss: 0.0,
                    };
                }
                // 1 − e^{−x} without cancellation for small x
                let kept = -(-d.eta * w * tau).exp_m1();
                let kept2 = -(-2.0 * d.eta * w * tau).exp_m1();
                PairUpdate {
                    i,
                    j,
                    a_i: kept * wi / w,
                    a_j: kept * wj / w,
                    loss: 0.5 * kept2 / w,
                }
            })
            .collect();
        self.bead_decay = match &self.axial {
            Some(a) => self
                .mass
                .iter()
                .zip(a.tangential.iter().zip(&a.normal))
                .map(|(&m, (&gt, &gn))| {
                    if m.is_finite() {
                        // decay factors e^{−γτ/m} and the energy they remove per unit v²,
                        // ½ m (1 − e^{−2γτ/m})
                        [
                            (-gt * tau / m).exp(),
                            (-gn * tau / m).exp(),
                            -0.5 * m * (-2.0 * gt * tau / m).exp_m1(),
                            -0.5 * m * (-2.0 * gn * tau / m).exp_m1(),
                        ]
                    } else {
                        [1.0, 1.0, 0.0, 0.0]
                    }
                })
                .collect(),
            None => Vec::new(),
        };
    }

    /// The forward half-step sweep at positions `x` (before the Verlet step): per-bead drag,
    /// then the dashpots in list order.
    pub fn forward(&mut self, x: &[Vec3], v: &mut [Vec3], dt: f64) {
        self.prepare(0.5 * dt);
        let mut lost = self.drag_sweep(x, v);
        self.update_normals(x);
        let mut sums = [0.0; 4];
        for (k, (p, n)) in self.pairs.iter().zip(&self.normals).enumerate() {
            sums[k & 3] += pair_update(p, *n, v);
        }
        lost += (sums[0] + sums[1]) + (sums[2] + sums[3]);
        self.dissipated += lost;
    }

    /// r̂ of every dashpot at `x`, unless they are those of the same positions already: the
    /// same arithmetic either way, so the same bits.
    fn update_normals(&mut self, x: &[Vec3]) {
        if self.normals.len() == self.pairs.len() && self.normals_at == x {
            return;
        }
        // r̂ = r · (1/√|r|²), or 0, in three passes so that the square roots and
        // divisions run in vector lanes (the bits are those of the scalar form)
        self.normals.resize(self.pairs.len(), [0.0; 3]);
        self.inverse_lengths.resize(self.pairs.len(), 0.0);
        for ((p, n), r2) in self
            .pairs
            .iter()
            .zip(self.normals.iter_mut())
            .zip(self.inverse_lengths.iter_mut())
        {
            *n = sub(x[p.i], x[p.j]);
            *r2 = dot(*n, *n);
        }
        inverse_lengths(&mut self.inverse_lengths);
        for (n, inv) in self.normals.iter_mut().zip(&self.inverse_lengths) {
            *n = [n[0] * inv, n[1] * inv, n[2] * inv];
        }
        self.normals_at.clear();
        self.normals_at.extend_from_slice(x);
    }

    /// The backward half-step sweep at positions `x` (after the Verlet step): the dashpots in
    /// reverse order, then the per-bead drag.
    pub fn backward(&mut self, x: &[Vec3], v: &mut [Vec3], dt: f64) {
        self.prepare(0.5 * dt);
        self.update_normals(x);
        let mut sums = [0.0; 4];
        for (k, (p, n)) in self.pairs.iter().zip(&self.normals).enumerate().rev() {
            sums[k & 3] += pair_update(p, *n, v);
        }
        let lost = (sums[0] + sums[1]) + (sums[2] + sums[3]) + self.drag_sweep(x, v);
        self.dissipated += lost;
    }

    /// Applies the exact decay of the tangential and normal velocity of every bead.
    fn drag_sweep(&mut self, x: &[Vec3], v: &mut [Vec3]) -> f64 {
        let Some(axial) = &self.axial else {
            return 0.0;
        };
        let size = axial.ring_size;
        ring_centroids(x, size, &mut self.centroids);
        // the axis of each ring, once (a square root and a division), over the ring's centroids
        let rings = self.centroids.len();
        self.axes.resize(rings, [0.0; 3]);
        for r in 0..rings {
            self.axes[r] = tube_axis(&self.centroids, r);
        }
        // ring by ring (no index division per bead); the energy removed, 0.5 m (1 − e²) per
        // component, in four partial sums (no add chain through the loop)
        let mut sums = [0.0; 4];
        let rings_v = v
            .chunks_exact_mut(size)
            .zip(self.bead_decay.chunks_exact(size));
        for ((ring, decays), t) in rings_v.zip(&self.axes) {
            for (k, (vb, decay)) in ring.iter_mut().zip(decays).enumerate() {
                let [et, en, lt, ln] = *decay;
                let along = vb[0] * t[0] + vb[1] * t[1] + vb[2] * t[2];
                let normal = [
                    vb[0] - along * t[0],
                    vb[1] - along * t[1],
                    vb[2] - along * t[2],
                ];
                let normal2 = normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2];
                for c in 0..3 {
                    vb[c] = en * normal[c] + et * along * t[c];
                }
                sums[k & 3] += lt * along * along + ln * normal2;
            }
        }
        (sums[0] + sums[1]) + (sums[2] + sums[3])
    }

    /// Instantaneous power of the dashpots Σ η ((v_i − v_j)·r̂)² at (x, v) \[su\].
    pub fn dashpot_power(&self, x: &[Vec3], v: &[Vec3]) -> f64 {
        self.dashpots
            .iter()
            .map(|d| {
                let (i, j) = (d.i as usize, d.j as usize);
                let r = sub(x[i], x[j]);
                let len = dot(r, r).sqrt();
                if len == 0.0 {
                    return 0.0;
                }
                let u = dot(sub(v[i], v[j]), r) / len;
                d.eta * u * u
            })
            .sum()
    }

    /// Instantaneous power of the anisotropic drag Σ γ_t (v·t̂)² + γ_n |v_⊥|² over free beads,
    /// or `None` without anisotropic drag.
    pub fn drag_power(&self, x: &[Vec3], v: &[Vec3]) -> Option<f64> {
        let axial = self.axial.as_ref()?;
        let size = axial.ring_size;
        let rings = self.centroids.len();
        let centroid = |r: usize| {
            let mut c = [0.0; 3];
            ring_centroids(
                &x[r * size..(r + 1) * size],
                size,
                std::slice::from_mut(&mut c),
            );
            c
        };
        let mut p = 0.0;
        for r in 0..rings {
            // the axis of tube_axis, from the rings before and after, without a work array
            let d = sub(
                centroid((r + 1).min(rings - 1)),
                centroid(r.saturating_sub(1)),
            );
            let len = dot(d, d).sqrt();
            let t = if len > 0.0 {
                d.map(|c| c / len)
            } else {
                [1.0, 0.0, 0.0]
            };
            for b in r * size..(r + 1) * size {
                if !self.mass[b].is_finite() {
                    continue;
                }
                let along = dot(v[b], t);
                let normal2 = (dot(v[b], v[b]) - along * along).max(0.0);
                p += axial.tangential[b] * along * along + axial.normal[b] * normal2;
            }
        }
        Some(p)
    }
}

/// The dashpots reordered by a greedy edge colouring: in list order, each joins the first
/// colour in which neither of its beads is used yet, and the colours follow one another. Two
/// neighbours in the sweep then rarely share a bead, so the processor overlaps their updates
/// instead of waiting for one's stored velocity to be loaded by the next. Any fixed order is
/// the same scheme (the sweep's order is part of it, the backward sweep reverses it).
fn colour_order(dashpots: Vec<Dashpot>, beads: usize) -> Vec<Dashpot> {
    let mut used: Vec<Vec<bool>> = Vec::new();
    let mut colours: Vec<Vec<Dashpot>> = Vec::new();
    for d in dashpots {
        let (i, j) = (d.i as usize, d.j as usize);
        if i >= beads || j >= beads {
            // left for the caller's checks; keep it, last
            colours.push(vec![d]);
            used.push(vec![true; beads]);
            continue;
        }
        let c = match used.iter().position(|u| !u[i] && !u[j]) {
            Some(c) => c,
            None => {
                used.push(vec![false; beads]);
                colours.push(Vec::new());
                used.len() - 1
            }
        };
        used[c][i] = true;
        used[c][j] = true;
        colours[c].push(d);
    }
    colours.into_iter().flatten().collect()
}

/// r / |r|, or zero for coincident beads (no direction: the dashpot does nothing).
/// |r|² → 1/|r| in place, 0 where |r| = 0 (r̂ = r/|r|, or 0 for coincident beads).
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
fn inverse_lengths(r2: &mut [f64]) {
    for v in r2.iter_mut() {
        let inv = 1.0 / v.sqrt();
        *v = if *v == 0.0 { 0.0 } else { inv };
    }
}

/// The exact update of one dashpot (unit vector `n`) over the sweep's τ; returns the kinetic
/// energy removed.
#[inline]
fn pair_update(p: &PairUpdate, n: Vec3, v: &mut [Vec3]) -> f64 {
    let u = dot(sub(v[p.i], v[p.j]), n);
    for k in 0..3 {
        v[p.i][k] -= p.a_i * u * n[k];
        v[p.j][k] += p.a_j * u * n[k];
    }
    p.loss * u * u
}

/// Mean position of each ring of `size` beads.
fn ring_centroids(x: &[Vec3], size: usize, out: &mut [Vec3]) {
    for (r, c) in out.iter_mut().enumerate() {
        let ring = &x[r * size..(r + 1) * size];
        let mut s = [0.0; 3];
        for p in ring {
            for k in 0..3 {
                s[k] += p[k];
            }
        }
        *c = s.map(|v| v / size as f64);
    }
}

/// Unit tube axis at ring `r`: from the centroid before to the centroid after (one-sided at
/// the ends); the x axis if the rings coincide.
fn tube_axis(c: &[Vec3], r: usize) -> Vec3 {
    let last = c.len().saturating_sub(1);
    axis_between(c[r.saturating_sub(1)], c[(r + 1).min(last)])
}

/// Unit vector from centroid `a` to centroid `b`; the x axis if they coincide.
fn axis_between(a: Vec3, b: Vec3) -> Vec3 {
    let d = sub(b, a);
    let len = dot(d, d).sqrt();
    if len > 0.0 {
        d.map(|v| v / len)
    } else {
        [1.0, 0.0, 0.0]
    }
}

fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
