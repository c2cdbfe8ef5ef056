"""Pilot responses of the shipped models/flap_3dof_fss, read back with h5py as a user would.

The loop is linear and time-invariant, so the doublet response must be the superposition of
step responses: a doublet of unit time u from t0 is H(t-t0) - 2 H(t-t0-u) + H(t-t0-2u), hence
y_doublet(t) = y_step(t) - 2 y_step(t-u) + y_step(t-2u). u is a whole number of output steps, so
the shifted step responses are rows of the same file. Each is CVODE's solution at rtol 1e-8, so
the four agree to a few 1e-7 of the response's peak; 1e-5 leaves room and still catches a
wrong sign, a wrong delay or an input lost at a jump. The chirp is checked for what the file
promises: its shape, units and completeness.
Usage: read_pilot_responses.py RESULT.h5
"""
import sys

import h5py
import numpy as np

START_S, UNIT_S, OUTPUT_STEP_S = 0.05, 0.05, 0.001
RELATIVE_TOLERANCE = 1e-5


def load(f, name):
    group = f["simulations"][name]
    assert group.attrs["complete"] == 1, f"{name}: not complete"
    names = [n.decode() if isinstance(n, bytes) else n for n in group["outputs"].attrs["column_names"]]
    return group["time"][()], group["outputs"][()], names


def main(path):
    with h5py.File(path, "r") as f:
        t, step, names = load(f, "pilot_step")
        t_d, doublet, names_d = load(f, "pilot_doublet")
        assert names == names_d and np.array_equal(t, t_d)
        assert f["simulations/pilot_step/time"].attrs["unit"] == "s"
        shift = round(UNIT_S / OUTPUT_STEP_S)

        def delayed(k):
            out = np.zeros_like(step)
            out[k * shift:] = step[:len(step) - k * shift]
            return out

        superposed = step - 2 * delayed(1) + delayed(2)
        for column, name in enumerate(names):
            scale = np.max(np.abs(doublet[:, column]))
            if scale == 0:
                continue
            error = np.max(np.abs(doublet[:, column] - superposed[:, column])) / scale
            assert error < RELATIVE_TOLERANCE, f"{name}: doublet vs superposed steps {error:.2e}"
        before = t < START_S - 1e-12
        assert np.all(doublet[before] == 0.0), "response before the doublet starts"

        t_c, chirp, names_c = load(f, "pilot_chirp")
        assert chirp.shape == (len(t_c), len(names_c)) and len(t_c) == 2501
        units = f["simulations/pilot_chirp/outputs"].attrs["column_units"]
        assert len(units) == len(names_c)
        assert np.all(np.isfinite(chirp)) and np.max(np.abs(chirp)) > 0.0
    print("pilot responses: doublet = superposed steps within", RELATIVE_TOLERANCE)


if __name__ == "__main__":
    main(sys.argv[1])
