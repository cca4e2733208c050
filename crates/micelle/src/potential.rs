//! A built micelle system's pair terms (eq. 5.1–5.2: a Lennard-Jones and a screened Coulomb
//! term with a cut-off treatment) as the engine's pair potentials, analytic or tabulated; the
//! runner's forces and the LAMMPS exporter's tables are made from the same.

use crate::system::{CutoffShift, PairTerms};
use integrate::pair::potential::{PairParams, PairPotential};

/// The pair potential of `t` with the cut-off treatment, tabulated when `table` is given as
/// (inner radius, split radius, inner intervals, outer intervals), analytic otherwise.
pub fn pair_potential(
    t: &PairTerms,
    shift: CutoffShift,
    table: Option<(f64, f64, u64, u64)>,
) -> PairPotential {
    let p = PairParams {
        lj: t.lj,
        sigma: t.sigma,
        yukawa: t.yukawa,
        range: t.range,
        cutoff: t.cutoff,
        shift,
    };
    match table {
        Some((inner, split, n1, n2)) => {
            PairPotential::tabulated(p, inner, split, n1 as usize, n2 as usize)
        }
        None => PairPotential::new(p),
    }
}
