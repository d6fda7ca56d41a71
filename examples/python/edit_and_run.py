#!/usr/bin/env python3
"""Load a scenario, change keys, run it in this process and look at the record as numpy
arrays with units (and as a pandas DataFrame when pandas is installed).

    edit_and_run.py [SCENARIO] [STEPS]
"""
import sys

import numpy as np

import scole

name = sys.argv[1] if len(sys.argv) > 1 else "fig6_roll30_udc10"
steps = int(sys.argv[2]) if len(sys.argv) > 2 else 500

sc = scole.Scenario.load(name)
print("scenario %s, controller %s, R = %s" % (sc.name, sc["controller.type"], sc.get("controller.R")))
results = {}
for R in (0.01, 0.1):
    sc["controller.R"] = R           # any dotted key: "scenario.seed", "sensors.noise_std", ...
    res = scole.run(sc, steps=steps)
    rec = res.record
    results[R] = res
    e = rec["energy_total"]
    print("R = %-5g: %d steps, digest %s" % (R, rec.steps, res.digest[:16]))
    print("   energy_total [%s]: start %.4g, end %.4g; peak %.4g" %
          (rec.units["energy_total"], e[0], e[-1], np.max(e)))
    print("   cmd: %d actuators [%s], max |cmd| %.4g" %
          (rec["cmd"].shape[1], ", ".join(sorted(set(rec.units["cmd"]))), np.max(np.abs(rec["cmd"]))))
    print("   summary: effort %.4g lbf s, final energy %.4g ft lbf" %
          (res.summary["effort"], res.summary["final_energy"]))
try:
    df = results[0.01].record.to_dataframe()
    print("DataFrame: %d rows x %d columns; units of antenna_rot.x0: %s" %
          (len(df), len(df.columns), df.attrs["units"]["antenna_rot.x0"]))
except ImportError as e:
    print("(no DataFrame: %s)" % e)
