//! Recording: a run written to MCAP reads back bit for bit, and a cut-off file is recovered.

use hydra::record::writer::{Recorder, RunHeader, RunStatus};
use hydra::trajectory::{MemorySink, Observables, StateFrame};
use trajectory::Sink;

/// Feeds a recorder and a memory sink together.
struct Both<'a> {
    recorder: &'a mut Recorder,
    memory: MemorySink,
}

impl Sink<StateFrame, Observables> for Both<'_> {
    type Error = record::RecordError;
    fn state(&mut self, frame: &StateFrame) -> Result<(), Self::Error> {
        let _ = self.memory.state(frame);
        self.recorder.state(frame)
    }
    fn observables(&mut self, sample: &Observables) -> Result<(), Self::Error> {
        let _ = self.memory.observables(sample);
        self.recorder.observables(sample)
    }
    fn scene(&mut self, time: f64, x: &[[f64; 3]], zone: &[u8]) -> Result<(), Self::Error> {
        self.recorder.scene(time, x, zone)
    }
}

fn short_run(path: &std::path::Path) -> MemorySink {
    let net =
        workspace_tests::default_network(&["integrator.duration=40", "output.state_interval=0.5"]);
    let header = RunHeader {
        metadata: vec![(
            "run".into(),
            [("spec_toml".to_string(), net.spec_toml.clone())].into(),
        )],
        attachments: vec![(
            "spec.toml".into(),
            "application/toml".into(),
            net.spec_toml.clone().into_bytes(),
        )],
        time_unit_s: net.units.time_s,
        scene: Some(hydra::record::scene_style(&net)),
    };
    let mut recorder = Recorder::create(path, &header).expect("create");
    let mut both = Both {
        recorder: &mut recorder,
        memory: MemorySink::default(),
    };
    let outcome = hydra::run::run(
        &net,
        &mut both,
        &runner::RunOptions::default(),
        &mut |_, _| {},
    )
    .expect("run");
    let memory = both.memory;
    recorder
        .finish(&RunStatus {
            outcome: "completed".into(),
            steps: outcome.steps,
            message: String::new(),
        })
        .expect("finish");
    memory
}

#[test]
fn states_read_back_bit_for_bit() {
    let dir = std::env::temp_dir().join(format!("somersault-rec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp");
    let path = dir.join("run.mcap");
    let memory = short_run(&path);
    assert!(
        !Recorder::partial_path(&path).exists(),
        "the .part file is renamed on finish"
    );
    let rec = hydra::record::read(&path).expect("read");
    assert!(rec.finished && rec.damage.is_none());
    assert_eq!(
        rec.status()
            .and_then(|s| s.get("outcome"))
            .map(String::as_str),
        Some("completed")
    );
    assert_eq!(rec.states.len(), memory.states.len());
    for (a, b) in rec.states.iter().zip(&memory.states) {
        assert_eq!(a.step, b.step);
        assert_eq!(a.time.to_bits(), b.time.to_bits());
        let bits = |v: &[[f64; 3]]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a.x), bits(&b.x));
        assert_eq!(bits(&a.v), bits(&b.v));
    }
    assert_eq!(rec.observables, memory.observables);
    assert!(rec.metadata["run"].contains_key("spec_toml"));
    assert!(rec.attachments.contains_key("spec.toml"));

    // Cut the file in the middle: what was in complete chunks is recovered, and it says so.
    let bytes = std::fs::read(&path).expect("bytes");
    let cut = &bytes[..bytes.len() / 2];
    let partial = hydra::record::read_bytes(cut, "cut.mcap").expect("recover");
    assert!(!partial.finished && partial.damage.is_some());
    assert!(!partial.states.is_empty() && partial.states.len() < rec.states.len());
    for (a, b) in partial.states.iter().zip(&rec.states) {
        assert_eq!(a, b);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Checks a shipped layout: its 3D panels show `scene_topics`, its plots name fields of the
/// observables schema on `observables_topic` (array indices allowed), every panel is placed.
fn check_layout(
    file: &str,
    scene_topics: &[&str],
    observables_topic: &str,
    schema: serde_json::Value,
) -> usize {
    let path = workspace_tests::root().join(file);
    let text = std::fs::read_to_string(&path).expect("layout");
    let layout: serde_json::Value = serde_json::from_str(&text).expect("layout is JSON");
    let configs = layout["configById"].as_object().expect("configById");
    let fields = schema["properties"].as_object().expect("observable fields");
    let mut plotted = 0;
    for (id, config) in configs {
        if id.starts_with("3D!") {
            for topic in scene_topics {
                assert!(
                    config["topics"].get(*topic).is_some(),
                    "{file}: {id} does not show {topic}"
                );
            }
        }
        for p in config["paths"].as_array().into_iter().flatten() {
            let value = p["value"].as_str().expect("path value");
            let field = value
                .strip_prefix(&format!("{observables_topic}."))
                .expect("plots an observable");
            let name = field.split('[').next().unwrap_or(field);
            assert!(
                fields.contains_key(name),
                "{file}: {id} plots unknown field {field}"
            );
            plotted += 1;
        }
    }
    // every panel of the mosaic exists
    let mosaic = layout["layout"].to_string();
    for id in configs.keys() {
        assert!(
            mosaic.contains(id.as_str()),
            "{file}: {id} is not placed in the layout"
        );
    }
    plotted
}

#[test]
fn shipped_foxglove_layouts_name_recorded_topics_and_fields() {
    let hydra = check_layout(
        "data/foxglove/hydra-layout.json",
        &[hydra::record::TOPIC_SCENE],
        hydra::record::TOPIC_OBSERVABLES,
        serde_json::to_value(schemars::schema_for!(Observables)).expect("schema"),
    );
    assert!(hydra >= 5, "energies and tip plots");
    let micelle = check_layout(
        "data/foxglove/micelle-layout.json",
        &[micelle::record::TOPIC_POINTS, micelle::record::TOPIC_BOX],
        micelle::record::TOPIC_OBSERVABLES,
        serde_json::to_value(schemars::schema_for!(
            micelle::trajectory::MicelleObservables
        ))
        .expect("schema"),
    );
    assert!(micelle >= 5, "chain and flow plots");
}

#[test]
fn fuzz_findings_stay_fixed() {
    // inputs the fuzz targets (fuzz/) once crashed on: each reader must answer, not abort
    let dir = workspace_tests::root().join("tests/fixtures/fuzz");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("fuzz fixtures").flatten() {
        let bytes = std::fs::read(entry.path()).expect("fixture");
        let name = entry.path().display().to_string();
        let _ = hydra::record::read_bytes(&bytes, &name);
        let _ = micelle::record::read_bytes(&bytes, &name);
        let _ = record::reader::list_bytes(&bytes, &name);
        let _ = hydra::network::file::from_bytes(&bytes, &name);
        if let Ok(text) = std::str::from_utf8(&bytes) {
            let _ = hydra::spec::HydraSpec::from_toml(text, &name, &[]);
        }
        n += 1;
    }
    assert!(n >= 1);
    // The open finding of the first fuzz campaign: a record *inside* a compressed chunk whose
    // length was corrupted. The guard refuses that chunk before the decoder allocates for it.
    let bytes = std::fs::read(
        workspace_tests::root().join("tests/fixtures/fuzz/mcap-inner-record-length.mcap"),
    )
    .expect("fixture");
    let (usable, why) = record::reader::sane_prefix_for_tests(&bytes);
    assert!(usable < bytes.len());
    // the chunk's CRC no longer matches its records, which is caught first
    assert!(
        why.as_deref().is_some_and(|w| w.contains("CRC mismatch")),
        "{why:?}"
    );
    // with the CRC zeroed ("not computed", as other writers may leave it) the walk over the
    // inner records still refuses the chunk before the decoder allocates for it
    let chunk = 48;
    assert_eq!(bytes[chunk], 0x06, "the fixture's first chunk");
    let mut uncrc = bytes.clone();
    let crc = chunk + 9 + 24;
    uncrc[crc..crc + 4].fill(0);
    let (usable, why) = record::reader::sane_prefix_for_tests(&uncrc);
    assert!(usable < uncrc.len());
    assert!(
        why.as_deref().is_some_and(|w| w.contains("inner record")),
        "{why:?}"
    );
}

#[test]
fn the_guard_passes_whole_files_and_stops_at_a_cut_off_record() {
    let dir = std::env::temp_dir().join(format!("somersault-guard-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join("run.mcap");
    short_run(&path);
    let bytes = std::fs::read(&path).expect("recorded");
    assert_eq!(
        record::reader::sane_prefix_for_tests(&bytes),
        (bytes.len(), None)
    );
    // cut inside the summary section, then append a record claiming 2^60 bytes
    let mut cut = bytes[..bytes.len() / 2].to_vec();
    let (clean, _) = record::reader::sane_prefix_for_tests(&cut);
    cut.truncate(clean);
    cut.extend_from_slice(&[0x01, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x0f]);
    let (usable, why) = record::reader::sane_prefix_for_tests(&cut);
    assert_eq!(usable, clean);
    assert!(why.is_some_and(|w| w.contains("declares")));
    let _ = std::fs::remove_dir_all(&dir);
}
