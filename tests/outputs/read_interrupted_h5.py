#!/usr/bin/env python3
"""Reads with h5py, as a user would, the result file of a run killed by SIGKILL while it
streamed a time history (tests/outputs/interrupted_run.h, written by
outputs_write_interrupted_result with the same <rows> and <flush_interval_rows>): the file
opens without h5clear, says it is incomplete, and holds exactly the rows up to the last flush.

Usage: read_interrupted_h5.py <file.h5> <rows> <flush_interval_rows>
"""
import sys

import h5py
import numpy as np

DT = 1e-3  # sample_results.h kDt: row r is t = r dt, x = (sin t, cos t, r), y = t^2

failures = []


def check(condition, message):
    if not condition:
        failures.append(message)


def main(path, rows, interval):
    kept = rows // interval * interval  # the flushes are at multiples of the interval
    check(rows - kept < interval, f"{rows - kept} rows lost, interval {interval}")
    with h5py.File(path, "r") as f:
        check(f.attrs["status"] == "incomplete", f"status {f.attrs['status']!r}")
        check(list(f["model/coordinates"].asstr()[()]) == ["h/b", "alpha"], "model coordinates")
        sim = f["simulations/interrupted"]
        check(int(sim.attrs["complete"]) == 0, "complete")
        check(int(sim.attrs["rows_flushed"]) == kept,
              f"rows_flushed {sim.attrs['rows_flushed']}, expected {kept}")
        check(int(sim.attrs["flush_interval_rows"]) == interval, "flush_interval_rows")
        t = sim["time"][()]
        x = sim["states"][()]
        y = sim["outputs"][()]
        check(t.shape == (kept,) and x.shape == (kept, 3) and y.shape == (kept, 1),
              f"shapes {t.shape} {x.shape} {y.shape}, expected {kept} rows")
        if t.shape == (kept,):
            r = np.arange(kept)
            # t = r * dt and t * t are single IEEE operations, the same in C++ and numpy.
            check(np.array_equal(t, r * DT), "time")
            check(np.array_equal(x[:, 2], r), "states[:, 2] (the row counter)")
            check(np.array_equal(y[:, 0], t * t), "outputs")
            # libm and numpy may round sin/cos differently by an ulp.
            check(np.allclose(x[:, 0], np.sin(t), rtol=0, atol=4e-16), "states[:, 0]")
            check(np.allclose(x[:, 1], np.cos(t), rtol=0, atol=4e-16), "states[:, 1]")
    for message in failures:
        print("FAIL:", message)
    print(f"read_interrupted_h5: {len(failures)} check(s) failed" if failures
          else f"read_interrupted_h5: {kept} of {rows} rows kept, all checks hold")
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], int(sys.argv[2]), int(sys.argv[3])))
