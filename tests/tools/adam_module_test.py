#!/usr/bin/env python3
"""The Python module adam (tools/python) against closed forms and an independent eigensolver.

Usage: adam_module_test.py SOURCE_DIR   (PYTHONPATH must reach build/tools/python)
"""
import os
import sys
import tempfile
import unittest

import numpy as np

import adam

SOURCE_DIR = sys.argv.pop(1) if len(sys.argv) > 1 else "."
DECK = os.path.join(SOURCE_DIR, "models", "hodges_pierce", "hodges_pierce.yaml")
# Hodges & Pierce, exact Theodorsen (models/hodges_pierce/README.md).
REFERENCE_FLUTTER_SPEED = 218.3915


class SimulateTest(unittest.TestCase):
    def test_damped_oscillator_follows_its_closed_form(self):
        w, zeta = 10.0, 0.05
        system = {"A": np.array([[0.0, 1.0], [-w * w, -2.0 * zeta * w]]),
                  "B": np.zeros((2, 1)), "C": np.eye(2), "D": np.zeros((2, 1))}
        result = adam.simulate(system, np.array([1.0, 0.0]), t_final=1.0, output_step=0.01,
                               rtol=1e-10, atol=1e-12)
        t = result["t"]
        wd = w * np.sqrt(1.0 - zeta * zeta)
        exact = np.exp(-zeta * w * t) * (np.cos(wd * t) + zeta * w / wd * np.sin(wd * t))
        self.assertEqual(result["x"].shape, (101, 2))
        # CVODE at rtol 1e-10, atol 1e-12: a few 1e-9 over 1.6 periods; 1e-7 allowed.
        self.assertLess(np.max(np.abs(result["x"][:, 0] - exact)), 1e-7)
        np.testing.assert_allclose(result["y"], result["x"], rtol=0, atol=0)

    def test_unknown_linear_solver_is_refused(self):
        system = {"A": -np.eye(1), "B": np.zeros((1, 1)), "C": np.eye(1), "D": np.zeros((1, 1))}
        with self.assertRaises(ValueError):
            adam.simulate(system, np.ones(1), 1.0, linear_solver="fastest")


class DeckTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.deck = adam.Deck(DECK)
        cls.flutter = cls.deck.flutter()

    def test_pk_flutter_speed_matches_the_published_value(self):
        pk = [c for c in self.flutter["crossings"]
              if c["method"] == "p-k" and c["kind"] == "flutter"]
        self.assertEqual(len(pk), 1)
        # p-k on the deck's 18-point table: 218.3925, 4.7e-6 from the reference; 1e-4 allowed.
        self.assertLess(abs(pk[0]["speed"] / REFERENCE_FLUTTER_SPEED - 1.0), 1e-4)

    def test_root_locus_crossing_is_an_eigenvalue_of_the_exported_state_space(self):
        # numpy's eigensolver on the exported A at the crossing speed finds the crossing root.
        for fit in ("roger", "pade"):
            crossing = next(c for c in self.flutter["crossings"] if c["method"] == "root-locus"
                            and c["fit"] == fit and c["kind"] == "flutter")
            system = self.deck.state_space(fit, crossing["speed"])
            self.assertEqual(system["A"].shape[0], len(system["state_names"]))
            eigenvalues = np.linalg.eigvals(system["A"])
            s = crossing["eigenvalue"]
            nearest = eigenvalues[np.argmin(np.abs(eigenvalues - s))]
            # The crossing is refined to a relative speed tolerance of 1e-9: Re s is ~1e-7 |s|.
            self.assertLess(abs(nearest - s), 1e-6 * abs(s), fit)
            self.assertLess(abs(nearest.real), 1e-6 * abs(s), fit)

    def test_locus_arrays_are_branches_by_speeds(self):
        locus = self.flutter["loci"]["pade"]
        self.assertEqual(locus["eigenvalues"].shape,
                         (len(locus["branch_names"]), len(locus["velocities"])))
        self.assertEqual(locus["eigenvalues"].dtype, np.complex128)

    def test_simulation_is_the_exponential_of_the_exported_state_space(self):
        # above_flutter: 1.05 x the Pade flutter speed, released from 1 deg of pitch. The
        # history against x(t) = V exp(Lambda t) V^-1 x0 from numpy's eigendecomposition.
        history = self.deck.simulate("above_flutter")
        pade = next(c for c in self.flutter["crossings"] if c["method"] == "root-locus"
                    and c["fit"] == "pade" and c["kind"] == "flutter")
        self.assertLess(abs(history["velocity"] / (1.05 * pade["speed"]) - 1.0), 1e-12)
        system = self.deck.state_space("pade", history["velocity"], history["density"])
        self.assertEqual(system["state_names"], history["state_names"])
        x0 = np.zeros(len(system["state_names"]))
        x0[system["state_names"].index("q:alpha")] = np.radians(1.0)
        eigenvalues, vectors = np.linalg.eig(system["A"])
        modal = np.linalg.solve(vectors, x0)
        t = history["t"]
        exact = (vectors @ (modal[:, None] * np.exp(np.outer(eigenvalues, t)))).real.T
        self.assertGreater(np.max(eigenvalues.real), 0.0)   # above flutter: it grows
        # CVODE at the deck's rtol 1e-8, atol 1e-10 over 0.94 s: 1e-5 of the peak allowed.
        error = np.max(np.abs(history["x"] - exact)) / np.max(np.abs(exact))
        self.assertLess(error, 1e-5)

    def test_a_bad_deck_raises_input_error_at_its_line(self):
        with open(DECK) as f:
            text = f.read().replace("density: 1.225", "density: thick", 1)
        with tempfile.TemporaryDirectory() as folder:
            path = os.path.join(folder, "bad.yaml")
            with open(path, "w") as f:
                f.write(text)
            csv = os.path.join(os.path.dirname(DECK), "hodges_pierce_gaf0.csv")
            os.symlink(csv, os.path.join(folder, "hodges_pierce_gaf0.csv"))
            with self.assertRaises(adam.InputError) as raised:
                adam.Deck(path)
        line = text[:text.index("density: thick")].count("\n") + 1
        self.assertIn(f"bad.yaml:{line}:", str(raised.exception))
        self.assertIn("density", str(raised.exception))


if __name__ == "__main__":
    unittest.main(verbosity=1)
