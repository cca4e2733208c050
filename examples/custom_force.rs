//! A custom pipeline: build the default Hydra network from its spec with an override, add a
//! force of our own (a steady sideways current pushing the body column), integrate, record an
//! MCAP file and analyse it — each stage through a crate's public API, the stepping by the one
//! generic runner (`model::run::run`) on a schedule of our own.
//!
//! Usage: `cargo run --release -p somersault-examples --bin custom-force -- OUT.mcap [CURRENT]`

use hydra::network::Network;
use hydra::run::{Hydra, HydraSim};
use integrate::Vec3;
use integrate::force::Force;
use model::run::Start;
use model::schedule::{Operation, Schedule, Trigger};
use trajectory::Sink;

/// Where our schedule's operations write: the observables and states of a Hydra recording.
struct Writers {
    recorder: hydra::record::writer::Recorder,
}

impl model::run::Sink<Hydra> for Writers {
    type Error = String;

    fn fire(&mut self, op: Operation, net: &Network, sim: &mut HydraSim) -> Result<(), String> {
        let state = &sim.sim.state;
        let written = match op {
            Operation::Observe => self.recorder.observables(&sim.observe(net)),
            Operation::State => self.recorder.state(&hydra::trajectory::StateFrame {
                step: state.step,
                time: state.time,
                x: state.x.clone(),
                v: state.v.clone(),
            }),
            _ => Ok(()),
        };
        written.map_err(|e| e.to_string())
    }
}

/// A uniform current along +y acting on every bead of the body column (not the shoulder):
/// F = c ŷ per bead, V = −c y.
struct Current {
    beads: Vec<usize>,
    strength: f64,
}

impl Force for Current {
    fn name(&self) -> &'static str {
        "current"
    }
    fn accumulate(&mut self, _x: &[Vec3], f: &mut [Vec3]) {
        for &b in &self.beads {
            f[b][1] += self.strength;
        }
    }
    fn energy(&self, x: &[Vec3]) -> f64 {
        self.beads.iter().map(|&b| -self.strength * x[b][1]).sum()
    }
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().collect();
    let out = std::path::PathBuf::from(
        args.get(1)
            .ok_or("usage: custom-force OUT.mcap [CURRENT]")?,
    );
    let strength: f64 = args
        .get(2)
        .map_or(Ok(1e-3), |s| s.parse().map_err(|_| "CURRENT: a number"))?;

    // 1. spec -> network (a shorter run than the default)
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let spec = hydra::spec::HydraSpec::load(
        &root.join("data/hydra/default.toml"),
        &["integrator.duration=200".to_string()],
    )
    .map_err(|e| e.to_string())?;
    let net = hydra::build::build(&spec).map_err(|e| e.to_string())?;

    // 2. the simulation with our force added to the network's own
    let body: Vec<usize> = (0..net.bead_count())
        .filter(|&b| net.ring_of(b) >= net.shoulder_rings && !net.anchored[b])
        .collect();
    let current = Current {
        beads: body,
        strength,
    };
    let sim = hydra::run::assemble(&net, vec![Box::new(current)]);
    let steps = net.plan.steps;
    let mut sim = HydraSim::new(&net, sim, None, steps);

    // 3. integrate and record through the generic runner: our own schedule (observables every
    //    200 steps, states every 2000, both at the end too) into a sink of our own
    let schedule = Schedule {
        steps,
        operations: vec![
            (Operation::Observe, Trigger::every(200)),
            (Operation::Observe, Trigger::At(steps)),
            (Operation::State, Trigger::every(2000)),
            (Operation::State, Trigger::At(steps)),
        ],
    };
    let recorder =
        hydra::record::writer::Recorder::create(&out, &hydra::record::header(&net, None))
            .map_err(|e| e.to_string())?;
    let mut writers = Writers { recorder };
    model::run::run::<Hydra, _>(
        &net,
        &mut sim,
        &schedule,
        &mut writers,
        &|| false,
        Start::Fire,
    )
    .map_err(|e| e.to_string())?;
    let written = writers
        .recorder
        .finish(&hydra::record::writer::RunStatus {
            outcome: "completed".into(),
            steps,
            message: format!("custom-force example, current {strength} su per body bead"),
        })
        .map_err(|e| e.to_string())?;

    // 4. analyse the recording like any other run
    let rec = hydra::record::read(&written).map_err(|e| e.to_string())?;
    let last = rec.observables.last().ok_or("no observables")?;
    let result = hydra::analyze::run::analyze(&rec, &written.display().to_string())
        .map_err(|e| e.to_string())?;
    println!(
        "current {strength}: {} steps recorded to {}; basal tip at t = {:.1} su: x = {:.3}, y = {:.3}, z = {:.3} su; contraction ends at t_c = {}",
        steps,
        written.display(),
        last.time,
        last.tip_x,
        last.tip_y,
        last.tip_height,
        result
            .contraction
            .t_c
            .map_or("n/a".to_string(), |t| format!("{t:.3} su"))
    );
    Ok(())
}
