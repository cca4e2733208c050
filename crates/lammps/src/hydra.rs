//! A Hydra network for LAMMPS: `hydra.data` (beads, one harmonic bond type per spring with
//! LAMMPS's K = k/2 and the built rest length) and `in.hydra` (Stokes drag `fix viscous`, the
//! effective gravity `fix addforce`, the upward-only WCA floor `fix wall/lj126` with cut-off
//! 2^(1/6) σ, anchored beads held by `fix setforce 0 0 0` from rest, released at t = 0, the
//! basal-tip centre of mass written to `tip.txt`).
//!
//! Differences: LAMMPS integrates the drag inside plain velocity Verlet (the drag force is
//! taken at the start-of-step velocity), not the semi-implicit eq. 2.17 of somersault; both are
//! consistent, so the trajectories agree to O(Δt). The optional relaxation before the release
//! (`pose.relax_steps`) is not exported.

use hydra::network::Network;
use std::fmt::Write;

/// Why a network cannot be written for LAMMPS as it is.
pub fn check(net: &Network) -> Result<(), String> {
    let free: Vec<usize> = (0..net.bead_count())
        .filter(|&b| !net.anchored[b])
        .collect();
    let first = *free.first().ok_or("every bead is anchored")?;
    if net.masses.iter().any(|m| *m != net.masses[0]) {
        return Err("beads of different masses (LAMMPS export needs one mass)".into());
    }
    if free.iter().any(|&b| net.drag[b] != net.drag[first]) {
        return Err("free beads with different drag (fix viscous takes one γ)".into());
    }
    if free
        .iter()
        .any(|&b| net.external_force[b] != net.external_force[first])
    {
        return Err("free beads with different external forces (fix addforce takes one)".into());
    }
    if !net.damping.dashpots.is_empty() {
        return Err("elasticity.retardation_time > 0: LAMMPS has no bond style for a dashpot in parallel with a harmonic bond, so the Kelvin–Voigt variant is not exported".into());
    }
    if !net.damping.axial_drag.is_empty() {
        return Err("environment.drag_anisotropy != 1: fix viscous takes one isotropic γ, so the anisotropic drag is not exported".into());
    }
    if net.plan.relax_steps > 0 {
        return Err(
            "pose.relax_steps > 0: the relaxation before the release is not exported".into(),
        );
    }
    Ok(())
}

/// `hydra.data`: atom type 1 free, 2 anchored; bond type i+1 for spring i.
pub fn data_file(net: &Network) -> String {
    let n = net.bead_count();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "somersault Hydra network ({n} beads, {} springs)\n",
        net.springs.len()
    );
    let _ = writeln!(
        s,
        "{n} atoms\n{} bonds\n2 atom types\n{} bond types\n",
        net.springs.len(),
        net.springs.len()
    );
    // a non-periodic box; `boundary s s s` shrink-wraps it around the beads as they move
    let span = 2.0 * net.report.length.max(1.0);
    let _ = writeln!(
        s,
        "{} {} xlo xhi\n{} {} ylo yhi\n{} {} zlo zhi\n",
        -span, span, -span, span, -span, span
    );
    let _ = writeln!(s, "Masses\n\n1 {m}\n2 {m}\n", m = net.masses[0]);
    let _ = writeln!(s, "Bond Coeffs # harmonic: E = K (r - r0)^2, K = k/2\n");
    for (i, sp) in net.springs.iter().enumerate() {
        let _ = writeln!(
            s,
            "{} {:.17e} {:.17e}",
            i + 1,
            0.5 * sp.stiffness,
            sp.rest_length
        );
    }
    let _ = writeln!(s, "\nAtoms # bond\n");
    for (b, p) in net.positions.iter().enumerate() {
        let t = if net.anchored[b] { 2 } else { 1 };
        let _ = writeln!(
            s,
            "{} 1 {t} {:.17e} {:.17e} {:.17e}",
            b + 1,
            p[0],
            p[1],
            p[2]
        );
    }
    let _ = writeln!(s, "\nBonds\n");
    for (i, sp) in net.springs.iter().enumerate() {
        let _ = writeln!(s, "{} {} {} {}", i + 1, i + 1, sp.i + 1, sp.j + 1);
    }
    s
}

/// Ghost-atom cut-off for MPI runs: three times the longest spring in the pose or at rest, so
/// that a bond stretched during the motion still finds its partner on the neighbouring rank.
fn ghost_cutoff(net: &Network) -> f64 {
    net.springs
        .iter()
        .map(|sp| {
            let (a, b) = (net.positions[sp.i as usize], net.positions[sp.j as usize]);
            let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
            d.max(sp.rest_length)
        })
        .fold(0.0, f64::max)
        * 3.0
}

/// `in.hydra`: `steps` steps, the basal tip written every `every` steps.
pub fn input_script(net: &Network, steps: u64, every: u64) -> String {
    let first_free = (0..net.bead_count())
        .find(|&b| !net.anchored[b])
        .unwrap_or(0);
    let g = net.external_force[first_free];
    let basal = net.basal_ring();
    let mut s = format!(
        "# somersault Hydra network for LAMMPS (lmp -in in.hydra)\n\
         # drag: fix viscous inside velocity Verlet (somersault: eq. 2.17, semi-implicit)\n\
         units lj\n\
         atom_style bond\n\
         boundary s s s\n\
         atom_modify map array\n\
         bond_style harmonic\n\
         read_data hydra.data\n\
         # no pair interactions: no neighbour lists; ghosts reach across the longest bond\n\
         comm_modify cutoff {:.6}\n\
         group free type 1\n\
         group anchored type 2\n\
         group basal id {}:{}\n\
         velocity all set 0 0 0\n\
         timestep {:.17e}\n\
         fix motion all nve\n\
         fix hold anchored setforce 0 0 0\n\
         fix drag free viscous {:.17e}\n\
         fix weight free addforce {:.17e} {:.17e} {:.17e}\n",
        ghost_cutoff(net),
        basal.start + 1,
        basal.end,
        net.plan.time_step,
        net.drag[first_free],
        g[0],
        g[1],
        g[2],
    );
    if let Some(f) = &net.floor {
        let rc = f.sigma * 2f64.powf(1.0 / 6.0);
        let _ = writeln!(
            s,
            "fix floor free wall/lj126 zlo {:.17e} {:.17e} {:.17e} {:.17e} units box",
            f.height, f.epsilon, f.sigma, rc
        );
    }
    let _ = write!(
        s,
        "compute tip basal com\n\
         fix tipout all ave/time {every} 1 {every} c_tip[1] c_tip[2] c_tip[3] file tip.txt format \" %.17g\"\n\
         thermo_style custom step pe ke\n\
         thermo {}\n\
         run {steps}\n",
        (steps / 10).max(1)
    );
    s
}
