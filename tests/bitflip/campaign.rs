//! The campaign machinery: a seeded stream of flips, the outcome of one flipped file, the tally
//! of a campaign, and panics counted instead of printed.

use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Mutex;

/// splitmix64: a seeded, portable stream of flip positions.
pub(crate) struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// (byte, bit) of one flip in a file of `len` bytes.
    fn flip(&mut self, len: usize) -> (usize, u8) {
        let r = self.next();
        let span = if r.is_multiple_of(3) {
            len.min(64)
        } else {
            len
        };
        (((r >> 8) % span as u64) as usize, ((r >> 2) % 8) as u8)
    }
}

/// How a reader took one flipped file.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Outcome {
    /// Refused as damaged (checksum, length, or a magic a few bits off).
    Damaged,
    /// Refused as a file of another kind.
    Magic,
    /// Refused for its version.
    Version,
    /// Refused: the payload does not decode.
    Body,
    /// Refused by the validation of the decoded contents.
    Invalid,
    /// Accepted, and the decoded contents equal the original's.
    Identical,
    /// Accepted with contents that differ (the failure this campaign looks for in damage; the
    /// expected result of an edit the validation allows).
    Changed,
    /// Refused with another error (named).
    Other(String),
}

#[derive(Debug, Default, Clone)]
pub(crate) struct Tally {
    pub(crate) flips: usize,
    pub(crate) by: BTreeMap<String, usize>,
    pub(crate) panics: usize,
    /// The first few panic messages and the flips that caused them.
    pub(crate) panic_examples: Vec<String>,
}

impl Tally {
    pub(crate) fn count(&self, name: &str) -> usize {
        self.by.get(name).copied().unwrap_or(0)
    }
}

pub(crate) static PANICS: Mutex<Vec<String>> = Mutex::new(Vec::new());

thread_local! {
    /// Set while this thread feeds flipped files to a reader: its panics are counted, not
    /// printed.
    static IN_CAMPAIGN: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Installs (once) a panic hook that keeps the messages of panics inside a campaign and
/// passes every other panic (a failed assertion) to the default hook.
pub(crate) fn quiet_panics() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if IN_CAMPAIGN.with(|c| c.get()) {
                if let Ok(mut v) = PANICS.lock()
                    && v.len() < 16
                {
                    v.push(info.to_string());
                }
            } else {
                default(info);
            }
        }));
    });
}

/// `f` with this thread's panics counted rather than printed.
pub(crate) fn counted<T>(f: impl FnOnce() -> T) -> std::thread::Result<T> {
    IN_CAMPAIGN.with(|c| c.set(true));
    let r = catch_unwind(AssertUnwindSafe(f));
    IN_CAMPAIGN.with(|c| c.set(false));
    r
}

pub(crate) fn name(o: &Outcome) -> String {
    match o {
        Outcome::Other(_) => "other".into(),
        o => format!("{o:?}").to_lowercase(),
    }
}

/// Flips `n` single bits of `bytes` (seeded) and feeds each result to `read`.
pub(crate) fn campaign(
    bytes: &[u8],
    n: usize,
    seed: u64,
    read: &dyn Fn(&[u8]) -> Outcome,
) -> Tally {
    let mut rng = Rng(seed);
    let mut t = Tally::default();
    let mut flipped = bytes.to_vec();
    for _ in 0..n {
        let (at, bit) = rng.flip(bytes.len());
        flipped[at] ^= 1 << bit;
        t.flips += 1;
        match counted(|| read(&flipped)) {
            Ok(o) => {
                if let Outcome::Other(why) = &o
                    && t.count("other") < 3
                {
                    println!("  other at byte {at} bit {bit}: {why}");
                }
                *t.by.entry(name(&o)).or_default() += 1;
            }
            Err(_) => {
                t.panics += 1;
                if t.panic_examples.len() < 5 {
                    let msg = PANICS.lock().map(|v| v.last().cloned()).ok().flatten();
                    t.panic_examples
                        .push(format!("byte {at} bit {bit}: {}", msg.unwrap_or_default()));
                }
            }
        }
        flipped[at] ^= 1 << bit;
    }
    t
}

/// Flips `n` single bits of the payload of a framed file and reseals it (length and CRC-32
/// recomputed), then feeds each to `read`.
pub(crate) fn edited_campaign(
    bytes: &[u8],
    magic: &[u8; 8],
    version: u32,
    n: usize,
    seed: u64,
    read: &dyn Fn(&[u8]) -> Outcome,
) -> Tally {
    let mut payload = bytes[network::frame::HEADER_LEN..].to_vec();
    let mut rng = Rng(seed);
    let mut t = Tally::default();
    for _ in 0..n {
        let r = rng.next();
        let (at, bit) = ((r >> 8) as usize % payload.len(), (r % 8) as u8);
        payload[at] ^= 1 << bit;
        let sealed = network::frame::seal(magic, version, &payload);
        t.flips += 1;
        match counted(|| read(&sealed)) {
            Ok(o) => *t.by.entry(name(&o)).or_default() += 1,
            Err(_) => {
                t.panics += 1;
                if t.panic_examples.len() < 5 {
                    let msg = PANICS.lock().map(|v| v.last().cloned()).ok().flatten();
                    t.panic_examples.push(format!(
                        "payload byte {at} bit {bit}: {}",
                        msg.unwrap_or_default()
                    ));
                }
            }
        }
        payload[at] ^= 1 << bit;
    }
    t
}

pub(crate) fn report(what: &str, t: &Tally) {
    println!(
        "{what}: {} flips, {:?}, panics {}{}",
        t.flips,
        t.by,
        t.panics,
        if t.panic_examples.is_empty() {
            String::new()
        } else {
            format!(" e.g. {:?}", t.panic_examples)
        }
    );
}
