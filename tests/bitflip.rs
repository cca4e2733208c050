//! The bit-flip campaign over every binary format we read: network files, Hydra and micelle
//! checkpoints, finished MCAP recordings.
//!
//! Two campaigns per framed format:
//! - *damage*: single-bit flips of a valid file (seeded; a third in the first 64 bytes, where
//!   the header is, the rest anywhere), each fed to the reader. Every flip must be refused,
//!   none may panic, and none may be accepted with contents that differ from the original's
//!   (a flip is accepted only if the decoded value is identical).
//! - *edited*: a payload bit flipped and the file resealed with a correct checksum, as an
//!   editor or a wrong writer would leave it. What the validation accepts must then run (a few
//!   steps of `run`/`resume`, the geometry check and the analysis) without a panic.
//!
//! For MCAP the damage campaign also compares what the reader returns with the original
//! recording. The counts are printed (`--nocapture`); the by-hand campaign of ≥ 10⁵ flips per
//! format is the ignored test [`by_hand_campaign`] (`docs/reliability.md`).

use hydra::network::Network;

use hydra::trajectory::Checkpoint;
use micelle::trajectory::MicelleCheckpoint;
use std::path::PathBuf;

#[path = "bitflip/campaign.rs"]
mod campaign;
use campaign::{Outcome, campaign, edited_campaign, quiet_panics, report};

// ---------------------------------------------------------------------------------------------
// the files

fn small_network() -> Network {
    workspace_tests::default_network(&[
        "tube.rings=6",
        "tube.shoulder_rings=2",
        "tube.beads_per_ring=6",
        "integrator.duration=3",
        "output.state_interval=0.5",
    ])
}

fn hydra_checkpoint(net: &Network) -> Checkpoint {
    let n = net.bead_count();
    Checkpoint {
        network: net.clone(),
        step: 10,
        time: 10.0 * net.plan.time_step,
        x: net.positions.clone(),
        v: vec![[0.0; 3]; n],
        f_prev: vec![[0.0; 3]; n],
        slow_since: None,
    }
}

fn micelle_checkpoint() -> (micelle::spec::MicelleSpec, MicelleCheckpoint) {
    let spec = workspace_tests::small_micelle_spec(&[
        "equilibration.steps=40",
        "equilibration.warmup_steps=10",
        "shear.steps=40",
        "analysis.discard_steps=0",
    ]);
    let sys = micelle::build::build(&spec).expect("build");
    let start = micelle::run::initial_state(&sys);
    let cp = MicelleCheckpoint {
        frame: micelle::trajectory::MicelleFrame {
            step: 0,
            time: 0.0,
            x: start.x.clone(),
            v: start.v.clone(),
            zone: start.zone.clone(),
        },
        block: Default::default(),
        list_reference: start.x.clone(),
        list_builds: 0,
        system: sys,
    };
    (spec, cp)
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("somersault-bitflip-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp dir");
    dir.join(name)
}

/// A finished recording of `net`, written to `name` (one name per test: they run in parallel).
fn finished_recording(net: &Network, name: &str) -> Vec<u8> {
    let path = tmp(name);
    workspace_tests::record_run(net, &path);
    std::fs::read(&path).expect("recorded")
}

// ---------------------------------------------------------------------------------------------
// readers, classified

fn read_network(bytes: &[u8], original: &Network) -> Outcome {
    use hydra::network::file::NetworkFileError as E;
    match hydra::network::file::from_bytes(bytes, "flipped.net") {
        Ok(net) if &net == original => Outcome::Identical,
        Ok(_) => Outcome::Changed,
        Err(E::Damaged { .. }) => Outcome::Damaged,
        Err(E::NotANetwork { .. }) => Outcome::Magic,
        Err(E::Version { .. }) => Outcome::Version,
        Err(E::Corrupt { .. }) => Outcome::Body,
        Err(E::Invalid { .. }) => Outcome::Invalid,
        Err(e) => Outcome::Other(e.to_string()),
    }
}

fn checkpoint_outcome<T: PartialEq>(
    r: Result<T, record::RecordError>,
    original: &T,
) -> (Outcome, Option<T>) {
    use record::RecordError as E;
    match r {
        Ok(cp) if &cp == original => (Outcome::Identical, Some(cp)),
        Ok(cp) => (Outcome::Changed, Some(cp)),
        Err(E::Damaged { .. }) => (Outcome::Damaged, None),
        Err(E::Checkpoint { detail, .. }) => (
            if detail.contains("invalid checkpoint") {
                Outcome::Invalid
            } else if detail.contains("format version") {
                Outcome::Version
            } else if detail.contains("does not decode") {
                Outcome::Body
            } else if detail.contains("magic") {
                Outcome::Magic
            } else {
                Outcome::Other(detail)
            },
            None,
        ),
        Err(e) => (Outcome::Other(e.to_string()), None),
    }
}

/// What the reader returns, as text, for comparing a flipped file's reading with the
/// original's (floats print exactly).
fn digest(rec: &hydra::record::HydraRecording) -> String {
    format!(
        "{:?}|{:?}|{:?}|{:?}|{:?}|{}|{:?}",
        rec.metadata,
        rec.attachments,
        rec.states,
        rec.observables,
        rec.channels,
        rec.finished,
        rec.damage
    )
}

fn read_mcap(bytes: &[u8], original: &str) -> Outcome {
    match hydra::record::read_bytes(bytes, "flipped.mcap") {
        Ok(rec) if rec.damaged.is_some() => {
            assert!(!rec.finished, "a damaged file reads as finished");
            Outcome::Damaged
        }
        Ok(rec) if digest(&rec) == original => Outcome::Identical,
        Ok(_) => Outcome::Changed,
        Err(record::RecordError::Damaged { .. }) => Outcome::Damaged,
        Err(record::RecordError::NotMcap { .. }) => Outcome::Magic,
        Err(e) => Outcome::Other(e.to_string()),
    }
}

// ---------------------------------------------------------------------------------------------
// what an accepted edit must survive

fn exercise_network(net: &Network) {
    let mut sink = hydra::trajectory::MemorySink::default();
    let options = runner::RunOptions {
        steps: Some(30),
        ..Default::default()
    };
    let _ = hydra::run::run(net, &mut sink, &options, &mut |_, _| {});
    let _ = hydra::analyze::geometry::check(net, &net.positions);
    let mut rec = hydra::record::HydraRecording {
        observables: sink.observables,
        states: sink.states,
        ..Default::default()
    };
    rec.attachments.insert(
        hydra::record::NETWORK_ATTACHMENT.to_string(),
        hydra::network::file::to_bytes(net),
    );
    let _ = hydra::analyze::run::analyze(&rec, "edited");
}

fn exercise_checkpoint(cp: &Checkpoint) {
    let mut sink = hydra::trajectory::MemorySink::default();
    let options = runner::RunOptions {
        steps: Some(cp.step.saturating_add(30)),
        ..Default::default()
    };
    let _ = hydra::run::resume(cp, &mut sink, &options, &mut |_, _| {});
    let _ = hydra::analyze::geometry::check(&cp.network, &cp.x);
}

fn exercise_micelle(cp: &MicelleCheckpoint) {
    // `resume` runs what the checkpoint's system carries (validated when it was read)
    let mut sink = micelle::trajectory::MicelleMemory::default();
    let options = micelle::run::MicelleRunOptions {
        steps: Some(cp.frame.step.saturating_add(3)),
        ..Default::default()
    };
    let _ = micelle::run::resume(cp, &mut sink, &options, &mut |_, _| {});
}

// ---------------------------------------------------------------------------------------------
// the campaigns

struct Files {
    net: Network,
    net_bytes: Vec<u8>,
    cp: Checkpoint,
    cp_bytes: Vec<u8>,
    mcp: MicelleCheckpoint,
    mcp_bytes: Vec<u8>,
    mcap: Vec<u8>,
    mcap_digest: String,
}

fn files() -> Files {
    let net = small_network();
    let cp = hydra_checkpoint(&net);
    let (_, mcp) = micelle_checkpoint();
    let mcap = finished_recording(&net, "campaign.mcap");
    let rec = hydra::record::read_bytes(&mcap, "run.mcap").expect("read");
    assert!(rec.finished && rec.damaged.is_none());
    Files {
        net_bytes: hydra::network::file::to_bytes(&net),
        cp_bytes: hydra::record::checkpoint::to_bytes(&cp),
        mcp_bytes: micelle::record::checkpoint::to_bytes(&mcp),
        mcap_digest: digest(&rec),
        net,
        cp,
        mcp,
        mcap,
    }
}

/// Runs the damage campaign (`n` flips per format) and the edited campaign (`edits` per framed
/// format); asserts 0 panics and 0 silent changes, and that every damage flip is refused.
fn run_campaigns(n: usize, edits: usize) {
    quiet_panics();
    let f = files();
    println!(
        "files: network {} B, Hydra checkpoint {} B, micelle checkpoint {} B, MCAP {} B",
        f.net_bytes.len(),
        f.cp_bytes.len(),
        f.mcp_bytes.len(),
        f.mcap.len()
    );
    let damage = [
        (
            "network",
            campaign(&f.net_bytes, n, 1, &|b| read_network(b, &f.net)),
        ),
        (
            "Hydra checkpoint",
            campaign(&f.cp_bytes, n, 2, &|b| {
                checkpoint_outcome(
                    hydra::record::checkpoint::from_bytes(b, "flipped.ckpt"),
                    &f.cp,
                )
                .0
            }),
        ),
        (
            "micelle checkpoint",
            campaign(&f.mcp_bytes, n, 3, &|b| {
                checkpoint_outcome(
                    micelle::record::checkpoint::from_bytes(b, "flipped.ckpt"),
                    &f.mcp,
                )
                .0
            }),
        ),
        (
            "MCAP",
            campaign(&f.mcap, n, 4, &|b| read_mcap(b, &f.mcap_digest)),
        ),
    ];
    for (what, t) in &damage {
        report(&format!("damage, {what}"), t);
        assert_eq!(t.panics, 0, "{what}: {:?}", t.panic_examples);
        assert_eq!(
            t.count("changed"),
            0,
            "{what}: a flip changed the contents unreported"
        );
        // no single flip passes: in a framed file the CRC-32 catches every one in the payload,
        // the length and CRC fields fail their comparison, a flipped magic or version is
        // recognised as ours; in MCAP the CRCs cover every byte but the magic (recognised as
        // ours when a bit or two off) and the fields of DataEnd and the footer, whose damage
        // breaks the structure checks
        assert_eq!(t.count("damaged"), t.flips, "{what}: {:?}", t.by);
    }
    if edits == 0 {
        return;
    }
    let edited = [
        (
            "network",
            edited_campaign(
                &f.net_bytes,
                &hydra::network::file::MAGIC,
                hydra::network::file::FORMAT_VERSION,
                edits,
                5,
                &|b| {
                    let o = read_network(b, &f.net);
                    if o == Outcome::Changed
                        && let Ok(net) = hydra::network::file::from_bytes(b, "edited")
                    {
                        exercise_network(&net);
                    }
                    o
                },
            ),
        ),
        (
            "Hydra checkpoint",
            edited_campaign(
                &f.cp_bytes,
                &hydra::record::checkpoint::MAGIC,
                hydra::record::checkpoint::VERSION,
                edits,
                6,
                &|b| {
                    let (o, cp) = checkpoint_outcome(
                        hydra::record::checkpoint::from_bytes(b, "edited"),
                        &f.cp,
                    );
                    if let Some(cp) = cp {
                        exercise_checkpoint(&cp);
                    }
                    o
                },
            ),
        ),
        (
            "micelle checkpoint",
            edited_campaign(
                &f.mcp_bytes,
                &micelle::record::checkpoint::MAGIC,
                micelle::record::checkpoint::VERSION,
                edits,
                7,
                &|b| {
                    let (o, cp) = checkpoint_outcome(
                        micelle::record::checkpoint::from_bytes(b, "edited"),
                        &f.mcp,
                    );
                    if let Some(cp) = cp {
                        exercise_micelle(&cp);
                    }
                    o
                },
            ),
        ),
    ];
    for (what, t) in &edited {
        report(&format!("edited, {what}"), t);
        assert_eq!(t.panics, 0, "{what}: {:?}", t.panic_examples);
        assert_eq!(
            t.count("damaged"),
            0,
            "{what}: a resealed file was called damaged"
        );
    }
}

#[test]
fn every_single_bit_flip_of_every_binary_format_is_refused_and_nothing_panics() {
    run_campaigns(300, 150);
}

/// The by-hand campaign: `BITFLIPS` flips per format (default 100 000) and a tenth of that in
/// edited files. `nice -n 19 cargo test --release -p workspace-tests --test bitflip --
/// --ignored --nocapture`.
#[test]
#[ignore = "by hand: about 10^5 flips per format"]
fn by_hand_campaign() {
    let n = std::env::var("BITFLIPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    let edits = std::env::var("BITFLIP_EDITS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(n / 10);
    let t0 = std::time::Instant::now();
    run_campaigns(n, edits);
    println!("wall time {:.1} s", t0.elapsed().as_secs_f64());
}

// ---------------------------------------------------------------------------------------------
// one test per failure seen on main (each written against the API main has, so that it can be
// run there: it panics or fails its assertion on main)

/// The byte and bit where `a` and `b` differ last (past the header, whose checksum also
/// differs), when they differ by a single bit there.
fn payload_flip(a: &[u8], b: &[u8]) -> (usize, u8) {
    assert_eq!(a.len(), b.len());
    let at = (0..a.len())
        .rev()
        .find(|&k| a[k] != b[k])
        .expect("they differ");
    let x = a[at] ^ b[at];
    assert_eq!(x.count_ones(), 1, "more than one bit differs");
    (at, x.trailing_zeros() as u8)
}

#[test]
fn a_spring_endpoint_flip_that_crashed_the_geometry_check_is_refused() {
    let net = small_network();
    let bpr = net.beads_per_ring as usize;
    let last_ring = net.rings as usize - 1;
    // an axial spring whose first bead, one bit flipped, lands in the last ring: the geometry
    // check then looks up the ring after the last (an index out of bounds on main)
    let (k, bead) = net
        .springs
        .iter()
        .enumerate()
        .filter(|(_, s)| s.family == hydra::network::Family::Axial && s.i < 128)
        .find_map(|(k, s)| {
            (0..7)
                .map(|b| s.i ^ (1 << b))
                .find(|&i| i as usize / bpr == last_ring && i != s.j)
                .map(|i| (k, i))
        })
        .expect("such a spring");
    let mut edited = net.clone();
    edited.springs[k].i = bead;
    let bytes = hydra::network::file::to_bytes(&net);
    let (at, bit) = payload_flip(&bytes, &hydra::network::file::to_bytes(&edited));
    let mut flipped = bytes.clone();
    flipped[at] ^= 1 << bit;
    match hydra::network::file::from_bytes(&flipped, "flipped.net") {
        Err(e) => assert!(e.to_string().contains("damaged"), "{e}"),
        Ok(read) => {
            // main: accepted, and the check that every run's summary makes panics
            let _ = hydra::analyze::geometry::check(&read, &read.positions);
            panic!("a flipped spring endpoint was accepted");
        }
    }
    // the same edit written with a valid checksum is refused by the validation
    let err =
        hydra::network::file::from_bytes(&hydra::network::file::to_bytes(&edited), "edited.net")
            .map(|n| hydra::analyze::geometry::check(&n, &n.positions))
            .expect_err("an axial spring out of the last ring");
    assert!(err.to_string().contains(&format!("springs[{k}]")), "{err}");
}

#[test]
fn a_monomer_type_flip_that_crashed_the_neighbour_list_build_is_refused() {
    let (_, cp) = micelle_checkpoint();
    let encode = |cp: &MicelleCheckpoint| {
        network::frame::encode(
            &micelle::record::checkpoint::MAGIC,
            micelle::record::checkpoint::VERSION,
            cp,
        )
    };
    // type 0 → 2 or 1 → 3: a type the pair tables do not have (a bin index out of bounds in
    // the neighbour list's counting sort on main)
    let k = cp.system.types.len() / 2;
    let mut edited = cp.clone();
    edited.system.types[k] ^= 2;
    let bytes = encode(&cp);
    let (at, bit) = payload_flip(&bytes, &encode(&edited));
    let resume = |bytes: &[u8], name: &str| {
        let path = tmp(name);
        std::fs::write(&path, bytes).expect("write");
        micelle::record::checkpoint::read(&path).map(|cp| {
            // main: accepted, and building the neighbour list panics
            let state = integrate::langevin::LangevinState {
                x: cp.frame.x.clone(),
                v: cp.frame.v.clone(),
                zone: cp.frame.zone.clone(),
                step: cp.frame.step,
                time: cp.frame.time,
            };
            let _ = micelle::run::assemble(
                &cp.system,
                state,
                Some((&cp.list_reference, cp.list_builds)),
            );
        })
    };
    let mut flipped = bytes.clone();
    flipped[at] ^= 1 << bit;
    let err = resume(&flipped, "flipped-type.ckpt").expect_err("a flipped type was accepted");
    assert!(err.to_string().contains("damaged"), "{err}");
    let err = resume(&encode(&edited), "edited-type.ckpt").expect_err("an edited type");
    assert!(err.to_string().contains(&format!("types[{k}]")), "{err}");
}

/// Byte ranges of the top-level chunk records of an MCAP file.
fn chunks(bytes: &[u8]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut at = 8;
    while at + 9 <= bytes.len() {
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().expect("8 bytes")) as usize;
        if bytes[at] == 0x06 {
            out.push(at..at + 9 + len);
        }
        at += 9 + len;
    }
    out
}

#[test]
fn chunk_flips_that_changed_the_analysis_silently_are_reported_as_damage() {
    let net = small_network();
    let bytes = finished_recording(&net, "chunks.mcap");
    let original = hydra::record::read_bytes(&bytes, "run.mcap").expect("read");
    assert!(original.finished);
    let result = |rec: &hydra::record::HydraRecording| {
        hydra::analyze::run::analyze(rec, "run.mcap")
            .ok()
            .and_then(|r| serde_json::to_string(&r).ok())
    };
    let expected = result(&original);
    // one bit of every byte of the first chunk (its header, its CRC, its compressed records)
    let chunk = chunks(&bytes).into_iter().next().expect("a chunk");
    let (mut silent, mut unreported) = (Vec::new(), Vec::new());
    let mut flipped = bytes.clone();
    for at in chunk {
        flipped[at] ^= 0x10;
        let rec = hydra::record::read_bytes(&flipped, "flipped.mcap");
        flipped[at] ^= 0x10;
        let Ok(rec) = rec else { continue };
        // main: no damage reported, the file reads as finished, and the analysis differs
        if rec.damage.is_none() && rec.finished {
            unreported.push(at);
            if result(&rec) != expected {
                silent.push(at);
            }
        }
    }
    assert!(
        silent.is_empty(),
        "{} flips changed the analysis without a word, at bytes {:?} ...",
        silent.len(),
        &silent[..silent.len().min(12)]
    );
    assert!(
        unreported.is_empty(),
        "{} flips were not reported, at bytes {:?} ...",
        unreported.len(),
        &unreported[..unreported.len().min(12)]
    );
}

#[test]
fn older_versions_are_refused_with_what_to_do_but_recordings_of_older_builds_still_analyse() {
    // the layout before the checksum: magic, version, then the same postcard payload
    let unsealed = |sealed: &[u8], version: u32| {
        let mut b = sealed[..8].to_vec();
        b.extend_from_slice(&version.to_le_bytes());
        b.extend_from_slice(&sealed[network::frame::HEADER_LEN..]);
        b
    };
    let net = small_network();
    let legacy = workspace_tests::legacy_network(&net);
    let old = unsealed(
        &network::frame::seal(&hydra::network::file::MAGIC, 2, &legacy),
        2,
    );
    let err = hydra::network::file::from_bytes(&old, "old.net").expect_err("a version 2 file");
    assert!(
        err.to_string().contains("version 2") && err.to_string().contains("rebuild"),
        "{err}"
    );
    // a recording of an older build carries such a network; its attachment CRC covers it
    assert_eq!(
        hydra::network::file::from_attachment(&old, "old.mcap").expect("attached"),
        net
    );
    // a network file of format 3 (sealed, before the label) is upgraded from its spec
    let v3 = network::frame::seal(
        &hydra::network::file::MAGIC,
        hydra::network::file::UNLABELLED_VERSION,
        &legacy,
    );
    assert_eq!(
        hydra::network::file::from_bytes(&v3, "old3.net").expect("format 3 reads"),
        net
    );
    let cp = hydra_checkpoint(&net);
    // and so is a Hydra checkpoint of format 3
    let mut payload = legacy.clone();
    payload.extend(
        postcard::to_allocvec(&(cp.step, cp.time, &cp.x, &cp.v, &cp.f_prev, cp.slow_since))
            .expect("postcard"),
    );
    let v3 = network::frame::seal(&hydra::record::checkpoint::MAGIC, 3, &payload);
    assert_eq!(
        hydra::record::checkpoint::from_bytes(&v3, "old3.ckpt").expect("format 3 resumes"),
        cp
    );
    let path = tmp("old.ckpt");
    std::fs::write(
        &path,
        unsealed(&hydra::record::checkpoint::to_bytes(&cp), 2),
    )
    .expect("write");
    let err = hydra::record::checkpoint::read(&path).expect_err("a version 2 checkpoint");
    assert!(err.to_string().contains("cannot resume"), "{err}");
    let (_, mcp) = micelle_checkpoint();
    let mut rec = micelle::record::MicelleRecording::default();
    rec.attachments.insert(
        "system.bin".into(),
        unsealed(
            &network::frame::seal(
                &micelle::system::MAGIC,
                micelle::system::UNSEALED_VERSION,
                &workspace_tests::legacy_micelle_system(&mcp.system),
            ),
            micelle::system::UNSEALED_VERSION,
        ),
    );
    assert_eq!(
        micelle::analyze::result::system_of(&rec, "old.mcap").expect("attached"),
        mcp.system
    );
    // and a sealed format-2 system, as recordings of the builds just before the sampling
    let sealed_v2 = |sys: &micelle::system::MicelleSystem| {
        network::frame::seal(
            &micelle::system::MAGIC,
            micelle::system::PRE_SAMPLING_VERSION,
            &workspace_tests::legacy_micelle_system(sys),
        )
    };
    rec.attachments
        .insert("system.bin".into(), sealed_v2(&mcp.system));
    assert_eq!(
        micelle::analyze::result::system_of(&rec, "old.mcap").expect("attached"),
        mcp.system
    );
}

#[test]
fn an_older_file_whose_embedded_spec_lacks_what_the_upgrade_needs_is_refused_naming_it() {
    // the upgrade of an older layout reads the values the new one carries from the embedded
    // spec; an edited spec without them is refused, naming the missing table or field
    let (_, mcp) = micelle_checkpoint();
    let mut sys = mcp.system.clone();
    sys.spec_toml = sys.spec_toml.replace("[shear]", "[shear_renamed]");
    let old = network::frame::seal(
        &micelle::system::MAGIC,
        micelle::system::PRE_SAMPLING_VERSION,
        &workspace_tests::legacy_micelle_system(&sys),
    );
    let err = micelle::system::from_bytes(&old, "old.system").expect_err("no [shear] table");
    assert!(
        err.to_string().contains("old.system") && err.to_string().contains("shear"),
        "{err}"
    );
    let mut net = small_network();
    net.spec_toml = net.spec_toml.replace("strain = ", "strain_renamed = ");
    let old = network::frame::seal(
        &hydra::network::file::MAGIC,
        hydra::network::file::UNLABELLED_VERSION,
        &workspace_tests::legacy_network(&net),
    );
    let err = hydra::network::file::from_bytes(&old, "old.net").expect_err("no elasticity.strain");
    assert!(
        err.to_string().contains("old.net") && err.to_string().contains("strain"),
        "{err}"
    );
}
