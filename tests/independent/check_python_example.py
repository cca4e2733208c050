"""Loads a recording with examples/python/somersault_run.py and its `export xyz` file with ASE,
and prints what both read as one JSON line, for tests/python_example.rs to compare with the
Rust reader: shapes, times, the final positions and velocities (as JSON numbers, which
round-trip float64 exactly), and whether ASE's frames equal the loader's bit for bit.

Usage: check_python_example.py RUN.mcap RUN.extxyz
"""

import json
import sys
from pathlib import Path

import ase.io
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples" / "python"))
from somersault_run import load  # noqa: E402


def main(mcap_path, xyz_path):
    run = load(mcap_path)
    frames = ase.io.read(xyz_path, index=":")
    ase_positions = np.array([a.positions for a in frames])
    ase_velocities = np.array([a.arrays["vel"] for a in frames])
    report = {
        "kind": run.kind,
        "finished": run.finished,
        "positions_shape": list(run.positions.shape),
        "velocities_shape": list(run.velocities.shape),
        "steps": [int(s) for s in run.steps],
        "times": run.times.tolist(),
        "final_positions": run.positions[-1].tolist(),
        "final_velocities": run.velocities[-1].tolist(),
        "observables": {k: len(v) for k, v in run.observables.items()},
        "metadata": sorted(run.metadata),
        "code_version": run.metadata["run"]["code_version"],
        "ase_frames": len(frames),
        "ase_times": [a.info["Time"] for a in frames],
        "ase_positions_equal": bool(np.array_equal(ase_positions, run.positions)),
        "ase_velocities_equal": bool(np.array_equal(ase_velocities, run.velocities)),
        "ase_symbols": sorted(set(frames[-1].get_chemical_symbols())),
        "ase_pbc": [bool(p) for p in frames[-1].pbc],
    }
    print(json.dumps(report))
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
