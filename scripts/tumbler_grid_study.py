#!/usr/bin/python3
"""Grid study of the tumbler: the radial profile c(r) on successive grids at one time.

Usage: /usr/bin/python3 scripts/tumbler_grid_study.py [--time T] [--bins N] OUT_DIR ... (coarse to fine)
For each run folder, takes the snapshot closest to T (default: the latest time every run reached),
computes the azimuthally averaged c(r) and Phi(r) of the bed in N rings (default 10) and the paper's
checks, prints the differences between successive grids (mean and max |c_fine - c_coarse| over the
rings both have), and writes grid_study.csv and grid_study.png into the last folder.
A parameter study compares runs on one grid the same way: --labels names them (one label per run,
comma-separated, e.g. --labels "default,S0 = 0.3"), --png writes the figure elsewhere.
"""
import argparse
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import plot_tumbler as pt  # noqa: E402


def closest(out, t):
    best = None
    for s in pt.snapshots(out):
        d = pt.load(s)
        if best is None or abs(d["time"] - t) < abs(best[1]["time"] - t):
            best = (s, d)
    return best


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--time", type=float)
    ap.add_argument("--bins", type=int, default=10)
    ap.add_argument("--labels", help="comma-separated names of the runs (default: their grids)")
    ap.add_argument("--png", help="where to write the figure (default: grid_study.png in the last folder)")
    ap.add_argument("runs", nargs="+")
    a = ap.parse_args()
    labels = a.labels.split(",") if a.labels else None
    if labels is not None and len(labels) != len(a.runs):
        ap.error(f"--labels names {len(labels)} runs, {len(a.runs)} given")
    t = a.time
    if t is None:
        t = min(pt.load(pt.snapshots(o)[-1])["time"] for o in a.runs)
    rows, profiles = [], []
    for o in a.runs:
        snap, d = closest(o, t)
        R = pt.drum_radius(o)
        prof = pt.radial_profile(d, R, a.bins)
        n = labels[len(profiles)] if labels else f"{len(d['x'])}^2"
        profiles.append((n, d["time"], prof))
        k = pt.drum_checks(d, R)
        thick, cells = pt.flowing_layer(d, R)
        ic, jc = int(np.argmin(np.abs(d["x"]))), int(np.argmin(np.abs(d["y"])))
        rows.append((o, n, d["time"], k["core"], k["ring"], k["wall"], k["index"], thick, cells, k["layer"],
                     float(d["T"][jc, ic])))
    print(f"grid study at t = {t:.2f} s ({a.bins} rings)")
    width = max(6, max(len(n) for _, n, *_ in rows))
    print(f"{'run':{width}}  t [s]   core c  ring max c  wall c  seg. index  flowing layer          interpolated  T centre")
    for (o, n, tt, core, ring, wall, si, thick, cells, depth, Tc) in rows:
        print(f"{n:{width}}  {tt:6.2f}  {core:6.3f}  {ring:10.3f}  {wall:6.3f}  {si:10.3f}  {1000 * thick:5.1f} mm ({cells} cells)"
              f"  {1000 * depth:8.1f} mm  {Tc:.1e}")
    for (n0, _, p0), (n1, _, p1) in zip(profiles[:-1], profiles[1:]):
        diffs = [abs(b[1] - a_[1]) for a_, b in zip(p0, p1) if a_[3] > 0 and b[3] > 0]
        print(f"|c({n1}) - c({n0})| over {len(diffs)} rings: mean {np.mean(diffs):.4f}, max {np.max(diffs):.4f}")
    last = a.runs[-1]
    with open(os.path.join(last, "grid_study.csv"), "w", newline="") as f:
        wr = csv.writer(f)
        wr.writerow(["r_over_R"] + [f"c_{n}" for n, _, _ in profiles])
        for k in range(a.bins):
            wr.writerow([profiles[0][2][k][0]] + [p[k][1] for _, _, p in profiles])
    fig, ax = plt.subplots(figsize=(5.2, 3.8))
    for n, tt, p in profiles:
        ax.plot([q[0] for q in p], [q[1] for q in p], "o-", label=f"{n}, t = {tt:.1f} s")
    ax.axhline(0.5, color="grey", lw=0.5)
    ax.set_xlabel("r / R")
    ax.set_ylabel("mean c of the bed")
    ax.set_ylim(0, 1)
    ax.legend()
    fig.tight_layout()
    png = a.png or os.path.join(last, "grid_study.png")
    fig.savefig(png, dpi=120)
    print(f"wrote {os.path.join(last, 'grid_study.csv')} and {png}")


if __name__ == "__main__":
    main()
