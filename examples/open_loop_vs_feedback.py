"""The paper's comparison on the physics plant: the NCS open loop against feedback on the arm.

Runs the 7.1 arm on the mujoco plant with the NCS polynomial open loop and with
iterative NCS steering (feedback at the level of plans), then compares them:
the table, and each run's joint error to the target on a log scale.

    .venv/bin/python examples/open_loop_vs_feedback.py [DURATION_S] [OUT_DIR]
"""

import sys
from pathlib import Path

import nhmm

duration = float(sys.argv[1]) if len(sys.argv) > 1 else 20.0
out = Path(sys.argv[2]) if len(sys.argv) > 2 else Path("recordings/open_loop_vs_feedback")

runs = [
    nhmm.simulate(name, plant="mujoco", duration=duration)
    for name in ("smooth_7_1_arm_ncs", "iterative_7_1_arm_ncs")
]
result = nhmm.compare(runs, out_dir=out)
print(result.text)
for r in runs:
    err = nhmm.summarize(r)["errors"]["arm_max_joint_rad"]
    print(f"{r.scenario.name:24s} max joint error at {r.t[-1]:.3g} s: {err:.3g} rad")
print("plots:", ", ".join(str(p) for p in result.plots))
