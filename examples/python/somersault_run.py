"""Load a somersault recording (Hydra or micelle MCAP) into numpy arrays.

Needs only public packages: `mcap`, `mcap-protobuf-support` (which brings `protobuf`) and
`numpy` (`pip install -r examples/python/requirements.txt`). The state channels are protobuf
with their descriptor stored in the file, so nothing here knows their layout beyond the field
names (see docs/trajectories.md).

    from somersault_run import load
    run = load("run.mcap")
    run.positions.shape        # (frames, beads, 3), float64, the recorded bits
    run.times                  # (frames,): su for Hydra, tau for micelles
    run.observables["tip_height"]   # one numpy array per observable, one value per sample
    run.metadata["run"]["kind"]     # "hydra" or "micelle"; every metadata record as a dict

Run as a script it prints a summary: `python examples/python/somersault_run.py run.mcap`.
"""

import json
import sys
from dataclasses import dataclass, field

import numpy as np
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

# topics of the full-precision states and of the observables, by model
STATE_TOPICS = {"hydra": "/hydra/state", "micelle": "/micelle/state"}
OBSERVABLE_TOPICS = {"hydra": "/hydra/observables", "micelle": "/micelle/observables"}
# the recording formats this loader reads (`run.recording_format_version`; 1 had postcard states)
FORMATS = {"2"}


@dataclass
class Run:
    """One recording as arrays (frames along the first axis)."""

    kind: str
    steps: np.ndarray
    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    zones: np.ndarray | None
    observables: dict
    metadata: dict
    attachments: list = field(default_factory=list)

    @property
    def finished(self):
        """True when the run wrote its `status` record (it did not stop mid-way)."""
        return "status" in self.metadata


def _column(values):
    """One observable over the samples as an array: numbers as a 1-D array, equally long lists
    (layer profiles) as a 2-D array, anything else (strings, ragged lists) as an object array."""
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return np.asarray(values, dtype=np.int64 if all(isinstance(v, int) for v in values) else np.float64)
    if all(isinstance(v, list) for v in values) and len({len(v) for v in values}) == 1:
        return np.asarray(values, dtype=np.float64)
    if all(isinstance(v, str) for v in values):
        return np.asarray(values, dtype=str)
    return np.asarray(values, dtype=object)


def load(path):
    """Reads the states, observables and metadata of the recording at `path`."""
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        attachments = [a.name for a in reader.iter_attachments()]
        run_meta = metadata.get("run", {})
        kind = run_meta.get("kind")
        if kind not in STATE_TOPICS:
            raise ValueError("%s: metadata run.kind is %r; expected 'hydra' or 'micelle'" % (path, kind))
        version = run_meta.get("recording_format_version", "1")
        if version not in FORMATS:
            raise ValueError(
                "%s: recording format %s; this loader reads format(s) %s (format 1 had postcard states: "
                "re-record the run with a current somersault)" % (path, version, ", ".join(sorted(FORMATS))))
        steps, times, x, v, zones = [], [], [], [], []
        for _, _, _, state in reader.iter_decoded_messages(topics=[STATE_TOPICS[kind]], log_time_order=False):
            steps.append(state.step)
            times.append(state.time)
            x.append(np.column_stack([state.x, state.y, state.z]))
            v.append(np.column_stack([state.vx, state.vy, state.vz]))
            if kind == "micelle":
                zones.append(np.asarray(state.zone, dtype=np.uint8))
        samples = [json.loads(m.data) for _, _, m in
                   reader.iter_messages(topics=[OBSERVABLE_TOPICS[kind]], log_time_order=False)]
    observables = {key: _column([s[key] for s in samples]) for key in (samples[0] if samples else {})}
    return Run(
        kind=kind,
        steps=np.asarray(steps, dtype=np.uint64),
        times=np.asarray(times, dtype=np.float64),
        positions=np.asarray(x, dtype=np.float64).reshape(len(x), -1, 3),
        velocities=np.asarray(v, dtype=np.float64).reshape(len(v), -1, 3),
        zones=np.asarray(zones) if kind == "micelle" else None,
        observables=observables,
        metadata=metadata,
        attachments=attachments,
    )


def main(argv):
    if len(argv) != 1:
        print("usage: somersault_run.py RUN.mcap", file=sys.stderr)
        return 2
    run = load(argv[0])
    unit = "su" if run.kind == "hydra" else "tau"
    print("%s run, %s" % (run.kind, "finished" if run.finished else "not finished"))
    print("states: %d frames x %d particles, t = %g .. %g %s"
          % (run.positions.shape[0], run.positions.shape[1], run.times[0], run.times[-1], unit))
    print("observables: %d samples of %s" % (len(run.observables.get("step", [])), ", ".join(run.observables)))
    if run.kind == "hydra" and "tip_height" in run.observables:
        print("basal tip height at the end: %g su" % run.observables["tip_height"][-1])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
