#!/usr/bin/env python3
"""A controller process whose law is Python: uniform damping control (scole.laws.UdcController)
as a lockstep node on the C++ node runtime. The scenario names it as a controller of type
"external" (swap_udc_to_python_udc.toml):

    [[controllers]]
    name = "pyudc"
    type = "external"
    R = 0.01

It joins a run by its id and is swapped in live:

    python3 udc_controller.py --join RUN_ID --instance pyudc &
    scole swap --run RUN_ID --to pyudc

or the run starts it ([[launch]] components = ["pyudc"] command = "python3 udc_controller.py {args}").
On exit it prints how many steps its law computed and their mean time.
"""
import sys
import time

import scole
from scole.laws import UdcController


class Timed(UdcController):
    def __init__(self, design, settings):
        super().__init__(design, settings)
        self.seconds = 0.0
        laws.append(self)

    def compute(self, k, y):
        t0 = time.perf_counter()
        u = super().compute(k, y)
        self.seconds += time.perf_counter() - t0
        return u


laws = []

if __name__ == "__main__":
    rc = scole.run_controller(Timed)
    for law in laws:
        print("%s: computed %d steps, %.2f us a step in Python" %
              (law.name, law.steps, 1e6 * law.seconds / max(law.steps, 1)), file=sys.stderr)
    sys.exit(rc)
