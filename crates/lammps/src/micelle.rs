//! A micelle system for LAMMPS: `micelle.data` (atoms with types 1 = A, 2 = B, in the box),
//! `micelle.table` (V and F of the two pair types, tabulated in r from the same analytic,
//! cut-off-shifted form somersault uses, `pair_style table`), `in.micelle` (equilibration:
//! periodic box, `fix langevin` + `fix nve` at the same Γ, k_BT and time step, the same
//! neighbour skin; it ends by writing `equilibrated.data`) and `in.shear` (the shear phase from
//! `equilibrated.data`: z no longer periodic, the monomers within `wall_thickness` of the bottom
//! and top faces frozen into walls — the bottom at rest, the top moved at the top-wall velocity
//! along x by `fix move` — and Langevin friction on the others relative to the layer flow,
//! through `compute temp/profile` over layers of `layer_thickness`).
//!
//! Differences: LAMMPS's `fix langevin` adds friction and noise as forces inside velocity
//! Verlet (not BAOAB's exact Ornstein–Uhlenbeck step), draws its own random numbers, and
//! interpolates its table with cubic splines in r. In the shear phase the wall groups are fixed
//! when the phase starts, and free monomers are reflected at the wall faces (`fix
//! wall/reflect`); somersault instead freezes a monomer that enters a wall into it, which
//! LAMMPS's static groups and `fix move` cannot express. The layer thermostat of eq. 5.6–5.8 is
//! one `fix temp/rescale` per layer (window 0, fraction 1: the layer's temperature set exactly)
//! on a dynamic group of the free monomers in the layer, with `compute temp/com` (velocities
//! relative to the layer's centre of mass, `thermostat = "relative"`) or `compute temp`
//! (`"as_printed"`), 3 N_L degrees of freedom as somersault counts them. The Langevin bath's
//! flow reference is `compute temp/profile` in x, binned over the whole box height in bins
//! whose edges fall on the layer edges (sub-layers when the walls are not a whole number of
//! layers thick), where somersault uses the layers' mean velocity. The layer profiles are
//! written by `fix ave/chunk` and `fix ave/time` in blocks, as somersault's observables average
//! its profile samples.

use integrate::pair::potential::PairPotential;
use micelle::system::{CutoffShift, MicelleSystem, PairTerms};
use std::fmt::Write;

/// Points per table section.
pub const TABLE_POINTS: usize = 20000;
/// Inner radius of the tables \[σ\] (closer pairs do not occur in an equilibrated system).
pub const TABLE_INNER: f64 = 0.5;

/// The analytic potential of a pair type, as somersault evaluates it without tables.
pub fn potential(t: &PairTerms, shift: CutoffShift) -> PairPotential {
    micelle::potential::pair_potential(t, shift, None)
}

/// `micelle.data` for positions `x` (default: the built system's).
pub fn data_file(sys: &MicelleSystem, x: &[[f64; 3]], v: &[[f64; 3]]) -> String {
    let [lx, ly, lz] = sys.box_lengths;
    let mut s = String::new();
    let _ = writeln!(s, "somersault micelle system ({} monomers)\n", x.len());
    let _ = writeln!(s, "{} atoms\n2 atom types\n", x.len());
    let _ = writeln!(s, "0 {lx} xlo xhi\n0 {ly} ylo yhi\n0 {lz} zlo zhi\n");
    let _ = writeln!(s, "Masses\n\n1 {}\n2 {}\n", sys.mass, sys.mass);
    let _ = writeln!(s, "Atoms # atomic\n");
    for (i, p) in x.iter().enumerate() {
        // fold into the box: LAMMPS wants atoms inside it
        let q: Vec<f64> = (0..3)
            .map(|k| {
                let l = sys.box_lengths[k];
                let w = p[k] - l * (p[k] / l).floor();
                if w >= l { 0.0 } else { w }
            })
            .collect();
        let _ = writeln!(
            s,
            "{} {} {:.17e} {:.17e} {:.17e}",
            i + 1,
            sys.types[i] + 1,
            q[0],
            q[1],
            q[2]
        );
    }
    let _ = writeln!(s, "\nVelocities\n");
    for (i, w) in v.iter().enumerate() {
        let _ = writeln!(s, "{} {:.17e} {:.17e} {:.17e}", i + 1, w[0], w[1], w[2]);
    }
    s
}

/// `micelle.table`: sections LIKE and CROSS, `N` points evenly spaced in r.
pub fn table_file(sys: &MicelleSystem) -> String {
    let mut s = String::from(
        "# somersault micelle pair tables: r [sigma], V [kT], F = -dV/dr [kT/sigma]\n# from the analytic eq. 5.1-5.2 with the spec's cut-off treatment\n\n",
    );
    for (name, t) in [("LIKE", &sys.like), ("CROSS", &sys.cross)] {
        let p = potential(t, sys.shift);
        let rc = t.cutoff;
        let _ = writeln!(s, "{name}\nN {TABLE_POINTS} R {TABLE_INNER} {rc}\n");
        for k in 0..TABLE_POINTS {
            let r = TABLE_INNER + (rc - TABLE_INNER) * k as f64 / (TABLE_POINTS - 1) as f64;
            // at r_c itself the energy is 0 but the force is the one just inside it
            let e = if k + 1 == TABLE_POINTS {
                p.energy(rc * (1.0 - 1e-15))
            } else {
                p.energy(r)
            };
            let f = p.force_over_r(r * r * (1.0 - 1e-15)) * r;
            let _ = writeln!(s, "{} {r:.17e} {e:.17e} {f:.17e}", k + 1);
        }
        s.push('\n');
    }
    s
}

/// The lines that read `data` with `boundary` and set up the tabulated pairs and the
/// neighbour list.
fn pair_setup(sys: &MicelleSystem, extra: &str, boundary: &str, data: &str) -> String {
    format!(
        "units lj\n\
         atom_style atomic\n\
         {extra}boundary {boundary}\n\
         read_data {data}\n\
         pair_style table spline {TABLE_POINTS}\n\
         pair_coeff 1 1 micelle.table LIKE {rl}\n\
         pair_coeff 2 2 micelle.table LIKE {rl}\n\
         pair_coeff 1 2 micelle.table CROSS {rx}\n\
         neighbor {skin} bin\n",
        rl = sys.like.cutoff,
        rx = sys.cross.cutoff,
        skin = sys.plan.skin,
    )
}

/// `in.micelle`: equilibration-phase dynamics for `steps` steps, thermo output every `thermo`.
pub fn input_script(sys: &MicelleSystem, steps: u64, thermo: u64, seed: u64) -> String {
    let p = &sys.plan;
    let damp = sys.mass / p.friction.max(f64::MIN_POSITIVE);
    format!(
        "# somersault micelle system for LAMMPS (lmp -in in.micelle)\n\
         # friction Gamma = {g} -> fix langevin damp = m / Gamma = {damp}\n\
         # differs from somersault: velocity-Verlet Langevin (not BAOAB), LAMMPS's own random\n\
         # numbers, spline interpolation of the tables; no walls or layer thermostat (shear phase)\n\
         {setup}\
         neigh_modify every 1 delay 0 check yes\n\
         timestep {dt}\n\
         fix dynamics all nve\n\
         fix bath all langevin {kt} {kt} {damp} {seed}\n\
         thermo_style custom step temp pe ke etotal\n\
         thermo_modify norm yes\n\
         thermo {thermo}\n\
         run {steps}\n\
         write_data equilibrated.data\n",
        g = p.friction,
        setup = pair_setup(sys, "", "p p p", "micelle.data"),
        dt = p.dt,
        kt = sys.kt,
        seed = seed.max(1) % 900_000_000 + 1,
    )
}

/// What the shear phase's script carries over from a spec beyond the built system: the layer
/// thermostat, the friction reference and the profile sampling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShearExport {
    /// The layer thermostat of eq. 5.6–5.8 as (relative to the layer's centre-of-mass
    /// velocity, every this many steps): `true` for `thermostat = "relative"`, `false` for
    /// `"as_printed"` (the whole velocity); `None` for `"off"`.
    pub thermostat: Option<(bool, u64)>,
    /// Friction and noise relative to the layer flow (`friction_reference = "layer_flow"`),
    /// else relative to rest.
    pub friction_on_flow: bool,
    /// A layer-profile sample every this many steps (`analysis.profile_every`) ...
    pub profile_every: u64,
    /// ... and a block of their means written every this many steps
    /// (`output.observables_every`, rounded to a multiple of `profile_every`).
    pub block: u64,
}

impl ShearExport {
    /// The settings `sys` carries.
    pub fn of(sys: &MicelleSystem) -> Self {
        use micelle::system::{FrictionReference, ThermostatMode};
        let (p, s) = (&sys.plan, &sys.sampling);
        let every = s.profile_every.max(1);
        Self {
            thermostat: match p.thermostat {
                ThermostatMode::Off => None,
                ThermostatMode::AsPrinted => Some((false, p.thermostat_every.max(1))),
                ThermostatMode::Relative => Some((true, p.thermostat_every.max(1))),
            },
            friction_on_flow: p.friction_reference == FrictionReference::LayerFlow,
            profile_every: every,
            block: (s.observables_every / every).max(1) * every,
        }
    }
}

/// The finest bin count of at most 8 sub-layers per layer whose bin edges over the whole box
/// height `lz` fall on every layer edge (the walls' thickness a whole number of bins), for
/// `compute temp/profile`, whose bins span the box.
fn flow_bins(lz: f64, wall: f64, layer: f64) -> u64 {
    let whole = |x: f64| (x - x.round()).abs() < 1e-9 * x.abs().max(1.0);
    (1..=8u64)
        .find(|&m| {
            let bin = layer / m as f64;
            whole(wall / bin) && whole(lz / bin)
        })
        .map_or(((lz / layer).round() as u64).max(1), |m| {
            ((lz * m as f64 / layer).round() as u64).max(1)
        })
}

/// `in.shear`: the shear phase for `steps` steps from `equilibrated.data` (written by
/// `in.micelle`), thermo output every `thermo`, the layer profiles written to `profile.chunk`
/// (v_x and number density per layer) and `temperature.profile` (temperature per layer,
/// relative to the layer's centre-of-mass velocity), a block of means every `opts.block`.
pub fn shear_script(
    sys: &MicelleSystem,
    steps: u64,
    thermo: u64,
    seed: u64,
    opts: &ShearExport,
) -> String {
    let p = &sys.plan;
    let damp = sys.mass / p.friction.max(f64::MIN_POSITIVE);
    let lz = sys.box_lengths[2];
    let (w, t) = (p.wall_thickness, p.layer_thickness);
    let top = lz - w;
    let mut thermostat = String::new();
    if let Some((relative, every)) = opts.thermostat {
        let style = if relative { "temp/com" } else { "temp" };
        let _ = writeln!(
            thermostat,
            "# layer thermostat (eq. 5.6-5.8): every {every} steps each layer's {what} rescaled to k_BT
             # with 3 N_L degrees of freedom (fix temp/rescale, window 0, fraction 1)",
            what = if relative {
                "velocities relative to its centre of mass are"
            } else {
                "whole velocities are (as printed)"
            }
        );
        for k in 0..p.layers {
            let lo = w + k as f64 * t;
            let _ = writeln!(
                thermostat,
                "region layer{k} block INF INF INF INF {lo} {hi} units box
                 group layer{k} dynamic free region layer{k} every 1
                 compute t_layer{k} layer{k} {style}
                 compute_modify t_layer{k} extra/dof 0 dynamic/dof yes
                 fix rescale{k} layer{k} temp/rescale {every} {kt} {kt} 0.0 1.0
                 fix_modify rescale{k} temp t_layer{k}",
                hi = lo + t,
                kt = sys.kt,
            );
        }
    }
    let bath_bias = if opts.friction_on_flow {
        "fix_modify bath temp flow
"
    } else {
        ""
    };
    let every = opts.profile_every.max(1);
    let block = (opts.block / every).max(1) * every;
    format!(
        "# somersault micelle shear phase for LAMMPS (lmp -in in.shear, after in.micelle)
         # walls: z < {w} at rest, z >= {top} moving at {u} along x; friction Gamma = {g}
         # (fix langevin damp = m / Gamma = {damp}){flow}
         # differs from somersault: the wall groups are fixed when the phase starts and free
         # monomers are reflected at the wall faces (somersault freezes a monomer that enters a
         # wall into it); Langevin forces inside velocity Verlet; see the lammps crate docs
         {setup}         neigh_modify every 1 delay 0 check yes
         timestep {dt}
         region bottom_slab block INF INF INF INF INF {w} units box
         region top_slab block INF INF INF INF {top} INF units box
         group bottom region bottom_slab
         group top region top_slab
         group walls union bottom top
         group free subtract all walls
         velocity bottom set 0 0 0
         velocity top set {u} 0 0
         fix hold bottom setforce 0 0 0
         fix slide top move linear {u} 0 0 units box
         fix dynamics free nve
         compute flow free temp/profile 1 0 0 z {bins}
         fix bath free langevin {kt} {kt} {damp} {seed}
         {bath_bias}         fix faces free wall/reflect zlo {w} zhi {top} units box
         {thermostat}         # layer profiles: a sample every {every} steps, block means every {block}
         compute layers free chunk/atom bin/1d z {w} {t} units box bound z {w} {top}
         compute layer_temp free temp/chunk layers temp com yes
         fix profile free ave/chunk {every} {repeat} {block} layers vx density/number norm sample file profile.chunk format \" %.15g\"
         fix layer_temperature free ave/time {every} {repeat} {block} c_layer_temp[1] mode vector file temperature.profile format \" %.15g\"
         compute top_vx top reduce ave vx
         compute bottom_vx bottom reduce ave vx
         compute top_com top com
         thermo_style custom step c_flow pe ke c_top_vx c_bottom_vx c_top_com[1]
         thermo_modify format float %.15g
         thermo_modify norm yes
         thermo {thermo}
         run {steps}
",
        u = p.top_wall_velocity,
        g = p.friction,
        flow = if opts.friction_on_flow {
            " relative to the layer flow"
        } else {
            " relative to rest"
        },
        setup = pair_setup(sys, "", "p p f", "equilibrated.data"),
        dt = p.dt,
        kt = sys.kt,
        bins = flow_bins(lz, w, t),
        repeat = block / every,
        seed = seed.max(1) % 900_000_000 + 2,
    )
}

/// A script that only evaluates energy and forces of the data file's configuration (run 0)
/// and dumps per-atom forces to `forces.dump`, for cross-validation.
pub fn forces_script(sys: &MicelleSystem) -> String {
    format!(
        "# one force evaluation of micelle.data (somersault's cross-validation)\n\
         {setup}\
         thermo_style custom step pe\n\
         thermo_modify norm no format float %.17g\n\
         dump forces all custom 1 forces.dump id fx fy fz\n\
         dump_modify forces sort id format float %.17g\n\
         run 0\n",
        setup = pair_setup(
            sys,
            "atom_modify map array sort 0 0.0\n",
            "p p p",
            "micelle.data"
        ),
    )
}
