"""Load a bundled scenario, simulate it on the MuJoCo plant, look at the arrays.

.venv/bin/python examples/quickstart.py [DURATION_S]
"""

import sys

import nhmm

duration = float(sys.argv[1]) if len(sys.argv) > 1 else 5.0
res = nhmm.simulate(nhmm.load_scenario("paper_7_1_arm_ncs"), plant="mujoco", duration=duration)
df = res.to_pandas()

print(df[["theta1", "theta2", "theta3", "v", "v_ref"]].tail())
print("status:", res.status)
print("final errors:", nhmm.summarize(res)["errors"])
