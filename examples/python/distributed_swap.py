#!/usr/bin/env python3
"""A distributed run started from Python (one process per component over DDS), a controller
written in Python joining it by its run id, and a live swap to it:

    distributed_swap.py [DOMAIN] [STEPS]

The scenario (swap_udc_to_python_udc.toml) runs decentralized UDC in C++ with the same law in
Python (udc_controller.py) as a standby; after the swap the Python law drives the actuators.
The run's digest equals the in-process run's without the swap (the same arithmetic).
"""
import os
import subprocess
import sys

import scole

here = os.path.dirname(os.path.abspath(__file__))
domain = int(sys.argv[1]) if len(sys.argv) > 1 else 42
steps = int(sys.argv[2]) if len(sys.argv) > 2 else 3000

sc = scole.Scenario.load(os.path.join(here, "swap_udc_to_python_udc.toml"))
run = scole.DistributedRun(sc, out_dir="out/py_distributed_swap", domain=domain, steps=steps)
run.start()
run.wait_registered()
ctl = subprocess.Popen([sys.executable, os.path.join(here, "udc_controller.py"),
                        "--join", run.run_id, "--instance", "pyudc"])
try:
    swap = run.swap("pyudc")
    print("swap:", swap)
    res = run.wait()
finally:
    ctl.wait(timeout=120)
print("live run: %d steps, %.0f steps/s, digest %s" %
      (res.summary["steps"], res.summary.get("steps_per_s", 0), res.digest))
ref = scole.run(sc, steps=steps)
print("in process, no swap: digest %s (%s)" % (ref.digest, "equal" if ref.digest == res.digest else "DIFFERENT"))
