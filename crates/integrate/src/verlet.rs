//! Damped velocity Verlet (eq. 2.16–2.17, appendix B) with per-bead Stokes drag γ.
//!
//! Position update (eq. 2.16 with a_n including the drag, as appendix B's a(x_n, v_n)):
//!   x_{n+1} = x_n + Δt v_n + ½ Δt² (F_n − γ v_n)/m
//! Velocity update (trapezoidal rule for both F and the drag −γv, solved for v_{n+1}):
//!   v_{n+1} = [v_n (1 − Δt γ/2m) + Δt/2m (F_n + F_{n+1})] / (1 + Δt γ/2m)
//! where F_n is the conservative force at x_n. The thesis prints F_{n−1} + F_n (eq. 2.17 and
//! B.14); starting from B.5 (v_{n+1} = v_n + ½Δt[a_n + a_{n+1}]) the forces that appear are
//! those at x_n and x_{n+1}, so the printed indices are shifted by one. [`ForceIndices::AsPrinted`]
//! keeps the printed form for comparison: it lags the force by a step and is first order.
//! With γ = 0 the corrected scheme is the ordinary (symplectic, second-order) velocity Verlet.

use crate::columns::{
    ColumnsMut, all_finite, join_beads, join_beads_in, reborrow, split_beads, split_beads_in, view,
};
use crate::dissipation::Dissipation;
use crate::force::ForceSet;
use crate::layout::Staggered;
use crate::{State, Vec3};

/// The fewest steps a run takes on coordinate arrays ([`DampedVerlet::run_columns`]): shorter
/// runs stay per bead, where they do not pay for copying the state into columns and back.
pub const MIN_COLUMN_STEPS: u64 = 16;

/// How [`DampedVerlet::run_columns`] ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnRun {
    /// The target step was reached.
    Done,
    /// At a check step a position was not finite; the state is that step's.
    NotFinite,
    /// At a bounds check ([`BoundsCheck`]) a bead was beyond the bound or had a non-finite
    /// velocity; the state is that step's.
    OutOfBounds,
    /// Nothing was done: the run is too short, the scheme or coefficients are not the fast
    /// path's, columns are switched off, or a force has no column form.
    Unavailable,
}

/// The check of [`crate::VerletSim::check_bounds`] made inside a column run, so that a long
/// run need not leave its coordinate arrays for it: every bead within `radius` of the origin
/// with finite velocities (the same test, `blowup::within_bound`), at the steps
/// `origin + k · every` (k ≥ 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundsCheck {
    /// The bound on |x|.
    pub radius: f64,
    /// Steps between checks (at least 1).
    pub every: u64,
    /// The step the checks count from.
    pub origin: u64,
}

impl BoundsCheck {
    /// The first check step after `step`.
    fn next_after(&self, step: u64) -> u64 {
        let every = self.every.max(1);
        let done = step.saturating_sub(self.origin);
        self.origin + (done / every + 1) * every
    }

    fn due(&self, step: u64) -> bool {
        step > self.origin && (step - self.origin).is_multiple_of(self.every.max(1))
    }

    /// True when every bead of the columns passes.
    fn holds(&self, x: &ColumnsMut<'_>, v: &ColumnsMut<'_>) -> bool {
        let b2 = self.radius * self.radius;
        let n = x[0].len();
        (0..n).all(|i| {
            crate::blowup::within_bound(
                [x[0][i], x[1][i], x[2][i]],
                [v[0][i], v[1][i], v[2][i]],
                b2,
            )
        })
    }
}

pub use choices::ForceIndices;

/// The damped velocity Verlet integrator and its force buffers.
///
/// Per-bead coefficients are precomputed, so a step is two branch-free passes over the beads:
/// x += p_v·v + p_f·F with p_v = Δt(1 − Δtγ/2m), p_f = Δt²/2m, and
/// v ← q_v·v + q_f·(F_a + F_b) with q_v = (1 − c)/(1 + c), q_f = (Δt/2m)/(1 + c), c = Δtγ/2m.
/// Anchored beads have all four coefficients zero, which keeps x and v = 0 without a branch.
pub struct DampedVerlet {
    /// Time step Δt.
    pub dt: f64,
    /// Stability limit of the stiffest bead, used to explain blow-ups.
    pub stability_hint: f64,
    mass: Vec<f64>,
    gamma: Vec<f64>,
    frozen: Vec<bool>,
    variant: ForceIndices,
    coef: Vec<[f64; 4]>,
    coef_dt: f64,
    /// The coefficients shared by every free bead when all have the same mass and drag (the
    /// usual case): the passes then run over flat arrays, and anchored beads are put back.
    uniform: Option<[f64; 4]>,
    anchored: Vec<usize>,
    anchored_x: Vec<Vec3>,
    f_prev: Vec<Vec3>,
    f_now: Vec<Vec3>,
    f_new: Vec<Vec3>,
    /// Use coordinate arrays for long runs when every force can ([`DampedVerlet::run_columns`]);
    /// the results are the same bits either way. On by default.
    pub use_columns: bool,
    /// Positions, velocities and two force buffers as coordinate arrays (12 arrays).
    columns: Option<Staggered<12>>,
    /// The bead order of the columns during a run (`order[slot] = bead`, agreed with the
    /// forces), its inverse, and the anchored beads' slots.
    order: Vec<u32>,
    slot_of: Vec<u32>,
    anchored_slots: Vec<usize>,
    /// Dashpots and anisotropic drag, integrated by splitting around each step
    /// ([`crate::dissipation`]); `None` for the thesis's model.
    dissipation: Option<Dissipation>,
}

impl DampedVerlet {
    /// An integrator for beads of the given masses, drag coefficients and frozen flags.
    pub fn new(
        dt: f64,
        mass: Vec<f64>,
        gamma: Vec<f64>,
        frozen: Vec<bool>,
        variant: ForceIndices,
    ) -> Self {
        let n = mass.len();
        let mut out = Self {
            dt,
            stability_hint: f64::INFINITY,
            mass,
            gamma,
            frozen,
            variant,
            coef: Vec::new(),
            coef_dt: f64::NAN,
            uniform: None,
            anchored: Vec::new(),
            anchored_x: Vec::new(),
            f_prev: vec![[0.0; 3]; n],
            f_now: vec![[0.0; 3]; n],
            f_new: vec![[0.0; 3]; n],
            use_columns: true,
            columns: None,
            order: Vec::new(),
            slot_of: Vec::new(),
            anchored_slots: Vec::new(),
            dissipation: None,
        };
        out.update_coefficients();
        out
    }

    fn update_coefficients(&mut self) {
        let dt = self.dt;
        self.coef = self
            .mass
            .iter()
            .zip(&self.gamma)
            .zip(&self.frozen)
            .map(|((&m, &g), &frozen)| {
                if frozen {
                    return [0.0; 4];
                }
                let c = 0.5 * dt * g / m;
                [
                    dt * (1.0 - c),
                    0.5 * dt * dt / m,
                    (1.0 - c) / (1.0 + c),
                    0.5 * dt / m / (1.0 + c),
                ]
            })
            .collect();
        self.coef_dt = dt;
        self.anchored = self
            .frozen
            .iter()
            .enumerate()
            .filter(|(_, f)| **f)
            .map(|(i, _)| i)
            .collect();
        self.anchored_x = vec![[0.0; 3]; self.anchored.len()];
        let mut free = self
            .coef
            .iter()
            .zip(&self.frozen)
            .filter(|(_, f)| !**f)
            .map(|(c, _)| *c);
        let first = free.next();
        self.uniform = match first {
            Some(c) if free.all(|d| d == c) => Some(c),
            _ => None,
        };
    }

    /// Adds dissipative sub-flows (dashpots, anisotropic drag) to every step; an empty set is
    /// dropped. Runs with dissipation take the per-bead path.
    pub fn set_dissipation(&mut self, dissipation: Dissipation) {
        self.dissipation = (!dissipation.is_empty()).then_some(dissipation);
    }

    /// The dissipative sub-flows, if any.
    pub fn dissipation(&self) -> Option<&Dissipation> {
        self.dissipation.as_ref()
    }

    /// Evaluates the forces of the initial state (F_0, and F_{−1} = F_0).
    pub fn prime(&mut self, state: &State, forces: &mut ForceSet) {
        forces.compute(&state.x, &mut self.f_now);
        self.f_prev.copy_from_slice(&self.f_now);
    }

    /// Evaluates the forces of a restored state, with F_{n−1} as remembered (a checkpoint).
    pub fn prime_with_previous(&mut self, state: &State, forces: &mut ForceSet, previous: &[Vec3]) {
        forces.compute(&state.x, &mut self.f_now);
        if previous.len() == self.f_prev.len() {
            self.f_prev.copy_from_slice(previous);
        } else {
            self.f_prev.copy_from_slice(&self.f_now);
        }
    }

    /// Forces of the previous step F_{n−1}.
    pub fn previous_forces(&self) -> &[Vec3] {
        &self.f_prev
    }

    /// Conservative force on each bead at the current positions (after the last step).
    pub fn forces(&self) -> &[Vec3] {
        &self.f_now
    }

    /// Sets which beads are held fixed (their velocity is zeroed).
    pub fn set_frozen(&mut self, frozen: Vec<bool>, state: &mut State) {
        for (v, &f) in state.v.iter_mut().zip(&frozen) {
            if f {
                *v = [0.0; 3];
            }
        }
        self.frozen = frozen;
        if let Some(d) = &mut self.dissipation {
            d.set_anchored(&self.mass, &self.frozen);
        }
        self.update_coefficients();
    }

    /// Bead masses.
    pub fn masses(&self) -> &[f64] {
        &self.mass
    }

    /// Per-bead drag coefficients γ.
    pub fn drag(&self) -> &[f64] {
        &self.gamma
    }

    /// Kinetic energy of the free beads.
    pub fn kinetic_energy(&self, state: &State) -> f64 {
        state
            .v
            .iter()
            .zip(&self.mass)
            .zip(&self.frozen)
            .filter(|(_, f)| !**f)
            .map(|((v, m), _)| 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]))
            .sum()
    }

    /// `n` steps, the same bits as `n` calls of [`DampedVerlet::step`]. With the corrected
    /// scheme and uniform coefficients (the usual case) the velocity update of one step and
    /// the position update of the next run as one pass over the beads, which saves reading
    /// the velocities and forces a second time.
    pub fn steps(&mut self, state: &mut State, forces: &mut ForceSet, n: u64) {
        if self.coef_dt != self.dt {
            self.update_coefficients();
        }
        let plain = self.dissipation.is_none();
        let (Some(c), ForceIndices::Corrected, true, true) =
            (self.uniform, self.variant, n > 1, plain)
        else {
            for _ in 0..n {
                self.step(state, forces);
            }
            return;
        };
        self.remember_anchored(&state.x);
        advance_positions_uniform(&mut state.x, &state.v, &self.f_now, c);
        for k in 0..n {
            self.restore_anchored(&mut state.x);
            forces.compute(&state.x, &mut self.f_new);
            if k + 1 < n {
                advance_velocities_then_positions_uniform(
                    &mut state.x,
                    &mut state.v,
                    &self.f_now,
                    &self.f_new,
                    c,
                );
            } else {
                advance_velocities_uniform(&mut state.v, &self.f_now, &self.f_new, c);
            }
            self.stop_anchored(&mut state.v);
            self.end_step(state);
        }
    }

    /// Steps to `target` as [`DampedVerlet::steps`] does, with the positions checked for
    /// finiteness at the multiples of `check_every` (the checks of
    /// [`crate::VerletSim::advance_to`], stopping there with [`ColumnRun::NotFinite`]) and the
    /// bounds at the steps of `bounds` if given (stopping with [`ColumnRun::OutOfBounds`]),
    /// but on coordinate arrays: the state and
    /// forces are copied into columns once, every force works on them
    /// ([`crate::force::Force::columns`]) and they are copied back at the end. The same sums
    /// in the same order, so the same bits as the per-bead path, with no copying per step.
    ///
    /// Only the fast path's case runs here (corrected scheme, uniform coefficients, at least
    /// [`MIN_COLUMN_STEPS`] steps, every force with a column form, [`DampedVerlet::use_columns`]);
    /// otherwise it returns [`ColumnRun::Unavailable`] having done nothing.
    pub fn run_columns(
        &mut self,
        state: &mut State,
        forces: &mut ForceSet,
        target: u64,
        check_every: u64,
        bounds: Option<BoundsCheck>,
    ) -> ColumnRun {
        if self.coef_dt != self.dt {
            self.update_coefficients();
        }
        let long = target.saturating_sub(state.step) >= MIN_COLUMN_STEPS;
        let (Some(c), ForceIndices::Corrected, true, true, None) = (
            self.uniform,
            self.variant,
            self.use_columns,
            long,
            &self.dissipation,
        ) else {
            return ColumnRun::Unavailable;
        };
        let beads = state.x.len();
        if !forces.has_columns() || self.f_now.len() != beads || state.v.len() != beads {
            return ColumnRun::Unavailable;
        }
        let mut store = match self.columns.take() {
            Some(store) if store.array_len() == beads => store,
            _ => Staggered::new(beads),
        };
        let [x0, x1, x2, v0, v1, v2, a0, a1, a2, b0, b1, b2] = store.arrays();
        let (mut x, mut v) = ([x0, x1, x2], [v0, v1, v2]);
        let (mut f_now, mut f_new) = ([a0, a1, a2], [b0, b1, b2]);
        // the forces' preferred bead order, when they all take it: every pass below is per
        // slot, so only the copies in and out and the anchored beads need to know it
        let ordered = forces.agree_order(beads, &mut self.order, &mut self.slot_of);
        let order = ordered.then_some(&self.order[..]);
        self.anchored_slots.clear();
        let slot = |i: usize| if ordered { self.slot_of[i] as usize } else { i };
        self.anchored_slots
            .extend(self.anchored.iter().map(|&i| slot(i)));
        for (from, to) in [
            (&state.x, &mut x),
            (&state.v, &mut v),
            (&self.f_now, &mut f_now),
        ] {
            match order {
                Some(order) => split_beads_in(from, order, to),
                None => split_beads(from, to),
            }
        }
        let check_every = check_every.max(1);
        let mut outcome = ColumnRun::Done;
        'run: while state.step < target {
            // a stretch ends at a bounds check or the target; the finiteness checks fall
            // inside it, on the positions the forces were just evaluated at, before the fused
            // update moves them on, so the passes stay fused between them
            let next_bounds = bounds.map_or(u64::MAX, |b| b.next_after(state.step));
            let n = target.min(next_bounds) - state.step;
            self.remember_anchored_columns(&x);
            for (x, (v, f)) in x.iter_mut().zip(v.iter().zip(&f_now)) {
                positions_uniform(x, v, f, c);
            }
            for k in 0..n {
                self.restore_anchored_columns(&mut x);
                // every force has a column form (checked above; the set cannot change here)
                forces.compute_columns(view(&x), reborrow(&mut f_new));
                // x holds the positions of the step this iteration ends at
                let not_finite = (state.step + 1).is_multiple_of(check_every)
                    && !x.iter().all(|c| all_finite(c));
                for q in 0..3 {
                    if k + 1 < n && !not_finite {
                        velocities_then_positions_uniform(x[q], v[q], f_now[q], f_new[q], c);
                    } else {
                        velocities_uniform(v[q], f_now[q], f_new[q], c);
                    }
                    for &i in &self.anchored_slots {
                        v[q][i] = 0.0;
                    }
                }
                std::mem::swap(&mut f_now, &mut f_new);
                state.step += 1;
                state.time = state.step as f64 * self.dt;
                if not_finite {
                    outcome = ColumnRun::NotFinite;
                    break 'run;
                }
            }
            if let Some(b) = bounds.filter(|b| b.due(state.step))
                && !b.holds(&x, &v)
            {
                outcome = ColumnRun::OutOfBounds;
                break;
            }
        }
        let order = ordered.then_some(&self.order[..]);
        for (from, to) in [
            (&x, &mut state.x),
            (&v, &mut state.v),
            (&f_now, &mut self.f_now),
            (&f_new, &mut self.f_prev),
        ] {
            match order {
                Some(order) => join_beads_in(view(from), order, to),
                None => join_beads(view(from), to),
            }
        }
        forces.natural_order();
        self.columns = Some(store);
        outcome
    }

    fn remember_anchored_columns(&mut self, x: &ColumnsMut<'_>) {
        for (slot, &i) in self.anchored_x.iter_mut().zip(&self.anchored_slots) {
            *slot = [x[0][i], x[1][i], x[2][i]];
        }
    }

    fn restore_anchored_columns(&self, x: &mut ColumnsMut<'_>) {
        for (slot, &i) in self.anchored_x.iter().zip(&self.anchored_slots) {
            for q in 0..3 {
                x[q][i] = slot[q];
            }
        }
    }

    /// One step of the scheme; see the module docs for the order.
    pub fn step(&mut self, state: &mut State, forces: &mut ForceSet) {
        if self.coef_dt != self.dt {
            // the public time step was changed since the coefficients were computed
            self.update_coefficients();
        }
        if let Some(d) = &mut self.dissipation {
            d.forward(&state.x, &mut state.v, self.dt);
        }
        match self.uniform {
            Some(c) => {
                self.remember_anchored(&state.x);
                advance_positions_uniform(&mut state.x, &state.v, &self.f_now, c);
                self.restore_anchored(&mut state.x);
            }
            None => advance_positions(&mut state.x, &state.v, &self.f_now, &self.coef),
        }
        forces.compute(&state.x, &mut self.f_new);
        let (fa, fb) = match self.variant {
            ForceIndices::Corrected => (&self.f_now, &self.f_new),
            ForceIndices::AsPrinted => (&self.f_prev, &self.f_now),
        };
        match self.uniform {
            Some(c) => {
                advance_velocities_uniform(&mut state.v, fa, fb, c);
                self.stop_anchored(&mut state.v);
            }
            None => advance_velocities(&mut state.v, fa, fb, &self.coef),
        }
        if let Some(d) = &mut self.dissipation {
            d.backward(&state.x, &mut state.v, self.dt);
        }
        self.end_step(state);
    }

    /// Anchored beads have v = 0 but F ≠ 0, and the uniform passes move every bead: their
    /// positions are remembered before and put back after.
    fn remember_anchored(&mut self, x: &[Vec3]) {
        for (slot, &i) in self.anchored_x.iter_mut().zip(&self.anchored) {
            *slot = x[i];
        }
    }

    fn restore_anchored(&self, x: &mut [Vec3]) {
        for (slot, &i) in self.anchored_x.iter().zip(&self.anchored) {
            x[i] = *slot;
        }
    }

    fn stop_anchored(&self, v: &mut [Vec3]) {
        for &i in &self.anchored {
            v[i] = [0.0; 3];
        }
    }

    /// Rotates the force buffers (prev ← now ← new) and advances the clock.
    fn end_step(&mut self, state: &mut State) {
        std::mem::swap(&mut self.f_prev, &mut self.f_now);
        std::mem::swap(&mut self.f_now, &mut self.f_new);
        state.step += 1;
        state.time = state.step as f64 * self.dt;
    }
}

/// x += p_v·v + p_f·F for every bead (compiled for several instruction sets).
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
fn advance_positions(x: &mut [Vec3], v: &[Vec3], f: &[Vec3], coef: &[[f64; 4]]) {
    for ((x, v), (f, c)) in x.iter_mut().zip(v).zip(f.iter().zip(coef)) {
        for k in 0..3 {
            x[k] += c[0] * v[k] + c[1] * f[k];
        }
    }
}

/// v ← q_v·v + q_f·(F_a + F_b) for every bead (compiled for several instruction sets).
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
fn advance_velocities(v: &mut [Vec3], fa: &[Vec3], fb: &[Vec3], coef: &[[f64; 4]]) {
    for ((v, c), (a, b)) in v.iter_mut().zip(coef).zip(fa.iter().zip(fb)) {
        for k in 0..3 {
            v[k] = c[2] * v[k] + c[3] * (a[k] + b[k]);
        }
    }
}

/// x += p_v·v + p_f·F over the flattened arrays (every bead the same coefficients `c`).
fn advance_positions_uniform(x: &mut [Vec3], v: &[Vec3], f: &[Vec3], c: [f64; 4]) {
    positions_uniform(x.as_flattened_mut(), v.as_flattened(), f.as_flattened(), c);
}

/// v ← q_v·v + q_f·(F_a + F_b) over the flattened arrays (every bead the same coefficients `c`).
fn advance_velocities_uniform(v: &mut [Vec3], fa: &[Vec3], fb: &[Vec3], c: [f64; 4]) {
    velocities_uniform(
        v.as_flattened_mut(),
        fa.as_flattened(),
        fb.as_flattened(),
        c,
    );
}

/// The fused pass of [`velocities_then_positions_uniform`] over the flattened arrays.
fn advance_velocities_then_positions_uniform(
    x: &mut [Vec3],
    v: &mut [Vec3],
    fa: &[Vec3],
    fb: &[Vec3],
    c: [f64; 4],
) {
    velocities_then_positions_uniform(
        x.as_flattened_mut(),
        v.as_flattened_mut(),
        fa.as_flattened(),
        fb.as_flattened(),
        c,
    );
}

/// x += p_v·v + p_f·F element by element: one coordinate array, or flattened vectors
/// (compiled for several instruction sets).
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
fn positions_uniform(x: &mut [f64], v: &[f64], f: &[f64], c: [f64; 4]) {
    let [pv, pf, _, _] = c;
    for ((x, v), f) in x.iter_mut().zip(v).zip(f) {
        *x += pv * v + pf * f;
    }
}

/// v ← q_v·v + q_f·(F_a + F_b) element by element (compiled for several instruction sets).
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
fn velocities_uniform(v: &mut [f64], fa: &[f64], fb: &[f64], c: [f64; 4]) {
    let [_, _, qv, qf] = c;
    for ((v, a), b) in v.iter_mut().zip(fa).zip(fb) {
        *v = qv * *v + qf * (a + b);
    }
}

/// v ← q_v·v + q_f·(F_a + F_b), then x += p_v·v + p_f·F_b, element by element in one pass:
/// the end of one step and the start of the next, with the same arithmetic as the two passes
/// (compiled for several instruction sets).
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
fn velocities_then_positions_uniform(
    x: &mut [f64],
    v: &mut [f64],
    fa: &[f64],
    fb: &[f64],
    c: [f64; 4],
) {
    let [pv, pf, qv, qf] = c;
    for (((x, v), a), b) in x.iter_mut().zip(v.iter_mut()).zip(fa).zip(fb) {
        *v = qv * *v + qf * (a + b);
        *x += pv * *v + pf * b;
    }
}
