#!/usr/bin/python3
"""Log-log plot of error against wall time (and against cells) from a granflow convergence.csv.

Usage: /usr/bin/python3 scripts/plot_convergence.py convergence.csv out.png [title]
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    src, dst = sys.argv[1], sys.argv[2]
    title = sys.argv[3] if len(sys.argv) > 3 else src
    with open(src) as f:
        rows = list(csv.DictReader(f))
    cells = [float(r["cells"]) for r in rows]
    err = [float(r["error_l1"]) for r in rows]
    wall = [max(float(r["wall_s"]), 1e-6) for r in rows]
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.8))
    a.loglog(wall, err, "o-")
    a.set_xlabel("wall time of the solve [s]")
    a.set_ylabel("L1 error")
    a.set_title("error against run time")
    b.loglog(cells, err, "s-", label="measured")
    ref = [err[0] * (cells[0] / c) for c in cells]
    b.loglog(cells, ref, "k--", lw=0.8, label="2nd order (h^2)")
    b.set_xlabel("cells")
    b.set_title("error against resolution")
    b.legend()
    for ax in (a, b):
        ax.grid(True, which="both", alpha=0.3)
    fig.suptitle(f"granflow verify {title}")
    fig.tight_layout()
    fig.savefig(dst, dpi=110)


if __name__ == "__main__":
    main()
