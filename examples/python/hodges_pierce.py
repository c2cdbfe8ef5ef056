#!/usr/bin/env python3
"""The shipped Hodges & Pierce analysis from Python: flutter of both fits by the velocity root
locus and p-k, and the pitch release at 0.95 of the Pade flutter speed, plotted as V-g, V-f and
a time history. With --h5, the numbers are compared with the result file that `adam run` wrote
for the same deck, and the exit status is 1 if any differs by more than 1e-9 (relative).

    PYTHONPATH=build/tools/python python3 examples/python/hodges_pierce.py \
        [--deck models/hodges_pierce/hodges_pierce.yaml] [--h5 hodges_pierce.h5] [--out DIR]

Needs numpy and matplotlib (h5py for --h5); the module adam is built by the project
(-DADAM_PYTHON=ON) in build/tools/python.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402

import adam  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_DECK = os.path.join(HERE, "..", "..", "models", "hodges_pierce", "hodges_pierce.yaml")
SIMULATION = "below_flutter"
TOLERANCE = 1e-9


def nastran_g(eigenvalues):
    """g = 2 Re(s) / |Im(s)| (Nastran's structural-damping g, 2 zeta for light damping); NaN for
    real roots (aerodynamic lags), which a V-g plot does not show."""
    s = np.asarray(eigenvalues)
    with np.errstate(divide="ignore", invalid="ignore"):
        g = 2.0 * s.real / np.abs(s.imag)
    g[np.abs(s.imag) <= 1e-12 * np.maximum(np.abs(s), 1.0)] = np.nan
    return g


def plot_vg_vf(flutter, units, path):
    fig, (ax_g, ax_f) = plt.subplots(2, 1, sharex=True, figsize=(8, 7))
    for fit, locus in flutter["loci"].items():
        v = np.asarray(locus["velocities"])
        for name, s in zip(locus["branch_names"], locus["eigenvalues"]):
            g = nastran_g(s)
            if np.all(np.isnan(g)):
                continue
            ax_g.plot(v, g, label=f"{fit}: {name}")
            ax_f.plot(v, np.abs(s.imag) / (2 * np.pi))
    pk = flutter["pk"]
    if pk is not None:
        for mode, track in pk["modes"].items():
            ax_g.plot(pk["velocities"], track["damping"], "k.", markersize=3,
                      label=f"p-k: {mode}")
            ax_f.plot(pk["velocities"], np.asarray(track["frequency_rad_s"]) / (2 * np.pi),
                      "k.", markersize=3)
    ax_g.axhline(0.0, color="grey", linewidth=0.8)
    ax_g.set_ylabel("g = 2 Re(s) / |Im(s)|")
    ax_f.set_ylabel("f [Hz]")
    ax_f.set_xlabel(f"V [{units['velocity']}]")
    ax_g.legend(fontsize="small", ncol=2)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_history(history, units, path):
    fig, ax = plt.subplots(figsize=(8, 4))
    for j, name in enumerate(history["state_names"]):
        if name.startswith("q:"):
            ax.plot(history["t"], history["x"][:, j], label=name)
    ax.set_xlabel(f"t [{units['time']}]")
    ax.set_title(f"{SIMULATION}: V = {history['velocity']:.4f} {units['velocity']}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def relative_difference(a, b):
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape:
        return np.inf
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), np.finfo(float).tiny))


def compare_with_result_file(flutter, history, h5_path):
    """Largest relative differences against `adam run`'s file, by item."""
    import h5py

    with h5py.File(h5_path, "r") as f:
        differences = {}
        for fit, locus in flutter["loci"].items():
            group = f["flutter"][fit]
            stored = group["eigenvalue_real"][()] + 1j * group["eigenvalue_imag"][()]
            differences[f"/flutter/{fit} eigenvalues"] = relative_difference(
                locus["eigenvalues"], stored)
        rows = f["crossings"]
        stored_rows = list(zip(*(np.char.decode(rows[key][()].astype("S"))
                                 for key in ("method", "fit", "kind", "mode")),
                               rows["speed"][()]))
        for c in flutter["crossings"]:
            speeds = [speed for method, fit, kind, mode, speed in stored_rows
                      if (method, fit, kind, mode) == (c["method"], c["fit"], c["kind"], c["mode"])]
            key = f"/crossings {c['method']} {c['fit'] or 'table'} {c['kind']} {c['mode']}"
            differences[key] = (relative_difference(c["speed"], speeds[0]) if len(speeds) == 1
                                else np.inf)
        group = f["simulations"][SIMULATION]
        differences[f"/simulations/{SIMULATION} velocity"] = relative_difference(
            history["velocity"], group.attrs["velocity"])
        differences[f"/simulations/{SIMULATION} time"] = relative_difference(
            history["t"], group["time"][()])
        differences[f"/simulations/{SIMULATION} states"] = relative_difference(
            history["x"], group["states"][()])
    return differences


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--deck", default=DEFAULT_DECK)
    parser.add_argument("--h5", help="result file of `adam run` on the same deck, to compare")
    parser.add_argument("--out", default=".", help="folder for the PNG files")
    args = parser.parse_args()

    deck = adam.Deck(args.deck)
    flutter = deck.flutter()
    history = deck.simulate(SIMULATION)
    for c in flutter["crossings"]:
        print(f"{c['kind']:10} {c['method']:10} {c['fit'] or '-':6} {c['mode']:24} "
              f"V = {c['speed']:.4f} {deck.units['velocity']}, "
              f"f = {c['frequency_rad_s'] / (2 * np.pi):.4f} Hz")
    os.makedirs(args.out, exist_ok=True)
    plot_vg_vf(flutter, deck.units, os.path.join(args.out, "hodges_pierce_vg_vf.png"))
    plot_history(history, deck.units, os.path.join(args.out, f"hodges_pierce_{SIMULATION}.png"))
    if not args.h5:
        return 0
    differences = compare_with_result_file(flutter, history, args.h5)
    worst = max(differences, key=differences.get)
    print(f"against {args.h5}: {len(differences)} items, largest relative difference "
          f"{differences[worst]:.3g} ({worst})")
    failed = [key for key, value in differences.items() if not value <= TOLERANCE]
    for key in failed:
        print(f"differs: {key}: {differences[key]:.3g}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
