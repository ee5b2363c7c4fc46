#!/usr/bin/python3
"""Figures and profiles of a granflow tumbler run (the paper's figures 1 and 2).

Usage: /usr/bin/python3 scripts/plot_tumbler.py OUT_DIR [CASE_NAME] [SNAPSHOT.h5]
Writes into OUT_DIR: figure1.png (c = phi/Phi, scale 0..1), figure2.png (Phi, scale 0.6..0.66),
profiles.csv (azimuthally averaged c(r) and Phi(r) of the bed, r/R bins), segregation_index.csv
(the index over every snapshot of the run: standard deviation of c over the bed, mass-weighted,
divided by its fully segregated value sqrt(cm (1 - cm))), and prints the drum's checks (core,
ring, wall, packing, surface angle, flowing-layer thickness). Uses the last snapshot unless one is
given. scripts/tumbler_grid_study.py uses its functions.
"""
import csv
import glob
import math
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load(path):
    with h5py.File(path, "r") as h:
        d = {k: h[k][0] for k in ("Phi", "c", "T", "volume_fraction", "Phimax") if k in h}
        d["u"] = h["u"][0]
        d["x"], d["y"] = h["x"][:], h["y"][:]
        d["time"] = float(h.attrs["time"])
    return d


def snapshots(out, case="tumbler"):
    return sorted(glob.glob(os.path.join(out, case + "_[0-9]*.h5")))


def drum_radius(out):
    R = 0.05
    run_toml = os.path.join(out, "run.toml")
    if os.path.exists(run_toml):  # the drum radius as the run had it
        import re
        m = re.search(r"^\s*radius\s*=\s*([0-9.eE+-]+)", open(run_toml).read(), re.M)
        if m:
            R = float(m.group(1))
    return R


def segregation_strength(out):
    """S0 as the run had it (run.toml, [segregation]), else MODEL.md's 1.5 s^2/m."""
    S0 = 1.5
    run_toml = os.path.join(out, "run.toml")
    if os.path.exists(run_toml):
        import re
        m = re.search(r"^\[segregation\][^\[]*?^\s*S0\s*=\s*([0-9.eE+-]+)", open(run_toml).read(), re.M | re.S)
        if m:
            S0 = float(m.group(1))
    return S0


def bed_mask(d):
    """Cells of the bed: inside the drum and denser than 0.3 (the dilute cloud above is not bed)."""
    return (d["volume_fraction"] > 0) & (d["Phi"] > 0.3)


def radial_profile(d, R, nbins):
    """Mass-weighted mean c and mean Phi of the bed in nbins rings of r/R."""
    X, Y = np.meshgrid(d["x"], d["y"])
    r = np.hypot(X, Y)
    bed = bed_mask(d)
    edges = np.linspace(0, R, nbins + 1)
    rows = []
    for a, b in zip(edges[:-1], edges[1:]):
        m = bed & (r >= a) & (r < b)
        w = (d["Phi"] * d["volume_fraction"])[m]
        rows.append(((a + b) / 2 / R, float((d["c"][m] * w).sum() / w.sum()) if w.sum() > 0 else float("nan"),
                     float(d["Phi"][m].mean()) if m.any() else float("nan"), int(m.sum())))
    return rows


def segregation_index(d):
    """Mass-weighted standard deviation of c over the bed over its fully segregated value."""
    bed = bed_mask(d)
    w = (d["Phi"] * d["volume_fraction"])[bed]
    c = d["c"][bed]
    cm = (w * c).sum() / w.sum()
    return float(np.sqrt((w * (c - cm) ** 2).sum() / w.sum()) / np.sqrt(cm * (1 - cm)))


def flowing_layer(d, R):
    """Thickness of the agitated layer (T > 1e-6 m^2/s^2) on the vertical through the drum centre:
    cells counted from the top bed cell down, times the cell height; and that cell count."""
    i = int(np.argmin(np.abs(d["x"])))
    bed = bed_mask(d)[:, i]
    col = np.where(bed)[0]
    if col.size == 0:
        return float("nan"), 0
    n = 0
    for j in col[::-1]:
        if d["T"][j, i] > 1e-6:
            n += 1
        else:
            break
    dy = d["y"][1] - d["y"][0]
    return n * dy, n


def flowing_depth(d, T_edge=1e-6):
    """The flowing layer's depth on the vertical through the drum centre, interpolated between cell
    centres so that grids compare (the cell count above is quantised by the cell): from the free
    surface (Phi crossing 0.3) down to where T crosses T_edge (log T linear between centres)."""
    i = int(np.argmin(np.abs(d["x"])))
    y, Phi, T = d["y"], d["Phi"][:, i], d["T"][:, i]
    inside = d["volume_fraction"][:, i] > 0
    top = [j for j in range(len(y) - 1) if inside[j] and Phi[j] >= 0.3 > Phi[j + 1]]
    if not top:
        return float("nan")
    j = top[-1]
    y_surface = y[j] + (Phi[j] - 0.3) / (Phi[j] - Phi[j + 1]) * (y[j + 1] - y[j])
    while j > 0 and inside[j - 1] and T[j] > T_edge:
        j -= 1
    if T[j] > T_edge or T[j + 1] <= T_edge or T[j] <= 0:
        return float("nan")
    a, b = math.log(T[j]), math.log(T[j + 1])
    y_edge = y[j] + (math.log(T_edge) - a) / (b - a) * (y[j + 1] - y[j])
    return y_surface - y_edge


def mean_c(d, R, rlo, rhi):
    """Mass-weighted mean c of the bed between rlo R and rhi R."""
    X, Y = np.meshgrid(d["x"], d["y"])
    m = bed_mask(d) & (np.hypot(X, Y) >= rlo * R) & (np.hypot(X, Y) < rhi * R)
    w = (d["Phi"] * d["volume_fraction"])[m]
    return float((d["c"][m] * w).sum() / w.sum()) if w.sum() > 0 else float("nan")


def surface_angle(d, R):
    """Free-surface angle [deg]: a line fit through the topmost bed cell of each column away from the wall."""
    bed = bed_mask(d)
    xs, ys = [], []
    for i, x in enumerate(d["x"]):
        if abs(x) > 0.6 * R:
            continue
        col = np.where(bed[:, i])[0]
        if col.size:
            xs.append(x)
            ys.append(d["y"][col.max()])
    return math.degrees(math.atan(abs(np.polyfit(xs, ys, 1)[0]))) if len(xs) > 2 else float("nan")


def drum_checks(d, R, rows=None):
    """The paper's checks of one snapshot: core, ring, wall c, the static bed's Phi range, the largest
    Phimax, the free-surface angle, the interpolated flowing layer [m] and the segregation index.
    rows: radial_profile(d, R, 20) if already computed."""
    rows = rows if rows is not None else radial_profile(d, R, 20)
    ring = [c for (rr, c, _, n) in rows if 0.4 < rr < 0.8 and n > 0]
    bed = bed_mask(d)
    k = {"core": mean_c(d, R, 0, 0.3), "ring": max(ring) if ring else float("nan"), "wall": mean_c(d, R, 0.9, 1.0),
         "angle": surface_angle(d, R), "layer": flowing_depth(d), "index": segregation_index(d), "time": d["time"]}
    static = bed & (d["T"] < 1e-6)  # below the flowing layer: no agitation
    if static.any():
        k["static_Phi"] = (float(d["Phi"][static].min()), float(d["Phi"][static].max()))
    if "Phimax" in d:
        k["Phimax"] = float(d["Phimax"][bed].max())
    return k


def main():
    out = sys.argv[1]
    case = sys.argv[2] if len(sys.argv) > 2 else "tumbler"
    snap = sys.argv[3] if len(sys.argv) > 3 else snapshots(out, case)[-1]
    d = load(snap)
    R = drum_radius(out)
    inside = d["volume_fraction"] > 0
    bed = bed_mask(d)
    extent = [d["x"][0], d["x"][-1], d["y"][0], d["y"][-1]]
    for name, field, lo, hi, label in (("figure1.png", d["c"], 0.0, 1.0, "c = phi / Phi"),
                                       ("figure2.png", d["Phi"], 0.6, 0.66, "Phi")):
        fig, ax = plt.subplots(figsize=(5.2, 4.4))
        masked = np.ma.masked_where(~bed if name == "figure1.png" else ~inside, field)
        im = ax.imshow(masked, origin="lower", extent=extent, cmap="jet", vmin=lo, vmax=hi)
        ax.add_patch(plt.Circle((0, 0), R, fill=False, color="k", lw=1))
        ax.set_aspect("equal")
        ax.set_title(f"{label} at t = {d['time']:.2f} s")
        fig.colorbar(im, ax=ax)
        fig.tight_layout()
        fig.savefig(os.path.join(out, name), dpi=120)
        plt.close(fig)
    rows = radial_profile(d, R, 20)  # azimuthal averages over the bed, 20 radial bins
    with open(os.path.join(out, "profiles.csv"), "w", newline="") as f:
        wr = csv.writer(f)
        wr.writerow(["r_over_R", "c_mean", "Phi_mean", "cells"])
        wr.writerows(rows)

    k = drum_checks(d, R, rows)
    print(f"t = {d['time']:.3f} s, snapshot {os.path.basename(snap)}")
    print(f"core   mean c (r < 0.3 R):       {k['core']:.3f}   (paper: unchanged, 0.5)")
    print(f"ring   max c in 0.4 R < r < 0.8 R: {k['ring']:.3f}   (paper: small particles, >= 0.65)")
    print(f"wall   mean c (0.9 R < r < R):    {k['wall']:.3f}   (paper: large particles, < 0.4)")
    if "static_Phi" in k:
        print(f"static bed Phi range:             {k['static_Phi'][0]:.3f} .. {k['static_Phi'][1]:.3f}")
    if "Phimax" in k:
        print(f"largest Phimax in the bed:        {k['Phimax']:.3f}")
    if "angle" in k:
        print(f"free-surface angle:               {k['angle']:.1f} deg")
    thick, ncells = flowing_layer(d, R)
    print(f"flowing layer at the centre:      {1000 * thick:.1f} mm ({ncells} cells, T > 1e-6), R = {1000 * R:.0f} mm")
    print(f"flowing layer, interpolated:      {1000 * flowing_depth(d):.1f} mm (surface Phi = 0.3 to T = 1e-6)")
    # The vertical through the centre: how T decays below the layer, and the segregation speed
    # S0 sqrt(T) g it leaves in the slowly turning bed (what decides whether the core stays mixed).
    S0 = segregation_strength(out)
    ic = int(np.argmin(np.abs(d["x"])))
    with open(os.path.join(out, "centre_column.csv"), "w", newline="") as f:
        wr = csv.writer(f)
        wr.writerow(["y", "Phi", "c", "T", "segregation_speed"])
        for j in range(len(d["y"])):
            if inside[j, ic]:
                T = max(float(d["T"][j, ic]), 0.0)
                wr.writerow([d["y"][j], d["Phi"][j, ic], d["c"][j, ic], T, S0 * math.sqrt(T) * 9.81])
    jc = int(np.argmin(np.abs(d["y"])))
    print(f"T at the drum centre:             {d['T'][jc, ic]:.1e} m^2/s^2 (segregation speed "
          f"{S0 * math.sqrt(max(float(d['T'][jc, ic]), 0.0)) * 9.81:.1e} m/s; centre_column.csv)")
    # Segregation index over the run, from every snapshot (also for runs that predate the column).
    with open(os.path.join(out, "segregation_index.csv"), "w", newline="") as f:
        wr = csv.writer(f)
        wr.writerow(["time", "segregation_index"])
        for s in snapshots(out, case):
            ds = load(s)
            wr.writerow([ds["time"], segregation_index(ds)])
    print(f"segregation index:                {segregation_index(d):.3f}   (0 mixed, 1 fully segregated)")
    import drum_flow  # drum flow diagnostics: flow_*.csv, time_series.csv, figure3.png
    drum_flow.run(out, case, snap)


if __name__ == "__main__":
    main()
