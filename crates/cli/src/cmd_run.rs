//! `somersault run`: spec or network → MCAP trajectory, with a printed summary.

use crate::{source, summary};
use record::writer::{Recorder, RunHeader, RunStatus};
use std::collections::BTreeMap;
use std::path::Path;
use trajectory::{MemorySink, Observables, Sink, StateFrame};

/// The recorder (if any) plus an in-memory copy of the observables for the summary.
struct Tee {
    recorder: Option<Recorder>,
    memory: MemorySink,
}

impl Sink for Tee {
    type Error = record::RecordError;
    fn state(&mut self, frame: &StateFrame) -> Result<(), Self::Error> {
        self.recorder.as_mut().map_or(Ok(()), |r| r.state(frame))
    }
    fn observables(&mut self, sample: &Observables) -> Result<(), Self::Error> {
        let _ = self.memory.observables(sample);
        self.recorder
            .as_mut()
            .map_or(Ok(()), |r| r.observables(sample))
    }
    fn scene(&mut self, time: f64, x: &[[f64; 3]]) -> Result<(), Self::Error> {
        self.recorder.as_mut().map_or(Ok(()), |r| r.scene(time, x))
    }
}

/// The metadata and attachments recorded with every run.
pub fn run_header(net: &network::Network, spec_text: Option<&str>) -> RunHeader {
    let run = BTreeMap::from([
        ("kind".to_string(), "hydra".to_string()),
        ("spec_toml".to_string(), net.spec_toml.clone()),
        (
            "seed".to_string(),
            "none (the Hydra model has no random numbers)".to_string(),
        ),
        ("code_version".to_string(), net.code_version.clone()),
        (
            "network_format_version".to_string(),
            network::file::FORMAT_VERSION.to_string(),
        ),
        (
            "time_step_su".to_string(),
            format!("{:e}", net.plan.time_step),
        ),
        ("steps_planned".to_string(), net.plan.steps.to_string()),
    ]);
    let u = &net.units;
    let mut units = BTreeMap::new();
    for row in u.table() {
        units.insert(
            format!("{} [{}]", row.dimension, row.unit),
            format!("{:e}", row.si),
        );
    }
    units.insert("xi".into(), format!("{:e}", u.xi));
    units.insert("drag_sim".into(), format!("{:e}", u.drag_sim));
    units.insert("gravity_sim".into(), format!("{:e}", u.gravity_sim));
    units.insert("log_time".into(), "nanoseconds of physical time".into());
    let r = &net.report;
    let build = BTreeMap::from([
        ("k0".to_string(), format!("{:e}", r.k0)),
        ("alpha".to_string(), format!("{}", r.alpha)),
        (
            "target_energy".to_string(),
            format!("{:e}", r.target_energy),
        ),
        ("pose_energy".to_string(), format!("{:e}", r.pose_energy)),
        (
            "pose_energy_shoulder".to_string(),
            format!("{:e}", r.pose_energy_shoulder),
        ),
        (
            "strain_shoulder".to_string(),
            format!("{}", r.strain_shoulder),
        ),
        ("strain_body".to_string(), format!("{}", r.strain_body)),
        ("length".to_string(), format!("{}", r.length)),
        ("radius".to_string(), format!("{}", r.radius)),
        (
            "elastogravity_body".to_string(),
            format!("{}", r.elastogravity_body),
        ),
        ("beads".to_string(), net.bead_count().to_string()),
        ("springs".to_string(), net.springs.len().to_string()),
    ]);
    let mut attachments = vec![(
        "network.toml".to_string(),
        "application/toml".to_string(),
        net.spec_toml.clone().into_bytes(),
    )];
    if let Some(text) = spec_text {
        attachments.insert(
            0,
            (
                "spec.toml".to_string(),
                "application/toml".to_string(),
                text.as_bytes().to_vec(),
            ),
        );
    }
    RunHeader {
        metadata: vec![
            ("run".into(), run),
            ("units".into(), units),
            ("build".into(), build),
        ],
        attachments,
        time_unit_s: u.time_s,
    }
}

/// Runs and records.
pub fn run(
    input: &Path,
    out: Option<&Path>,
    steps: Option<u64>,
    sets: &[String],
    csv: Option<&Path>,
    quiet: bool,
) -> Result<(), String> {
    let (net, spec_text) = source::network_from(input, sets)?;
    let recorder = match out {
        Some(path) => Some(
            Recorder::create(path, &run_header(&net, spec_text.as_deref()))
                .map_err(|e| e.to_string())?,
        ),
        None => None,
    };
    let mut tee = Tee {
        recorder,
        memory: MemorySink::default(),
    };
    let options = runner::RunOptions { steps };
    let started = std::time::Instant::now();
    let mut progress = |k: u64, total: u64| {
        if !quiet && k % (total / 10).max(1) == 0 {
            eprintln!("  step {k}/{total}");
        }
    };
    let outcome = runner::run(&net, &mut tee, &options, &mut progress);
    let elapsed = started.elapsed().as_secs_f64();
    let status = match &outcome {
        Ok(o) => RunStatus {
            outcome: "completed".into(),
            steps: o.steps,
            message: String::new(),
        },
        Err(runner::RunError::BlowUp(b)) => RunStatus {
            outcome: "blow-up".into(),
            steps: b.step,
            message: b.to_string(),
        },
        Err(e) => RunStatus {
            outcome: "failed".into(),
            steps: 0,
            message: e.to_string(),
        },
    };
    let written = match tee.recorder.take() {
        Some(r) => Some(r.finish(&status).map_err(|e| e.to_string())?),
        None => None,
    };
    let outcome = outcome.map_err(|e| match &written {
        Some(p) => format!("{e} (trajectory up to this point: {})", p.display()),
        None => e.to_string(),
    })?;
    summary::print(
        &net,
        &tee.memory.observables,
        &outcome.state.x,
        elapsed,
        outcome.steps,
    );
    if let Some(path) = csv {
        summary::write_csv(path, &tee.memory.observables)
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    if let Some(p) = written {
        println!("trajectory: {}", p.display());
    }
    Ok(())
}
