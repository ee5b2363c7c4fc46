#!/usr/bin/python3
"""Solver check: the default drum's surface flows. The paper's tumbler turns in the rolling regime
(Froude number Omega^2 R / g = 2.5e-4): a continuous flowing layer runs down the surface, much faster
than the wall (Omega R = 15.7 mm/s). Runs granflow's tumbler to t = 5 s with both pressure steps, the
case file's (64x64, implicit pressure) and the explicit one on 24x24, and asserts that
scripts/drum_flow.py's surface speed u_s at t = 3, 4 and 5 s (after the 2 s spin-up) is above
2 Omega R in each: a flowing layer runs several times faster, while a treatment of resting cells
that holds the turning surface still (one not gated to rest) leaves it turning with the drum at about
8 mm/s until it avalanches, which every other test lets pass.
Usage: /usr/bin/python3 scripts/test_drum_surface_flows.py GRANFLOW [OUT_DIR] [--step implicit|explicit]
(--step: only that run, so that CTest can run the two side by side).
"""
import math
import os
import sys

from drum_run import tumbler_time_series

OMEGA_R = 2 * math.pi * 0.05 * 0.05  # cases/tumbler.toml: 0.05 rev/s, radius 0.05 m


RUNS = {"implicit": ("case file (implicit, 64x64)", ()),
        "explicit": ("explicit, 24x24", ("flow.pressure=explicit", "grid.nx=24", "grid.ny=24"))}


def main(argv):
    steps = list(RUNS)
    if "--step" in argv:
        k = argv.index("--step")
        if k + 1 >= len(argv) or argv[k + 1] not in RUNS:
            sys.exit("test_drum_surface_flows: --step takes implicit or explicit")
        steps = [argv[k + 1]]
        argv = argv[:k] + argv[k + 2:]
    failed = 0
    for name, sets in (RUNS[s] for s in steps):
        out = os.path.join(argv[1], name.split()[0].strip("(,")) if len(argv) > 1 else None
        rows = tumbler_time_series(argv[0], sets + ("time.t_end=5",), 3.0, 5.0, out)
        if rows is None:
            return 1
        speeds = [float(row["u_s"]) for row in rows]
        print(name + ": surface speed u_s at t = " +
              ", ".join(f"{row['time']} s: {1e3 * u:.1f} mm/s" for row, u in zip(rows, speeds)))
        ok = len(speeds) == 3 and all(u > 2 * OMEGA_R for u in speeds)
        print(("ok   " if ok else "FAIL ") + f"every u_s above 2 Omega R = {2e3 * OMEGA_R:.1f} mm/s")
        failed += not ok
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
