//! Short-ranged pair forces between typed particles: the potentials of chapter 5
//! ([`potential`]), Verlet neighbour lists built from cell lists ([`list`]), and the force
//! evaluation ([`forces`]).
//!
//! Forces are computed per particle over a full neighbour list (each pair seen from both
//! sides), in parallel over particles with rayon. Each particle's sum runs over its neighbours
//! in increasing index order, so the result does not depend on the thread count or on when the
//! list was last rebuilt. The price is evaluating every pair twice; in exchange no atomic or
//! per-thread force buffers are needed.

pub mod forces;
pub mod list;
pub mod potential;
