"""The Python half of the Python comparison (python_ratio.sh): the same as
mdem_bench_python_step, through the package mdem. Usage: python_step.py SCENARIO [KEY=VALUE...]"""

import json
import sys
import time

import mdem

sim = mdem.Simulation(mdem.Scenario.load(sys.argv[1], sys.argv[2:]))
t0 = time.perf_counter()
sim.run()
seconds = time.perf_counter() - t0
s = sim.summary()
print(json.dumps({"disks": s["particles"], "steps": s["steps"], "seconds": seconds,
                  "rate": s["particles"] * s["steps"] / seconds}))
