"""adam export against adam's own velocity root locus: runs `adam flutter` on a deck, exports the
state space of one fit at one of the sweep's speeds, runs the python snippet of docs/exports.md
on it and requires every root-locus branch eigenvalue at that speed among the snippet's poles.
Usage: check_export.py ADAM DECK FIT EXPORTS_MD WORKDIR"""
import os
import re
import subprocess
import sys

import h5py
import numpy as np

# Both sides are eigenvalues of the same double matrix A, by different LAPACK drivers (and adam's
# tracking refines its branches by inverse iteration), so they agree to a few ulps of ||A|| times
# the eigenvalues' condition numbers: measured 3e-17 ||A|| (TS-HP, Roger with three lags, at the
# sweep's middle speed); 1e-12 ||A|| allows condition numbers up to about 1e4.
RELATIVE_TOLERANCE = 1e-12


def run(*args):
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL)


def snippet(markdown):
    with open(markdown) as f:
        blocks = re.findall(r"```python\n(.*?)```", f.read(), re.S)
    if len(blocks) != 1:
        sys.exit(f"{markdown}: expected one python block, found {len(blocks)}")
    return blocks[0]


def main(adam, deck, fit, markdown, workdir):
    os.makedirs(workdir, exist_ok=True)
    locus_path = os.path.join(workdir, "locus.h5")
    run(adam, "--quiet", "flutter", deck, "-o", locus_path)
    with h5py.File(locus_path, "r") as f:
        g = f["flutter"][fit]
        velocities = g["velocity"][()]
        branches = g["eigenvalue_real"][()] + 1j * g["eigenvalue_imag"][()]
    i = len(velocities) // 2
    run(adam, "export", deck, "--fit", fit, "--velocity", repr(float(velocities[i])),
        "-o", os.path.join(workdir, "ss.h5"))
    namespace = {}
    here = os.getcwd()
    os.chdir(workdir)
    try:
        exec(snippet(markdown), namespace)
    finally:
        os.chdir(here)
    poles, A = namespace["poles"], namespace["A"]
    if namespace["velocity"] != velocities[i]:
        sys.exit(f"exported at V = {namespace['velocity']!r}, asked {velocities[i]!r}")
    scale = np.linalg.norm(A, 2)
    worst = max(np.min(np.abs(poles - s)) for s in branches[:, i]) / scale
    print(f"V = {velocities[i]}: {branches.shape[0]} branches, {len(poles)} poles, "
          f"worst distance {worst:.3g} ||A||")
    if not worst <= RELATIVE_TOLERANCE:
        sys.exit(f"a root-locus eigenvalue is {worst:.3g} ||A|| from every pole of the export")


if __name__ == "__main__":
    main(*sys.argv[1:6])
