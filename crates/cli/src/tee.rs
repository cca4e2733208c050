//! The sink of `somersault run` and `resume` for every model: the recorder, the thermo lines
//! (cut from the observables as they are recorded, never from the stepping loop), an optional
//! CSV of the observables, and the observables the summary needs (all of them, or the last).

use crate::text_out::TextOut;
use crate::thermo::Thermo;
use record::RecordError;
use trajectory::Sink;

/// Which observables samples a [`Tee`] keeps for the summary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Keep {
    /// Every sample (Hydra's summary analyses the whole series).
    All,
    /// The last sample only (a micelle run's observables carry layer profiles).
    Last,
}

/// The cells of a thermo line of a sample.
pub type Cells<O> = Box<dyn Fn(&O) -> Vec<String>>;

/// One model's way of printing its observables: the step of a sample and the cells of its
/// thermo line (in the order of the thermo columns).
pub struct Columns<O> {
    /// The step a sample was taken at.
    pub step: fn(&O) -> u64,
    /// The cells of a thermo line.
    pub cells: Cells<O>,
}

/// The observables CSV (`--csv`) and how a sample becomes one of its rows (with its newline).
pub type Csv<O> = (TextOut, fn(&O) -> String);

/// A recorder (if any), a CSV (if any) and the thermo output, fed together.
pub struct Tee<R, O> {
    /// The trajectory's recorder; `None` for a summary-only run.
    pub recorder: Option<R>,
    /// The observables CSV (`--csv`).
    pub csv: Option<Csv<O>>,
    /// Thermo lines, progress bar and `--log`.
    pub thermo: Thermo,
    columns: Columns<O>,
    keep: Keep,
    /// The samples kept for the summary (see [`Keep`]).
    pub kept: Vec<O>,
    /// Scene frames written.
    pub scenes: u64,
}

impl<R, O> Tee<R, O> {
    /// A tee that keeps `keep` of the samples.
    pub fn new(
        recorder: Option<R>,
        csv: Option<Csv<O>>,
        thermo: Thermo,
        columns: Columns<O>,
        keep: Keep,
    ) -> Self {
        Self {
            recorder,
            csv,
            thermo,
            columns,
            keep,
            kept: Vec::new(),
            scenes: 0,
        }
    }

    /// The last sample received.
    pub fn last(&self) -> Option<&O> {
        self.kept.last()
    }

    /// Prints the last sample's thermo line if its step had none, so that a log ends with the
    /// final state.
    pub fn close_thermo(&mut self) {
        if let Some(last) = self.kept.last() {
            let step = (self.columns.step)(last);
            if !self.thermo.shown(step) {
                let cells = (self.columns.cells)(last);
                self.thermo.line(step, &cells);
            }
        }
    }
}

impl<F, O: Clone, R: Sink<F, O, Error = RecordError>> Sink<F, O> for Tee<R, O> {
    type Error = RecordError;
    fn state(&mut self, frame: &F) -> Result<(), Self::Error> {
        self.recorder.as_mut().map_or(Ok(()), |r| r.state(frame))
    }
    fn observables(&mut self, sample: &O) -> Result<(), Self::Error> {
        let step = (self.columns.step)(sample);
        if self.thermo.due(step) {
            let cells = (self.columns.cells)(sample);
            self.thermo.line(step, &cells);
        }
        if let Some((csv, row)) = &mut self.csv {
            csv.write(&row(sample)).map_err(|source| RecordError::Io {
                path: csv.shown(),
                source,
            })?;
        }
        if self.keep == Keep::Last {
            self.kept.clear();
        }
        self.kept.push(sample.clone());
        self.recorder
            .as_mut()
            .map_or(Ok(()), |r| r.observables(sample))
    }
    fn scene(&mut self, time: f64, x: &[[f64; 3]], zone: &[u8]) -> Result<(), Self::Error> {
        self.scenes += 1;
        self.recorder
            .as_mut()
            .map_or(Ok(()), |r| r.scene(time, x, zone))
    }
}
