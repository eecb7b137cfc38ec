"""The peer for the kinematic-plant benchmark: Peter Corke's Robotics Toolbox for Python.

Runs the 7.2 Astolfi platform run (k = 1, Λ eigenvalues −2, from (1, 1, 1) to the
origin, dt = 1 ms) with ``roboticstoolbox.mobile.Unicycle`` driven by a control
callable, and prints ``{"steps_per_s": ...}``. Run with the peer's own Python
(``make bench`` installs it into ``.venv-peer``; it is not a dependency of nhmm).
"""

import json
import math
import sys
import time

from roboticstoolbox.mobile import Unicycle

K, P2, P3 = 1.0, -5.0, 9.0  # place_poles(3, 1.0): all eigenvalues of Λ at -2


def astolfi(vehicle, t, x):
    x0, y0, th = x
    z1 = th
    z2 = -x0 * math.cos(th) - y0 * math.sin(th)
    z3 = -x0 * math.sin(th) + y0 * math.cos(th)
    if abs(z1) <= 2.2e-10:
        return 0.0, 0.0
    u1 = -K * z1
    u2 = P2 * z2 + P3 * z3 / z1
    return -u2 - u1 * z3, u1


def main() -> None:
    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 20.0
    veh = Unicycle(dt=1e-3, x0=[1.0, 1.0, 1.0])
    t0 = time.perf_counter()
    veh.run(T=seconds, x0=[1.0, 1.0, 1.0], control=astolfi, animate=False)
    wall = time.perf_counter() - t0
    steps = round(seconds / 1e-3)
    final = [float(v) for v in veh.x]
    print(json.dumps({"steps_per_s": steps / wall, "steps": steps, "final": final}))


if __name__ == "__main__":
    main()
