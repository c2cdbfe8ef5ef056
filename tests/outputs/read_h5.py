#!/usr/bin/env python3
"""Reads the sample result file of tests/outputs/sample_results.h with h5py (as a user would)
and checks layout, units and values, recomputing the derived quantities with numpy; checks the
JSON crossing table with Python's json module against the file's /crossings, and the
closed-loop JSON document (<file.json>.closed_loop.json) against /closed_loop.

Usage: read_h5.py <file.h5> <file.json>
"""
import json
import math
import sys

import h5py
import numpy as np

failures = []


def check(condition, message):
    if not condition:
        failures.append(message)


def check_close(actual, expected, what, rtol=1e-12, atol=0.0):
    actual, expected = np.asarray(actual), np.asarray(expected)
    ok = actual.shape == expected.shape and np.allclose(actual, expected, rtol=rtol, atol=atol)
    check(ok, f"{what}: got {actual!r}, expected {expected!r}")


def unit(f, name):
    return f[name].attrs.get("unit")


def check_every_number_has_a_unit(f):
    def visit(name, obj):
        if isinstance(obj, h5py.Dataset) and obj.dtype.kind == "f":
            u = obj.attrs.get("unit")
            check(isinstance(u, str) and u != "", f"/{name} has no str unit attribute ({u!r})")
    f.visititems(visit)


def roger(fit, k):
    p = 1j * k
    a = fit["coefficients"][()]
    q = a[0] + a[1] * p + a[2] * p * p
    for j, lag in enumerate(fit["lags"][()]):
        q = q + a[3 + j] * p / (p + lag)
    return q


def minimum_state(fit, k):
    p = 1j * k
    a = fit["coefficients"][()]
    lag = p / (p + fit["roots"][()])
    return a[0] + a[1] * p + a[2] * p * p + fit["D"][()] @ np.diag(lag) @ fit["E"][()]


def pade(fit, k):
    p = 1j * k
    n = fit["numerator"][()]
    d = fit["denominator"][()]
    return sum(n[m] * p**m for m in range(len(n))) / sum(d[m] * p**m for m in range(len(d)))


def check_fit(f, group, evaluate):
    fit = f[group]
    k = f[group.rsplit("/range_", 1)[0] + "/k"][()]
    expected = np.array([evaluate(fit, kk) for kk in k])
    check_close(fit["fit_real"][()], expected.real, group + "/fit_real")
    check_close(fit["fit_imag"][()], expected.imag, group + "/fit_imag")
    check(fit["errors/max_relative_to_norm"].shape == (2, 3), group + " errors shape")


LAG_CORNER = 4.0  # rad/s, sample_results.h kLagCorner


def check_frequency_response(f):
    """The lag response of sample_results.h MakeLagResponse, recomputed with numpy."""
    g = f["frequency_responses/lag"]
    check(g.attrs["what"] == "closed loop opened at ail", "frequency response what")
    check(g.attrs["velocity"] == 150.0 and g.attrs["velocity_unit"] == "m/s", "velocity attr")
    check(list(g["open_at"].asstr()[()]) == ["ail"], "open_at")
    check(list(g["input_names"].asstr()[()]) == ["ail", "gust"], "input_names")
    check(list(g["output_names"].asstr()[()]) == ["ail", "alpha"], "output_names")
    w = g["frequency"][()]
    check(unit(f, "frequency_responses/lag/frequency") == "rad/s", "frequency unit")
    check_close(w, LAG_CORNER * np.array([0.1, 1.0, math.tan(math.radians(75.0)), 10.0]),
                "frequency grid", rtol=1e-15)
    lag = 1.0 / (1.0 + 1j * w / LAG_CORNER)
    expected = np.stack([np.stack([lag, 0.5 * lag], axis=-1),
                         np.stack([lag**3, -lag], axis=-1)], axis=1)  # freq x out x in
    response = g["response_real"][()] + 1j * g["response_imag"][()]
    check(response.shape == (4, 2, 2), f"response shape {response.shape}")
    check_close(response, expected, "response")
    magnitude, phase = g["magnitude_db"][()], g["phase_deg"][()]
    check([unit(f, "frequency_responses/lag/" + n) for n in ("magnitude_db", "phase_deg")]
          == ["dB", "deg"], "Bode units")
    # The first-order lag at its corner frequency: -3.0103 dB, -45 deg.
    check(abs(magnitude[1, 0, 0] - (-3.0103)) < 5e-5, f"corner magnitude {magnitude[1, 0, 0]}")
    check(abs(phase[1, 0, 0] - (-45.0)) < 1e-12, f"corner phase {phase[1, 0, 0]}")
    check_close(magnitude, 20 * np.log10(np.abs(expected)), "magnitude_db")
    check_close(phase, np.degrees(np.unwrap(np.angle(expected), axis=0)), "phase_deg (unwrapped)")
    check(abs(phase[2, 1, 0] - (-225.0)) < 1e-9, f"lag^3 unwrapped phase {phase[2, 1, 0]}")


def check_closed_loop(f, json_path):
    c = f["closed_loop"]
    check(c["root_locus/roger/eigenvalue_real"].shape == (2, 4), "closed-loop root locus shape")
    check(c["pk/damping_g"].shape == (2, 3), "closed-loop p-k shape")
    sweep = c["gain_sweeps/fcs.k"]
    first = sweep["first_flutter_speed"][()]
    check(first.shape == (3, 2), "first_flutter_speed shape")
    check(list(sweep["first_flutter_speed"].attrs["column_names"]) == ["root-locus", "p-k"],
          "first_flutter_speed columns")
    check(first[1, 0] == 250.3 and np.isnan(first[2]).all(), f"first_flutter_speed {first}")
    check(list(sweep["crossings_1/direction"].asstr()[()])
          == ["stabilizing", "destabilizing"] * 2, "sweep crossing directions")
    m = c["margins"]
    check(m["upper_gain_margin_db"].shape == (2, 4), "margins are loops x velocities")
    check(np.isneginf(m["lower_gain_margin_db"][1]).all(), "-inf written as it is")
    check(m["meets_requirement"].dtype.kind == "i", "meets_requirement is integer")
    check(m.attrs["requirement_gain_db_unit"] == "dB", "requirement unit")

    with open(json_path + ".closed_loop.json") as stream:
        document = json.load(stream)
    closed = document["closed_loop"]
    check([x["speed"] for x in closed["crossings"]] == list(c["crossings/speed"][()]),
          "closed-loop JSON crossings are the file's")
    points = closed["margins"]["points"]
    check([p["velocity"] for p in points] == list(m["velocity"][()]), "JSON margin velocities")
    meets = m["meets_requirement"][()]
    for v, p in enumerate(points):
        check(p["closed_loop_stable"] == bool(m["closed_loop_stable"][v]), "JSON stability")
        for l, loop in enumerate(p["loops"]):
            check(loop["meets_requirement"] == bool(meets[l, v]), "JSON meets_requirement")
            value = m["lower_gain_margin_db"][l, v]
            check(loop["lower_gain_margin_db"] == (None if np.isinf(value) else value),
                  "JSON infinite margin is null")
        check(p["disk"]["alpha"] == m["multiloop/disk/minimum"][v], "JSON disk alpha")
    check(document["units"]["gain"] == "dB", "JSON gain unit")


def main(h5_path, json_path):
    with h5py.File(h5_path, "r") as f:
        check_every_number_has_a_unit(f)

        # Provenance: attributes come back as str, string datasets through .asstr().
        check(isinstance(f.attrs["adam_version"], str), "adam_version is not str")
        check(f.attrs["units_system"] == "SI", "units_system")
        check(f.attrs["command_line"] == "adam run decks/sample.yaml -o sample.h5", "command_line")
        deck = f["provenance/deck"].asstr()[()]
        check(deck == "name: sample\n# comment with UTF-8: \u03b1 = 0.1\nfits: []\n",
              f"deck text {deck!r}")

        # Model.
        check(list(f["model/coordinates"].asstr()[()]) == ["h/b", "alpha"], "coordinates")
        check_close(f["model/M"][()], [[1.0, 0.2], [0.2, 0.25]], "model/M", rtol=0)
        check(unit(f, "model/K") == "N", "model/K unit")
        check(f["model"].attrs["semichord_unit"] == "m", "semichord_unit")

        # Table Q_ij(ik) = Roger_ij(ik) + 0.01 (i+1)(j+1) k^3 (sample_results.h).
        roger_fit = f["fits/roger"]
        check(roger_fit.attrs["kind"] == "roger", "roger kind")
        k = roger_fit["k"][()]
        i, j = np.meshgrid(np.arange(2), np.arange(3), indexing="ij")
        table = np.array([roger(roger_fit, kk) + 0.01 * (i + 1) * (j + 1) * kk**3 for kk in k])
        check_close(roger_fit["q_real"][()], table.real, "fits/roger/q_real")
        check_close(roger_fit["q_imag"][()], table.imag, "fits/roger/q_imag")
        check(roger_fit["q_real"].shape == (6, 2, 3), "q_real is k x rows x cols")
        check_fit(f, "fits/roger", roger)
        check_fit(f, "fits/pade", pade)
        check_fit(f, "fits/minimum_state", minimum_state)
        check(int(f["fits/pade_ranges"].attrs["num_ranges"]) == 2, "num_ranges")
        check_fit(f, "fits/pade_ranges/range_0", pade)
        check_fit(f, "fits/pade_ranges/range_1", pade)
        check_close(f["fits/pade_ranges/range_1/k_range"][()], [0.5, 2.0], "range_1 k_range")

        # Root locus: derived columns recomputed from the stored eigenvalues.
        locus = f["flutter/roger"]
        s = locus["eigenvalue_real"][()] + 1j * locus["eigenvalue_imag"][()]
        check(s.shape == (2, 4), "eigenvalues are branches x velocities")
        check_close(locus["damping_ratio"][()], -s.real / np.abs(s), "damping_ratio")
        check_close(locus["frequency_hz"][()], s.imag / (2 * math.pi), "frequency_hz")
        check([unit(f, "flutter/roger/" + n) for n in
               ("velocity", "eigenvalue_real", "frequency_hz", "damping_ratio")]
              == ["m/s", "1/s", "Hz", "1"], "root-locus units")
        check(locus.attrs["density_unit"] == "kg/m^3", "density_unit")

        check(f["pk/damping_ratio"].shape == (2, 3), "pk damping shape")

        # Time history: 3 full chunks and a partial one, read across chunk boundaries.
        check(f.attrs["status"] == "complete", f"status {f.attrs['status']!r}")
        sim = f["simulations/gust"]
        check(int(sim.attrs["complete"]) == 1, "complete")
        check(int(sim.attrs["rows_flushed"]) == 3 * 1024 + 5, "rows_flushed")
        check(int(sim.attrs["solver_steps"]) == 1234, "solver_steps")
        rows = 3 * 1024 + 5
        t = sim["time"][()]
        check(t.shape == (rows,), f"time shape {t.shape}")
        check_close(t, np.arange(rows) * 1e-3, "time", rtol=0)
        x = sim["states"][()]
        check(x.shape == (rows, 3), f"states shape {x.shape}")
        # libm and numpy may round sin/cos differently by an ulp.
        check_close(x[:, 0], np.sin(t), "states[:, 0]", rtol=0, atol=4e-16)
        check_close(x[:, 2], np.arange(rows), "states[:, 2]", rtol=0)
        check_close(sim["outputs"][:, 0], t * t, "outputs", rtol=0)
        check(list(sim["states"].attrs["column_names"]) == ["h/b", "alpha", "counter"],
              "state column_names")
        check(list(sim["states"].attrs["column_units"]) == ["1", "rad", "1"], "state units")
        check(sim["states"].chunks == (1024, 3), f"chunks {sim['states'].chunks}")
        check(sim["states"].compression is None, "uncompressed by default")
        check(sim["time"].maxshape == (None,), "time is extendible")

        check_frequency_response(f)
        check_closed_loop(f, json_path)

        # JSON against /crossings.
        with open(json_path) as stream:
            table = json.load(stream)
        crossings = table["crossings"]
        h5c = f["crossings"]
        check(len(crossings) == h5c["speed"].shape[0] == 5, "crossing count")
        required = {"kind", "method", "fit", "speed", "speed_unit", "frequency_hz",
                    "frequency_rad_s", "mode", "direction", "fit_name"}
        kinds = h5c["kind"].asstr()[()]
        for n, c in enumerate(crossings):
            check(required <= set(c), f"crossing {n} keys {sorted(c)}")
            check(c["kind"] in ("flutter", "divergence") and c["kind"] == kinds[n], "json kind")
            check(c["method"] in ("root-locus", "p-k"), "json method")
            check(c["fit"] in ("pade", "roger", None), "json fit")
            check((c["fit"] is None) == (c["method"] == "p-k"), "p-k has fit null")
            check(c["direction"] in ("destabilizing", "stabilizing"), "json direction")
            check(c["speed_unit"] == "m/s", "json speed_unit")
            # 17 significant digits: the JSON numbers are the file's doubles exactly.
            check(c["speed"] == h5c["speed"][n], f"json speed {c['speed']}")
            check(c["frequency_rad_s"] == h5c["frequency_rad_s"][n], "json frequency_rad_s")
            check(c["frequency_hz"] == h5c["frequency_hz"][n], "json frequency_hz")
            check(c["mode"] == h5c["mode"].asstr()[n], "json mode")

    for message in failures:
        print("FAIL:", message)
    print(f"read_h5: {len(failures)} check(s) failed" if failures else "read_h5: all checks hold")
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], sys.argv[2]))
