//! Damped velocity Verlet (eq. 2.16–2.17, appendix B) with per-bead Stokes drag γ.
//!
//! Position update (eq. 2.16 with a_n including the drag, as appendix B's a(x_n, v_n)):
//!   x_{n+1} = x_n + Δt v_n + ½ Δt² (F_n − γ v_n)/m
//! Velocity update (trapezoidal rule for both F and the drag −γv, solved for v_{n+1}):
//!   v_{n+1} = [v_n (1 − Δt γ/2m) + Δt/2m (F_n + F_{n+1})] / (1 + Δt γ/2m)
//! where F_n is the conservative force at x_n. The thesis prints F_{n−1} + F_n (eq. 2.17 and
//! B.14); starting from B.5 (v_{n+1} = v_n + ½Δt[a_n + a_{n+1}]) the forces that appear are
//! those at x_n and x_{n+1}, so the printed indices are shifted by one. [`Variant::AsPrinted`]
//! keeps the printed form for comparison: it lags the force by a step and is first order.
//! With γ = 0 the corrected scheme is the ordinary (symplectic, second-order) velocity Verlet.

use crate::force::ForceSet;
use crate::{State, Vec3};

/// Which forces enter the velocity update.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// F_n + F_{n+1}.
    Corrected,
    /// F_{n−1} + F_n, as printed in eq. 2.17.
    AsPrinted,
}

/// The damped velocity Verlet integrator and its force buffers.
pub struct DampedVerlet {
    /// Time step Δt.
    pub dt: f64,
    /// Stability limit of the stiffest bead, used to explain blow-ups.
    pub stability_hint: f64,
    mass: Vec<f64>,
    gamma: Vec<f64>,
    frozen: Vec<bool>,
    variant: Variant,
    f_prev: Vec<Vec3>,
    f_now: Vec<Vec3>,
    f_new: Vec<Vec3>,
}

impl DampedVerlet {
    /// An integrator for beads of the given masses, drag coefficients and frozen flags.
    pub fn new(
        dt: f64,
        mass: Vec<f64>,
        gamma: Vec<f64>,
        frozen: Vec<bool>,
        variant: Variant,
    ) -> Self {
        let n = mass.len();
        Self {
            dt,
            stability_hint: f64::INFINITY,
            mass,
            gamma,
            frozen,
            variant,
            f_prev: vec![[0.0; 3]; n],
            f_now: vec![[0.0; 3]; n],
            f_new: vec![[0.0; 3]; n],
        }
    }

    /// Evaluates the forces of the initial state (F_0, and F_{−1} = F_0).
    pub fn prime(&mut self, state: &State, forces: &mut ForceSet) {
        forces.compute(&state.x, &mut self.f_now);
        self.f_prev.copy_from_slice(&self.f_now);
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

    /// One step of the scheme; see the module docs for the order.
    pub fn step(&mut self, state: &mut State, forces: &mut ForceSet) {
        let dt = self.dt;
        for (((x, v), (&m, &g)), (f, &frozen)) in state
            .x
            .iter_mut()
            .zip(&state.v)
            .zip(self.mass.iter().zip(&self.gamma))
            .zip(self.f_now.iter().zip(&self.frozen))
        {
            if frozen {
                continue;
            }
            let h = 0.5 * dt * dt / m;
            for c in 0..3 {
                x[c] += dt * v[c] + h * (f[c] - g * v[c]);
            }
        }
        forces.compute(&state.x, &mut self.f_new);
        let (fa, fb) = match self.variant {
            Variant::Corrected => (&self.f_now, &self.f_new),
            Variant::AsPrinted => (&self.f_prev, &self.f_now),
        };
        for ((v, (&m, &g)), ((a, b), &frozen)) in state
            .v
            .iter_mut()
            .zip(self.mass.iter().zip(&self.gamma))
            .zip(fa.iter().zip(fb.iter()).zip(&self.frozen))
        {
            if frozen {
                *v = [0.0; 3];
                continue;
            }
            let c = 0.5 * dt * g / m;
            let inv = 1.0 / (1.0 + c);
            let h = 0.5 * dt / m;
            for k in 0..3 {
                v[k] = (v[k] * (1.0 - c) + h * (a[k] + b[k])) * inv;
            }
        }
        // rotate buffers: prev <- now <- new
        std::mem::swap(&mut self.f_prev, &mut self.f_now);
        std::mem::swap(&mut self.f_now, &mut self.f_new);
        state.step += 1;
        state.time = state.step as f64 * dt;
    }
}
