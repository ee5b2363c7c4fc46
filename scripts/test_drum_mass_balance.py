#!/usr/bin/python3
"""Solver check: in the default drum (MODEL.md's parameters) the flux through the flowing
layer balances what the rigidly turning bed brings up. Runs granflow's tumbler on 32x32 (implicit
pressure, the grid from which on the ratio has converged: 0.97-1.00 on 32x32 to 64x64) to t = 8 s and
asserts that the mean of scripts/drum_flow.py's packing-free mass-balance ratio over the developed
flow (t = 4..8 s, five snapshots) is within 5% of 1, and every snapshot's within 10%. The ratio is
exact only for a steady drum: at t = 3 s the bed is still spinning up (1.106 here, 0.81 on 64x64). A drum whose
downslope transport were numerical flux, or whose bed slipped at the wall, fails it (16x16: 0.84).
Usage: /usr/bin/python3 scripts/test_drum_mass_balance.py GRANFLOW [OUT_DIR]
"""
import sys

from drum_run import tumbler_time_series


def main(argv):
    rows = tumbler_time_series(argv[0], ("grid.nx=32", "grid.ny=32", "time.t_end=8", "flow.pressure=implicit"), 4.0, 8.0,
                               argv[1] if len(argv) > 1 else None)
    if rows is None:
        return 1
    ratios = [float(row["ratio"]) for row in rows]
    mean = sum(ratios) / len(ratios)
    print("mass-balance ratio at t = " + ", ".join(f"{row['time']} s: {x:.4f}" for row, x in zip(rows, ratios)))
    ok = len(ratios) == 5 and abs(mean - 1) <= 0.05 and all(abs(x - 1) <= 0.10 for x in ratios)
    print(("ok   " if ok else "FAIL ") + f"mean {mean:.4f} over {len(ratios)} snapshots (within 5% of 1, each within 10%)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
