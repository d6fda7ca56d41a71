"""The Python package against the `scole` program it binds: modes, scenario keys, the
in-process run and its record. Usage: test_api.py (scole importable, SCOLE_BIN_DIR or the
build tree's bin/)."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

import scole
from scole.laws import UdcController

SCOLE = os.path.join(scole.bin_dir(), "scole")
STEPS = 300


def cli_json(*args):
    return json.loads(subprocess.run([SCOLE, *args], check=True, capture_output=True,
                                     text=True, timeout=300).stdout)


class Modes(unittest.TestCase):
    def test_modes_are_the_programs(self):
        m = scole.modes(count=8)
        ref = cli_json("modes", "--json", "--count", "8")
        self.assertEqual(len(m.elastic_hz), 8)
        self.assertEqual(m.elastic_hz.tolist(), ref["elastic_hz"])
        self.assertEqual(m.rigid_hz.tolist(), ref["rigid_hz"])
        self.assertTrue(np.all(np.diff(m.elastic_hz) >= 0))

    def test_bad_model_names_the_file(self):
        with self.assertRaises(Exception) as e:
            scole.modes("/nonexistent/model.toml")
        self.assertIn("/nonexistent/model.toml", str(e.exception))


class Scenarios(unittest.TestCase):
    def test_set_and_get_any_key(self):
        sc = scole.Scenario.load("fig6_roll30_udc10")
        sc["controller.R"] = 0.05
        sc.set("scenario.seed", 7).set("maneuver.axis", [0.0, 1.0, 0.0])
        self.assertEqual(sc["controller.R"], 0.05)
        self.assertEqual(sc["scenario.seed"], 7)
        self.assertEqual(sc["maneuver.axis"], [0.0, 1.0, 0.0])
        self.assertEqual(sc.check()["name"], "fig6_roll30_udc10")

    def test_bad_value_names_file_and_key(self):
        sc = scole.Scenario.load("fig6_roll30_udc10")
        sc["controller.R"] = -1.0
        with self.assertRaises(ValueError) as e:
            scole.run(sc, steps=10)
        self.assertIn("controller.R", str(e.exception))
        self.assertIn("fig6_roll30_udc10.toml", str(e.exception))
        with self.assertRaises(ValueError) as e:
            sc.get("controller.no_such_key")
        self.assertIn("no_such_key", str(e.exception))


class InProcess(unittest.TestCase):
    def test_edited_run_equals_the_program_on_the_edited_file(self):
        sc = scole.Scenario.load("fig6_roll30_udc10")
        sc["controller.R"] = 0.05
        res = scole.run(sc, steps=STEPS)
        with tempfile.TemporaryDirectory() as d:
            path = sc.save(os.path.join(d, "edited.toml"))
            subprocess.run([SCOLE, "run", path, "--inprocess", "--steps", str(STEPS), "--no-plots",
                            "--out", os.path.join(d, "out")], check=True, capture_output=True,
                           timeout=300)
            with open(os.path.join(d, "out", "summary.json")) as f:
                ref = json.load(f)
            header = open(os.path.join(d, "out", "record.csv")).readline().strip().split(",")
            csv = np.loadtxt(os.path.join(d, "out", "record.csv"), delimiter=",", skiprows=1)
        self.assertEqual(res.digest, ref["digest"])
        self.assertEqual(res.summary["effort"], ref["effort"])
        # The edit changed the run.
        self.assertNotEqual(res.digest, scole.run("fig6_roll30_udc10", steps=STEPS).digest)
        # The record: the CSV's columns, as arrays with units.
        rec = res.record
        self.assertEqual(rec.steps, STEPS + 1)
        self.assertEqual(rec["step"].tolist(), list(range(STEPS + 1)))
        self.assertEqual(rec.units["energy_total"], "ft lbf")
        e = csv[:, header.index("energy_total_ftlbf")]
        np.testing.assert_allclose(rec["energy_total"], e, rtol=1e-12, atol=1e-300)
        self.assertEqual(rec["cmd"].shape, (STEPS + 1, len(sc.check()["actuators"])))
        self.assertEqual(len(rec.units["cmd"]), rec["cmd"].shape[1])
        # The measurements the controllers saw: one row per step, a channel per sensor.
        self.assertEqual(res.measurements.steps, STEPS)
        self.assertEqual(res.measurements["y"].shape[0], STEPS)
        self.assertTrue(np.isfinite(res.measurements["y"]).all())

    def test_dataframe_or_a_clear_error(self):
        res = scole.run("fig5_roll30_none", steps=20)
        try:
            import pandas  # noqa: F401
        except ImportError:
            with self.assertRaises(ImportError) as e:
                res.record.to_dataframe()
            self.assertIn("python3-pandas", str(e.exception))
            return
        df = res.record.to_dataframe()
        self.assertEqual(len(df), 21)
        self.assertEqual(df.attrs["units"]["energy_total"], "ft lbf")


class PythonUdcLaw(unittest.TestCase):
    """scole.laws.UdcController against the C++ law, on the measurements of a run."""

    def commands(self, sc, settings_extra):
        res = scole.run(sc, steps=STEPS)
        inp = scole.controller_inputs(sc, "controller")
        settings = dict(inp["settings"])
        settings["numbers"] = dict(settings["numbers"], **settings_extra)
        law = UdcController(inp["design"], settings)
        Y = res.measurements["y"]
        py = np.array([law.compute(k, Y[k, inp["sensors"]]) for k in range(Y.shape[0])])
        cpp = scole.project_law_commands(sc, "controller", Y)
        self.assertEqual(py.shape, cpp.shape)
        self.assertGreater(np.max(np.abs(cpp)), 0)
        return py, cpp

    def test_decentralized_is_bit_equal(self):
        py, cpp = self.commands(scole.Scenario.load("fig6_roll30_udc10"), {})
        self.assertEqual(py.tobytes(), cpp.tobytes())

    def test_centralized_is_close(self):
        sc = scole.Scenario.load("fig6_roll30_udc10")
        sc["controller.type"] = "udc"
        py, cpp = self.commands(sc, {"decentralized": 0})
        rel = np.max(np.abs(py - cpp)) / np.max(np.abs(cpp))
        print("\ncentralized UDC, numpy vs Eigen: max |difference| / max |command| = %.3g" % rel)
        self.assertLess(rel, 1e-13)


class PythonLawInProcess(unittest.TestCase):
    def test_scheduled_swap_to_the_python_law_keeps_the_digest(self):
        here = os.path.dirname(os.path.abspath(__file__))
        sc = scole.Scenario.load(os.path.join(here, "..", "..", "examples", "python",
                                              "swap_udc_to_python_udc.toml"))
        cpp = scole.run(sc, steps=STEPS)
        made = []

        def law(design, settings):
            made.append(UdcController(design, settings))
            return made[-1]

        sc["swap"] = [{"step": 100, "from": "controller", "to": "pyudc"}]
        py = scole.run(sc, steps=STEPS, laws={"pyudc": law})
        self.assertEqual([(w["step"], w["to"]) for w in py.summary["swaps"]], [(100, "pyudc")])
        self.assertEqual(len(made), 1)
        self.assertGreaterEqual(made[0].steps, STEPS - 100)
        self.assertEqual(py.digest, cpp.digest)
        # Without the law the external controller cannot run in process: a clear error.
        with self.assertRaises(ValueError) as e:
            scole.run(sc, steps=STEPS)
        self.assertIn("pyudc", str(e.exception))


if __name__ == "__main__":
    unittest.main(verbosity=2)
