//! What a Hydra spec will ask of the machine, from the spec alone or from a built network
//! (the same sizes, counted): the memory of each allocation whose size follows from spec
//! numbers (a bead is held in ~20 arrays of 8-24 bytes across the network, the integrator, its
//! column copies and the recorder's frames), checked against `spec::budget` at validation.

use crate::spec::HydraSpec;
use spec::budget::Estimate;
use spec::estimate::RECORDER_BYTES;

/// Hydra throughput used for wall-time estimates [bead-steps/s]: the default spec's run with
/// its recording (where and how it was measured: `docs/performance-bounds.md`, "The rates of
/// the estimates").
pub const HYDRA_BEAD_STEPS_PER_S: f64 = 4.8e7;

/// Bytes per Hydra bead: positions, velocities, three force arrays, masses, drag, anchors,
/// external forces, column copies of x, v and F, the anisotropic drag and the recorded frames.
const BYTES_PER_BEAD: f64 = 512.0;
/// Bytes per spring: the network's spring, the force's copy, the evaluation plan and a dashpot.
const BYTES_PER_SPRING: f64 = 192.0;
/// Bytes per observables sample the command line keeps for its summary and CSV
/// (`hydra::trajectory::Observables` is 24 numbers).
const BYTES_PER_SAMPLE: f64 = 256.0;

/// Number of beads of a Hydra spec.
pub fn hydra_beads(spec: &HydraSpec) -> f64 {
    f64::from(spec.tube.rings) * f64::from(spec.tube.beads_per_ring)
}

/// Number of springs of a Hydra spec (the families of `hydra::build::topology`).
pub fn hydra_springs(spec: &HydraSpec) -> f64 {
    let rings = f64::from(spec.tube.rings);
    let n = f64::from(spec.tube.beads_per_ring);
    let next = if spec.tube.families.next_ring > 0.0 {
        (rings - 2.0).max(0.0) * n
    } else {
        0.0
    };
    rings * 1.5 * n + (rings - 1.0) * 3.0 * n + next
}

/// Observables samples a Hydra run records (and the command line keeps in memory).
pub fn hydra_samples(spec: &HydraSpec) -> f64 {
    let o = &spec.output;
    let d = spec.integrator.duration;
    let early = o.early_until.min(d);
    (early / o.observables_interval_early).ceil() + (d / o.observables_interval).ceil() + 2.0
}

/// The memory of a Hydra run.
pub fn hydra_memory(spec: &HydraSpec) -> Estimate {
    hydra_memory_of(hydra_beads(spec), hydra_springs(spec), hydra_samples(spec))
}

/// The memory of a Hydra run of `beads` beads and `springs` springs recording `samples`
/// observables samples (of a spec, or counted on a built network).
pub fn hydra_memory_of(beads: f64, springs: f64, samples: f64) -> Estimate {
    let mut e = Estimate::default();
    e.add(
        format!("{beads:.0} beads"),
        beads * BYTES_PER_BEAD,
        "tube.rings",
    );
    e.add(
        format!("{springs:.0} springs"),
        springs * BYTES_PER_SPRING,
        "tube.rings",
    );
    e.add(
        format!("{samples:.3e} observables samples"),
        samples * BYTES_PER_SAMPLE,
        "output.observables_interval",
    );
    e.add("recorder buffers", RECORDER_BYTES, "-");
    e
}
