//! Progress as an MD engine shows it: LAMMPS-style thermo lines (a header once, then one line
//! every N steps: step, time, the model's energies and columns, rate, ETA) on stderr when it
//! is not a terminal (a batch job's log), an indicatif bar carrying the same fields when it is,
//! and the same lines in a `--log` file.
//!
//! The lines are cut from the observables samples the run records anyway, so watching a run
//! costs nothing in the stepping loop and cannot change its trajectory: a line is printed at
//! the first sample at or after each multiple of N, with that sample's step and time (the
//! values on a line are those of that step, never older). N below the recording cadence thus
//! gives one line per sample.

use crate::staged::Staged;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

/// The `--thermo` value: a step count, or a time with its unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Every {
    /// Every this many steps.
    Steps(u64),
    /// Every this much simulated time.
    Time(f64, TimeUnit),
}

/// The time units `--thermo` accepts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeUnit {
    /// Hydra simulation units.
    Su,
    /// Milliseconds of the Hydra's physical time.
    Ms,
    /// The micelle model's time unit τ.
    Tau,
}

/// Parses `--thermo`: `1000` (steps), `10ms`, `5su` (Hydra) or `50tau` (micelles).
pub fn parse_every(text: &str) -> Result<Every, String> {
    let text = text.trim();
    let allowed = "allowed a whole number of steps (e.g. 1000) or a time with its unit: 10ms or 5su (Hydra), 50tau (micelles)";
    if let Ok(n) = text.parse::<u64>() {
        return if n == 0 {
            Err(format!("{text}: {allowed}, at least 1 step"))
        } else {
            Ok(Every::Steps(n))
        };
    }
    let split = text
        .find(|c: char| c.is_ascii_alphabetic())
        .ok_or_else(|| format!("{text}: {allowed}"))?;
    let (number, unit) = text.split_at(split);
    let unit = match unit {
        "su" => TimeUnit::Su,
        "ms" => TimeUnit::Ms,
        "tau" => TimeUnit::Tau,
        _ => return Err(format!("{text}: unknown unit `{unit}`; {allowed}")),
    };
    match number.trim().parse::<f64>() {
        Ok(t) if t.is_finite() && t > 0.0 => Ok(Every::Time(t, unit)),
        _ => Err(format!("{text}: {allowed}, a positive time")),
    }
}

impl Every {
    /// The cadence in steps, given how long a step is in `unit` (None: that unit does not
    /// apply to this model; `model` names it in the message).
    pub fn steps(
        self,
        step_in: impl Fn(TimeUnit) -> Option<f64>,
        model: &str,
    ) -> Result<u64, String> {
        match self {
            Every::Steps(n) => Ok(n),
            Every::Time(t, unit) => {
                let dt = step_in(unit).ok_or_else(|| {
                    format!(
                        "--thermo: a {model} run counts time in {}; give steps or a time in that unit",
                        if model == "micelle" { "tau" } else { "su or ms" }
                    )
                })?;
                Ok(((t / dt).round() as u64).max(1))
            }
        }
    }
}

/// Lines when there are `planned` steps to go and no `--thermo`: about every 1 % of them, so
/// that a batch job shows progress without being asked.
pub fn default_every(planned: u64) -> u64 {
    (planned / 100).max(1)
}

/// Where the progress goes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Display {
    /// Nothing on the terminal (`--quiet`); a `--log` file is still written.
    Silent,
    /// A progress bar (stderr is a terminal).
    Bar,
    /// Thermo lines on stderr (not a terminal, or `--verbose`).
    Lines,
}

impl Display {
    /// What the verbosity flags and stderr ask for.
    pub fn choose(verbosity: crate::Verbosity) -> Self {
        match verbosity {
            crate::Verbosity::Quiet => Display::Silent,
            crate::Verbosity::Verbose => Display::Lines,
            crate::Verbosity::Normal if std::io::stderr().is_terminal() => Display::Bar,
            crate::Verbosity::Normal => Display::Lines,
        }
    }
}

/// A run's thermo output.
pub struct Thermo {
    columns: &'static [&'static str],
    every: u64,
    next_due: u64,
    first: u64,
    total: u64,
    started: Instant,
    display: Display,
    bar: indicatif::ProgressBar,
    log: Option<Staged>,
    header_shown: bool,
    last_step: Option<u64>,
}

/// Width of a column: its name, at least 10 characters (13 for the phase, which holds
/// `equilibration`).
fn width(name: &str) -> usize {
    if name == "Phase" {
        13
    } else {
        name.len().max(10)
    }
}

impl Thermo {
    /// Thermo output for a run from step `first` to `total` with the model's `columns` (step,
    /// rate and ETA are added), every `every` steps, to `display` and the `log` file.
    pub fn new(
        columns: &'static [&'static str],
        every: u64,
        (first, total): (u64, u64),
        display: Display,
        log: Option<Staged>,
    ) -> Self {
        let bar = if display == Display::Bar {
            let b = indicatif::ProgressBar::new(total);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    // the fields on a line of their own, cut to the terminal's width
                    "{elapsed_precise} [{bar:30}] step {pos}/{len} ({per_sec}, {eta} left)\n{wide_msg}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b.set_position(first);
            b
        } else {
            indicatif::ProgressBar::hidden()
        };
        Self {
            columns,
            every: every.max(1),
            next_due: first,
            first,
            total,
            started: Instant::now(),
            display,
            bar,
            log,
            header_shown: false,
            last_step: None,
        }
    }

    /// The bar, for the runner's progress callback to move (hidden unless on a terminal).
    pub fn bar(&self) -> indicatif::ProgressBar {
        self.bar.clone()
    }

    /// Whether a sample at `step` makes a line (checked before the cells are formatted).
    pub fn due(&self, step: u64) -> bool {
        step >= self.next_due && self.last_step != Some(step)
    }

    /// Writes one line for the sample at `step` whose model columns are `cells`.
    pub fn line(&mut self, step: u64, cells: &[String]) {
        self.next_due = (step / self.every + 1) * self.every;
        self.last_step = Some(step);
        let elapsed = self.started.elapsed().as_secs_f64();
        let done = step.saturating_sub(self.first);
        let (rate, eta) = if done > 0 && elapsed > 0.0 {
            let rate = done as f64 / elapsed;
            let left = self.total.saturating_sub(step) as f64 / rate;
            (
                format!("{rate:.4e}"),
                spec::budget::duration(left).replace(' ', ""),
            )
        } else {
            ("-".to_string(), "-".to_string())
        };
        if self.display == Display::Bar {
            let fields: Vec<String> = self
                .columns
                .iter()
                .zip(cells)
                .map(|(name, value)| format!("{name}={}", value.trim()))
                .collect();
            self.bar.set_message(fields.join(" "));
            self.bar.set_position(step);
        }
        let mut text = String::new();
        if !self.header_shown {
            self.header_shown = true;
            text.push_str(&self.header());
            text.push('\n');
        }
        text.push_str(&format!("{step:>10}"));
        for (name, value) in self.columns.iter().zip(cells) {
            text.push_str(&format!(" {value:>w$}", w = width(name)));
        }
        text.push_str(&format!(" {rate:>10} {eta:>10}\n"));
        if self.display == Display::Lines {
            eprint!("{text}");
        }
        if let Some(log) = &mut self.log {
            // the first failure is kept by the log and reported when it is finished
            let _ = log.write(&text);
        }
    }

    /// The header line.
    fn header(&self) -> String {
        let mut text = format!("{:>10}", "Step");
        for name in self.columns {
            text.push_str(&format!(" {name:>w$}", w = width(name)));
        }
        text.push_str(&format!(" {:>10} {:>10}", "Steps/s", "ETA"));
        text
    }

    /// Whether the sample at `step` was the last one shown.
    pub fn shown(&self, step: u64) -> bool {
        self.last_step == Some(step)
    }

    /// Writes a note (the estimate, a warning) to the log only, as a comment line.
    pub fn note(&mut self, text: &str) {
        if let Some(log) = &mut self.log {
            let _ = log.write(&format!("# {text}\n"));
        }
    }

    /// Clears the bar and finishes the log with the run's `status` line; returns the log's
    /// path if there is one.
    pub fn finish(mut self, status: &str) -> Option<Result<PathBuf, String>> {
        self.bar.finish_and_clear();
        let mut log = self.log.take()?;
        Some(match log.write(&format!("# status: {status}\n")) {
            Ok(()) => log.finish(),
            Err(e) => Err(format!(
                "{}: {e} (what was written before is kept there)",
                log.partial().display()
            )),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thermo_cadences_parse_with_their_units_and_bad_ones_say_what_is_allowed() {
        assert_eq!(parse_every("1000"), Ok(Every::Steps(1000)));
        assert_eq!(parse_every("10ms"), Ok(Every::Time(10.0, TimeUnit::Ms)));
        assert_eq!(parse_every("2.5 su"), Ok(Every::Time(2.5, TimeUnit::Su)));
        assert_eq!(parse_every("50tau"), Ok(Every::Time(50.0, TimeUnit::Tau)));
        for bad in ["0", "", "ms", "-3ms", "5parsecs", "1e3x"] {
            let e = parse_every(bad).expect_err(bad);
            assert!(e.contains("allowed"), "{bad}: {e}");
        }
        // 10 ms at 0.5 ms per step: every 20 steps; tau does not apply to Hydra
        let hydra = |u| match u {
            TimeUnit::Ms => Some(0.5),
            TimeUnit::Su => Some(0.25),
            TimeUnit::Tau => None,
        };
        assert_eq!(
            Every::Time(10.0, TimeUnit::Ms).steps(hydra, "Hydra"),
            Ok(20)
        );
        assert_eq!(Every::Time(0.1, TimeUnit::Su).steps(hydra, "Hydra"), Ok(1));
        assert!(
            Every::Time(5.0, TimeUnit::Tau)
                .steps(hydra, "Hydra")
                .is_err_and(|e| e.contains("su or ms"))
        );
        assert_eq!(default_every(397_064), 3970);
        assert_eq!(default_every(20), 1);
    }
}
