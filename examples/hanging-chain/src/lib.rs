//! A damped bead-spring chain hanging under gravity: a third model on the generic stages,
//! to show what a model must give the pipeline ([`model::Model`]) and nothing more.
//!
//! N beads of mass m, neighbours joined by springs (stiffness k, rest length l₀), bead 0
//! held at the origin, gravity g along −z, Stokes drag −γv; released straight down and
//! unstretched. Integrated by velocity Verlet with the drag implicit in the second half
//! kick (second order). Motion stays on the z axis, where the chain is linear, so its end
//! state and its slowest relaxation are known exactly ([`exact`]): the spring from bead i−1 to
//! bead i carries the weight of the M − i + 1 beads below it (M = N − 1 mobile beads), and the
//! slowest mode of the fixed–free chain has ω₁² = (4k/m) sin²(π/(2(2M + 1))).

use model::schedule::{Operation, Schedule, Trigger};
use model::{Blowup, Clock, Model, SceneStyle, Vec3};
use serde::{Deserialize, Serialize};

/// The spec (`chain.toml`): every field required, unknown ones refused.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChainSpec {
    /// Spec format (1).
    pub format: u32,
    /// Model kind ("chain").
    pub kind: String,
    /// The chain.
    pub chain: Params,
    /// The run.
    pub run: RunSpec,
}

/// The chain's physics, as the spec gives it and the built system carries it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// Beads, the fixed one included (≥ 2).
    pub beads: usize,
    /// Bead mass m (> 0).
    pub mass: f64,
    /// Spring stiffness k (> 0).
    pub stiffness: f64,
    /// Spring rest length l₀ (> 0).
    pub rest_length: f64,
    /// Gravity g along −z (≥ 0).
    pub gravity: f64,
    /// Stokes drag γ (≥ 0).
    pub drag: f64,
    /// Time step (> 0).
    pub time_step: f64,
}

/// The run's length and cadences \[steps\].
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Steps of the run.
    pub steps: u64,
    /// Steps between observables (≥ 1).
    pub observe_every: u64,
    /// Steps between scene frames (≥ 1).
    pub scene_every: u64,
    /// Steps between checkpoints (0: none).
    pub checkpoint_every: u64,
}

/// The built chain: its physics and its schedule; no stage after `build` reads the spec.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Chain {
    /// The physics.
    pub params: Params,
    /// The run's length and operations.
    pub schedule: Schedule,
    /// The code that built it.
    pub code_version: String,
}

/// Parses and checks a spec; an error names `file`, the field and what is allowed.
pub fn build(text: &str, file: &str) -> Result<Chain, String> {
    let s: ChainSpec = toml::from_str(text).map_err(|e| format!("{file}: {e}"))?;
    let (p, r) = (&s.chain, &s.run);
    let positive = [
        ("mass", p.mass),
        ("stiffness", p.stiffness),
        ("rest_length", p.rest_length),
        ("time_step", p.time_step),
    ];
    for (field, v) in positive {
        if !(v > 0.0 && v.is_finite()) {
            return Err(format!(
                "{file}: `chain.{field}` = {v}: a finite number > 0"
            ));
        }
    }
    for (field, v) in [("gravity", p.gravity), ("drag", p.drag)] {
        if !(v >= 0.0 && v.is_finite()) {
            return Err(format!(
                "{file}: `chain.{field}` = {v}: a finite number ≥ 0"
            ));
        }
    }
    let checks = [
        (s.format == 1, "format", "1"),
        (s.kind == "chain", "kind", "\"chain\""),
        (p.beads >= 2, "chain.beads", "a whole number ≥ 2"),
        (
            r.observe_every >= 1,
            "run.observe_every",
            "a whole number ≥ 1",
        ),
        (r.scene_every >= 1, "run.scene_every", "a whole number ≥ 1"),
    ];
    if let Some((_, field, allowed)) = checks.iter().find(|c| !c.0) {
        return Err(format!("{file}: `{field}`: allowed is {allowed}"));
    }
    let mut operations = vec![
        (Operation::Observe, Trigger::every(r.observe_every)),
        (Operation::Scene, Trigger::every(r.scene_every)),
    ];
    if r.checkpoint_every > 0 {
        operations.push((Operation::Checkpoint, Trigger::every(r.checkpoint_every)));
    }
    Ok(Chain {
        params: p.clone(),
        schedule: Schedule {
            steps: r.steps,
            operations,
        },
        code_version: model_build::CODE_VERSION.to_string(),
    })
}

/// Positions and velocities, and the clock.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChainState {
    /// Bead positions.
    pub x: Vec<Vec3>,
    /// Bead velocities.
    pub v: Vec<Vec3>,
    /// Step and time.
    pub clock: Clock,
}

/// The running chain.
pub struct ChainSim {
    params: Params,
    state: ChainState,
    force: Vec<Vec3>,
}

/// Spring and gravity forces at `x` into `force`; returns the potential energy.
fn forces(c: &Params, x: &[Vec3], force: &mut [Vec3]) -> f64 {
    let mut energy = 0.0;
    for (f, p) in force.iter_mut().zip(x) {
        *f = [0.0, 0.0, -c.mass * c.gravity];
        energy += c.mass * c.gravity * p[2];
    }
    for i in 1..c.beads {
        let d = [0, 1, 2].map(|a| x[i][a] - x[i - 1][a]);
        let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let stretch = r - c.rest_length;
        energy += 0.5 * c.stiffness * stretch * stretch;
        for a in 0..3 {
            let f = -c.stiffness * stretch * d[a] / r;
            force[i][a] += f;
            force[i - 1][a] -= f;
        }
    }
    energy
}

/// The model's observables: [`Model::observable_names`].
const NAMES: [&str; 5] = [
    "tip_height",
    "extension",
    "kinetic_energy",
    "potential_energy",
    "total_energy",
];

/// The hanging chain as a [`Model`].
pub struct HangingChain;

impl Model for HangingChain {
    const KIND: &'static str = "chain";
    type System = Chain;
    type State = ChainState;
    type Sim = ChainSim;
    type Error = Blowup;

    fn initial_state(c: &Chain) -> ChainState {
        let c = &c.params;
        ChainState {
            x: (0..c.beads)
                .map(|i| [0.0, 0.0, -(i as f64) * c.rest_length])
                .collect(),
            v: vec![[0.0; 3]; c.beads],
            clock: Clock { step: 0, time: 0.0 },
        }
    }

    fn assemble(c: &Chain, state: ChainState) -> ChainSim {
        let mut force = vec![[0.0; 3]; state.x.len()];
        forces(&c.params, &state.x, &mut force);
        ChainSim {
            params: c.params.clone(),
            state,
            force,
        }
    }

    fn advance(sim: &mut ChainSim, steps: u64) -> Result<(), Blowup> {
        let (dt, m, g) = (sim.params.time_step, sim.params.mass, sim.params.drag);
        let h = 0.5 * dt / m;
        for _ in 0..steps {
            // bead 0 is held: it never moves
            for i in 1..sim.params.beads {
                for a in 0..3 {
                    let v = &mut sim.state.v[i][a];
                    *v += h * (sim.force[i][a] - g * *v);
                    sim.state.x[i][a] += dt * *v;
                }
            }
            forces(&sim.params, &sim.state.x, &mut sim.force);
            for i in 1..sim.params.beads {
                for a in 0..3 {
                    let v = &mut sim.state.v[i][a];
                    *v = (*v + h * sim.force[i][a]) / (1.0 + h * g);
                }
            }
            let clock = &mut sim.state.clock;
            clock.step += 1;
            clock.time = clock.step as f64 * dt;
            if !sim.state.x.iter().flatten().all(|c| c.is_finite()) {
                return Err(Blowup {
                    step: clock.step,
                    what: "a bead position".into(),
                });
            }
        }
        Ok(())
    }

    fn state(sim: &ChainSim) -> ChainState {
        sim.state.clone()
    }

    fn clock(sim: &ChainSim) -> Clock {
        sim.state.clock
    }

    fn schedule(c: &Chain) -> Schedule {
        c.schedule.clone()
    }

    fn observable_names(_: &Chain) -> Vec<String> {
        NAMES.iter().map(|s| s.to_string()).collect()
    }

    fn observe(c: &Chain, sim: &mut ChainSim, out: &mut Vec<f64>) {
        let (c, x) = (&c.params, &sim.state.x);
        let length: f64 = (1..c.beads)
            .map(|i| {
                (0..3)
                    .map(|a| (x[i][a] - x[i - 1][a]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .sum();
        let kinetic: f64 = sim
            .state
            .v
            .iter()
            .flatten()
            .map(|v| 0.5 * c.mass * v * v)
            .sum();
        let potential = forces(c, x, &mut vec![[0.0; 3]; c.beads]);
        out.clear();
        out.extend([
            x[c.beads - 1][2],
            length - (c.beads - 1) as f64 * c.rest_length,
            kinetic,
            potential,
            kinetic + potential,
        ]);
    }

    fn positions(sim: &ChainSim) -> &[Vec3] {
        &sim.state.x
    }

    fn scene_style(c: &Chain) -> SceneStyle {
        let c = &c.params;
        SceneStyle {
            entity: "chain".into(),
            pairs: (1..c.beads as u32).map(|i| [i - 1, i]).collect(),
            colours: (0..c.beads)
                .map(|i| {
                    if i == 0 {
                        [0.5, 0.5, 0.5, 1.0]
                    } else {
                        [0.2, 0.5, 0.9, 1.0]
                    }
                })
                .collect(),
            bead_diameter: 0.3 * c.rest_length,
            floor_height: None,
            floor_half_width: 0.0,
        }
    }
}

/// What the chain does exactly: its tip height at rest, and the time constant of its slowest
/// mode (when overdamped; `None` when it oscillates).
pub fn exact(c: &Chain) -> (f64, Option<f64>) {
    let c = &c.params;
    let m_beads = (c.beads - 1) as f64;
    let weight = c.mass * c.gravity / c.stiffness;
    let tip = -(m_beads * c.rest_length + weight * m_beads * (m_beads + 1.0) / 2.0);
    let angle = std::f64::consts::PI / (2.0 * (2.0 * m_beads + 1.0));
    let omega2 = 4.0 * c.stiffness / c.mass * angle.sin().powi(2);
    let half_rate = c.drag / (2.0 * c.mass);
    let disc = half_rate * half_rate - omega2;
    let tau = (disc > 0.0).then(|| 1.0 / (half_rate - disc.sqrt()));
    (tip, tau)
}

/// The analysis of a recording: the tip's last height, and the time constant of its approach
/// to rest fitted (`analyze`'s exponential fit) from the time its distance to the last height
/// has fallen to a fifth of the start's, with the exact values beside them.
#[derive(Debug, Clone, Serialize)]
pub struct ChainResult {
    /// Tip height at the last sample.
    pub tip_final: f64,
    /// Tip height at rest, exactly.
    pub tip_exact: f64,
    /// Fitted time constant of the approach.
    pub tau_fit: f64,
    /// Its standard error.
    pub tau_sigma: f64,
    /// The slowest mode's time constant, exactly (overdamped chains).
    pub tau_exact: Option<f64>,
}

/// Analyses the samples of a recording (clock, values in [`Model::observable_names`] order).
pub fn analyse(c: &Chain, samples: &[(Clock, Vec<f64>)]) -> Result<ChainResult, String> {
    let (first, last) = match (samples.first(), samples.last()) {
        (Some(f), Some(l)) if samples.len() >= 10 => (f.1[0], l.1[0]),
        _ => return Err(format!("{} samples: too few to analyse", samples.len())),
    };
    let from = samples
        .iter()
        .position(|(_, v)| (v[0] - last).abs() < 0.2 * (first - last).abs())
        .unwrap_or(0);
    let t0 = samples[from].0.time;
    let (s, z): (Vec<f64>, Vec<f64>) = samples[from..]
        .iter()
        .map(|(clock, v)| (clock.time - t0, v[0]))
        .unzip();
    let accept = analyze::fit::exponential::Acceptance {
        min_r_squared: 0.99,
        max_tau_over_span: 1.0,
        max_relative_sigma: 0.01,
    };
    let fit = analyze::fit::exponential::fit_rise(&s, &z, accept).map_err(|e| e.to_string())?;
    let (tip_exact, tau_exact) = exact(c);
    Ok(ChainResult {
        tip_final: last,
        tip_exact,
        tau_fit: fit.tau,
        tau_sigma: fit.tau_sigma,
        tau_exact,
    })
}
