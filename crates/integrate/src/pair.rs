//! Short-ranged pair forces between typed particles: the potentials of chapter 5
//! ([`potential`]), Verlet neighbour lists built from cell lists ([`list`]), and the force
//! evaluation ([`forces`]); the per-layer virial of the pair forces for the stress ([`virial`]).
//!
//! Forces are computed over a half neighbour list (each pair once, Newton's third law) over
//! particles sorted by space, cut into slabs one list radius thick: the even slabs in
//! parallel, then the odd ones, so no two threads write to one particle. Each particle's sum
//! has one fixed order set by the list, so the result does not depend on the thread count,
//! without atomics or per-thread force buffers.

pub mod forces;
mod lanes;
pub mod list;
pub mod potential;
pub mod virial;
