#!/usr/bin/env python3
"""The shipped model's modes from Python (or a model file: modes.py models/x.toml)."""
import sys

import scole

m = scole.modes(sys.argv[1] if len(sys.argv) > 1 else "", count=10)
print("model:", m.model)
print("rigid-body modes (Hz):", " ".join("%.2e" % f for f in m.rigid_hz))
for i, f in enumerate(m.elastic_hz):
    ref = " (Table 1: %.4f, %+.2f %%)" % (m.table1_hz[i], 100 * m.rel_err[i]) if i < len(m.rel_err) else ""
    print("elastic mode %2d: %8.4f Hz%s" % (i + 1, f, ref))
