#!/usr/bin/python3
"""Flow diagnostics of a granflow tumbler run, measured the way drum experiments measure.

Usage: /usr/bin/python3 scripts/drum_flow.py OUT_DIR [CASE_NAME] [SNAPSHOT.h5]
Uses the last snapshot unless one is given; scripts/plot_tumbler.py calls run() at the end of every
tumbler run. Writes into OUT_DIR: flow_profile.csv, flow_summary.csv (quantity,value,unit),
time_series.csv and figure3.png, and prints a summary. Loading, the drum radius, the bed mask, c(r)
and the segregation index are plot_tumbler's.

Geometry. The drum centre C is the domain centre ([tumbler] centre = [x, y] in run.toml overrides
it), R is [tumbler] radius, Omega = 2 pi rotation_rps with the sense of [tumbler] direction. The free
surface is the Phi = 0.3 iso-line (PHI_SURFACE, plot_tumbler's bed threshold): in every column the
topmost crossing, linear between cell centres. A straight line is fitted to the crossings of the middle
third of the chord (iterated: the chord comes from the fitted line and the circle); its angle is the
dynamic slope. The normal to the surface through the chord's midpoint passes through C; all profiles
are sampled on it, from wall to wall, every dx/8, by bilinear interpolation of cell-centred values:
Phi over the cells inside the drum (covered cells, volume_fraction = 0, carry the wall's velocity and
are masked), u and T weighted by Phi as well (momentum over mass), so vacuum and the dilute cloud
above the surface hardly count. The depth z is measured from the point where Phi first reaches 0.3
going down the normal (z < 0: above the surface); h is the distance from C to that point and
L = sqrt(R^2 - h^2) the half-chord.

Profile (lab frame). u is the lab velocity's component along the downslope tangent t (the direction
the drum carries the material above its centre; the surface must descend along it). u_rigid =
|Omega| (h - z) is the same component of the drum's rigid rotation. u_s = u(z = 0). The shear rate is
-du/dz (positive where u falls with depth).

Layer depth delta_0, three definitions (the first two in the lab frame):
  delta_sign: the first depth where u changes sign. In a half-filled drum that is the layer's base. In
    a drum filled beyond half (this one: h = R/2) the rigid bed between the layer and the centre also
    moves downslope, so u changes sign only near the centre, z ~ h, whatever the layer does.
  delta_10:   the first depth where u falls to 0.1 u_s. Beyond half fill it also measures partly the bed's
    rigid motion: below the layer u -> u_rigid = |Omega| (h - z), comparable to 0.1 u_s here.
  delta_rel:  the first depth where u - u_rigid falls to 10% of its surface value: the departure from
    the rigid rotation, the layer depth that does not depend on the fill.
Creep length: below delta_rel the motion relative to the drum decays into the bed. An exponential
a exp(-z / lambda) is fitted (least squares on log) to u - u_rigid from delta_rel down to where it
falls to 1% of its surface value. The relative velocity is fitted, not the lab
one, because the lab velocity below the layer tends to the rigid rotation, not to zero.

Mass balance (granular volume per unit width, m^2/s). Across the whole normal line the net flux of
Phi u is zero in a steady state.
  ratio (exact, no assumed packing) = Q_down / Q_up, Q_down = the integral of Phi u from the top wall
    down to delta_sign (the part moving downslope), Q_up = -integral of Phi u_rigid from delta_sign to
    the bottom wall (what the bed below brings if it turns rigidly with the drum). Exactly 1 for a
    steady drum whose bed below delta_sign turns with it, at any fill and layer depth; it catches wall
    slip, creep and an unsteady layer. (For a half-filled drum and uniform packing Q_up = Omega
    (R^2 - delta_sign^2) / 2; the integral from r = 0 to L of Omega r Phi dr is its thin-layer limit.)
  ratio_simple = Q_rel / (Phi_mean |Omega| L^2 / 2), Q_rel = the integral of
    Phi (u - u_rigid) over the whole line: the flux through the layer relative to the drum. For uniform
    packing Phi_mean, a steady state and any layer depth and fill, Q_rel = Phi_mean |Omega| L^2 / 2
    exactly (the integral of u_rigid over the line is -|Omega| L^2 / 2). Phi_mean: mean Phi on the line
    below the surface. It also reports ratio_simple_lab = Q_down / (Phi_mean |Omega| L^2 / 2), the
    same ratio taken in the lab frame: R^2 / L^2 = 4/3 for a perfect steady drum at 75% fill, since
    Q_down then carries the core above the centre too.

Time series (every snapshot; revolutions = t rotation_rps): core c (r < 0.3 R), wall c (0.9 R < r < R),
mass-weighted over the bed as plot_tumbler prints them; ring c = the largest of plot_tumbler's 20-ring
c(r) in 0.4 R < r/R < 0.8 R, and the ring radius = where that c(r) peaks there; the segregation index;
the dynamic slope, u_s, delta_rel and ratio (scripts/calibrate.py averages them over a time window).
t90 = the first time the segregation index reaches 90% of its last value (linear between snapshots).
"""
import csv
import math
import os
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import plot_tumbler as pt  # noqa: E402

PHI_SURFACE = 0.3  # the free surface: Phi crossing this going down (plot_tumbler's bed threshold)


def drum(out, d):
    """Centre (x, y), radius R, signed rotation rate Omega [rad/s] (counterclockwise > 0) and rev/s."""
    run_toml = os.path.join(out, "run.toml")
    tum = {}
    if os.path.exists(run_toml):
        with open(run_toml, "rb") as f:
            tum = tomllib.load(f).get("tumbler", {})
    centre = tum.get("centre", [(d["x"][0] + d["x"][-1]) / 2, (d["y"][0] + d["y"][-1]) / 2])
    rps = float(tum.get("rotation_rps", 0.05))
    sense = -1 if tum.get("direction", "clockwise") == "clockwise" else 1
    return np.array(centre[:2], float), pt.drum_radius(out), sense * 2 * math.pi * rps, rps


def interpolate(d, field, weight, px, py):
    """Bilinear interpolation of a cell-centred field at the points (px, py), each corner weighted by
    weight (0 masks it); NaN where all four corners are masked."""
    x, y = d["x"], d["y"]
    fx, fy = (px - x[0]) / (x[1] - x[0]), (py - y[0]) / (y[1] - y[0])
    i = np.clip(np.floor(fx).astype(int), 0, len(x) - 2)
    j = np.clip(np.floor(fy).astype(int), 0, len(y) - 2)
    ax, ay = fx - i, fy - j
    num = den = 0.0
    for di, dj, b in ((0, 0, (1 - ax) * (1 - ay)), (1, 0, ax * (1 - ay)), (0, 1, (1 - ax) * ay), (1, 1, ax * ay)):
        wb = b * weight[j + dj, i + di]
        num = num + wb * field[j + dj, i + di]
        den = den + wb
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / np.where(den > 0, den, 1), np.nan)


def surface_points(d):
    """(x, y) of the topmost Phi = PHI_SURFACE crossing in every column, linear between cell centres."""
    inside = d["volume_fraction"] > 0
    xs, ys = [], []
    for i, x in enumerate(d["x"]):
        Phi, y = d["Phi"][:, i], d["y"]
        top = [j for j in range(len(y) - 1) if inside[j, i] and inside[j + 1, i] and Phi[j] >= PHI_SURFACE > Phi[j + 1]]
        if top:
            j = top[-1]
            xs.append(x)
            ys.append(y[j] + (Phi[j] - PHI_SURFACE) / (Phi[j] - Phi[j + 1]) * (y[j + 1] - y[j]))
    return np.array(xs), np.array(ys)


def surface_line(d, centre, R, omega):
    """The free surface fitted over the middle third of its chord: the dynamic slope [deg], the upward
    unit normal n, the downslope tangent t and the points used."""
    xs, ys = surface_points(d)
    use = np.abs(xs - centre[0]) < 0.6 * R  # first guess: away from the wall
    for _ in range(4):
        b, a = np.polyfit(xs[use], ys[use], 1)
        n = np.array([-b, 1.0]) / math.hypot(b, 1.0)
        dist = (a + b * centre[0] - centre[1]) / math.hypot(b, 1.0)  # signed distance of the line from C
        L = math.sqrt(max(R * R - dist * dist, 0.0))
        along = (xs - centre[0]) * n[1] - (ys - centre[1]) * n[0]  # chord coordinate from its midpoint
        use = np.abs(along) <= L / 3
        if use.sum() < 3:
            use = np.argsort(np.abs(along))[:3]
    t = np.array([n[1], -n[0]]) * (-1 if omega > 0 else 1)  # the rigid rotation's direction above C
    if omega == 0 and t[1] > 0:  # no rotation: downhill
        t = -t
    return math.degrees(math.atan(abs(b))), n, t, (xs[use], ys[use])


def first_crossing(z, f, level, start=0.0):
    """The first z >= start where f falls to level (linear between samples); NaN if it never does."""
    k = np.where((z >= start) & np.isfinite(f))[0]
    if k.size == 0 or f[k[0]] <= level:
        return float("nan")
    for a, b in zip(k[:-1], k[1:]):
        if f[b] <= level:
            return float(z[a] + (f[a] - level) / (f[a] - f[b]) * (z[b] - z[a]))
    return float("nan")


def profile(d, centre, R, omega, n, t, samples_per_cell=8):
    """Phi, u (along t), u_rigid and T along the normal through C from the top wall to the bottom wall,
    against the depth z below the free surface; and h (C to the surface)."""
    ds = (d["x"][1] - d["x"][0]) / samples_per_cell
    s = np.arange(R, -R - ds / 2, -ds)  # signed distance from C along n, top wall first
    px, py = centre[0] + s * n[0], centre[1] + s * n[1]
    inside = (d["volume_fraction"] > 0).astype(float)
    mass = inside * d["Phi"]
    Phi = interpolate(d, d["Phi"], inside, px, py)
    u = interpolate(d, d["u"][..., 0] * t[0] + d["u"][..., 1] * t[1], mass, px, py)
    T = interpolate(d, d["T"], mass, px, py)
    # The surface: the first sample from the top where Phi reaches PHI_SURFACE (-Phi falls to -PHI_SURFACE).
    h = R - first_crossing(R - s, -np.nan_to_num(Phi), -PHI_SURFACE)
    z = h - s
    u_rigid = abs(omega) * s
    shear = -np.gradient(np.nan_to_num(u), z)
    return dict(z=z, Phi=Phi, u=u, u_rigid=u_rigid, T=T, shear=shear, h=h)


def layer(p, omega):
    """u_s, the three layer depths and the creep length of a profile."""
    z, u, rel = p["z"], p["u"], p["u"] - p["u_rigid"]
    u_s = float(np.interp(0.0, z, u))
    rel_s = u_s - abs(omega) * p["h"]
    delta_rel = first_crossing(z, rel, 0.1 * rel_s)
    # Creep: log-linear fit of u - u_rigid from delta_rel to where it falls to 1% of its surface value.
    z_end = np.nan_to_num(first_crossing(z, rel, 0.01 * rel_s), nan=z[-1])
    fit = (z >= delta_rel) & (z <= z_end) & (rel > 0)
    creep = -1 / np.polyfit(z[fit], np.log(rel[fit]), 1)[0] if fit.sum() >= 3 else float("nan")
    return dict(u_s=u_s, delta_sign=first_crossing(z, u, 0.0), delta_10=first_crossing(z, u, 0.1 * u_s),
                delta_rel=delta_rel, creep_length=creep)


def mass_balance(p, omega, R, delta_sign):
    """The fluxes and both ratios of the module docstring."""
    z, Phi = p["z"], np.nan_to_num(p["Phi"])

    def integral(f, m):
        return float(np.trapz(np.where(m, np.nan_to_num(f), 0.0), z))

    down = z <= (delta_sign if np.isfinite(delta_sign) else -np.inf)
    Q_down = integral(Phi * p["u"], down)
    Q_up = -integral(Phi * p["u_rigid"], ~down)
    Q_rel = integral(Phi * (p["u"] - p["u_rigid"]), np.isfinite(p["u"]))
    Phi_mean = float(np.nanmean(np.where(z >= 0, p["Phi"], np.nan)))
    Q_simple = Phi_mean * abs(omega) * (R * R - p["h"] ** 2) / 2
    return dict(Q_down=Q_down, Q_up=Q_up, ratio=Q_down / Q_up if Q_up else float("nan"), Q_rel=Q_rel,
                Phi_mean=Phi_mean, Q_simple=Q_simple, ratio_simple=Q_rel / Q_simple, ratio_simple_lab=Q_down / Q_simple)


def flow(d, out):
    """All single-snapshot flow diagnostics: a dict of the summary quantities, the profile and the geometry."""
    centre, R, omega, rps = drum(out, d)
    slope, n, t, fitted = surface_line(d, centre, R, omega)
    if t[1] > 0 and slope > 1:
        print("drum_flow: warning: the surface rises along the rotation's downslope direction", file=sys.stderr)
    p = profile(d, centre, R, omega, n, t)
    lay = layer(p, omega)
    return dict(time=d["time"], revolutions=d["time"] * rps, rps=rps, dynamic_slope=slope, h=p["h"],
                L=math.sqrt(R * R - p["h"] ** 2), **lay, **mass_balance(p, omega, R, lay["delta_sign"]),
                profile=p, centre=centre, R=R, n=n, fitted=fitted)


def mixing(d, R):
    """Core, ring and wall c, the ring's radius r/R and the segregation index (plot_tumbler's)."""
    X, Y = np.meshgrid(d["x"], d["y"])
    r = np.hypot(X, Y)
    bed, w = pt.bed_mask(d), d["Phi"] * d["volume_fraction"]

    def mean_c(lo, hi):
        m = bed & (r >= lo * R) & (r < hi * R)
        return float((d["c"][m] * w[m]).sum() / w[m].sum()) if w[m].sum() > 0 else float("nan")

    ring = [(c, rr) for (rr, c, _, k) in pt.radial_profile(d, R, 20) if 0.4 < rr < 0.8 and k > 0]
    c_ring, r_ring = max(ring) if ring else (float("nan"), float("nan"))
    return dict(core_c=mean_c(0, 0.3), ring_c=c_ring, ring_radius=r_ring, wall_c=mean_c(0.9, 1.0),
                segregation_index=pt.segregation_index(d))


def time_to_fraction(t, f, frac=0.9):
    """First time the rising f reaches frac of its last value, linear between samples."""
    k = int(np.argmax(f >= frac * f[-1]))
    if k == 0:
        return float(t[0])
    return float(t[k - 1] + (frac * f[-1] - f[k - 1]) / (f[k] - f[k - 1]) * (t[k] - t[k - 1]))


SERIES = ("time", "revolutions", "core_c", "ring_c", "ring_radius", "wall_c", "segregation_index",
          "dynamic_slope", "u_s", "delta_rel", "ratio")
SUMMARY = (("time", "s"), ("dynamic_slope", "deg"), ("h", "m"), ("L", "m"), ("u_s", "m/s"),
           ("delta_sign", "m"), ("delta_10", "m"), ("delta_rel", "m"), ("creep_length", "m"),
           ("Q_down", "m^2/s"), ("Q_up", "m^2/s"), ("ratio", "1"), ("Q_rel", "m^2/s"), ("Phi_mean", "1"),
           ("Q_simple", "m^2/s"), ("ratio_simple", "1"), ("ratio_simple_lab", "1"), ("t90", "s"),
           ("t90_revolutions", "rev"), ("segregation_index_final", "1"))


def figure(path, f, series):
    p = f["profile"]
    below = p["z"] >= -0.002
    z = 1000 * p["z"][below]
    fig, ax = plt.subplots(2, 2, figsize=(10, 8))
    a = ax[0, 0]
    a.plot(1000 * p["u"][below], z, "k-", label="u (lab)")
    a.plot(1000 * p["u_rigid"][below], z, "k:", label="rigid rotation")
    for key, style in (("delta_sign", "r--"), ("delta_10", "b--"), ("delta_rel", "g--")):
        if np.isfinite(f[key]):
            a.axhline(1000 * f[key], ls=style[1:], color=style[0], label=f"{key} = {1000 * f[key]:.1f} mm")
    a.axvline(0, color="grey", lw=0.5)
    a.invert_yaxis()
    a.set(xlabel="u along the surface [mm/s]", ylabel="depth below the surface [mm]",
          title=f"mid-chord normal, t = {f['time']:.1f} s")
    a.legend(fontsize=8)
    a = ax[0, 1]
    a.semilogx(np.maximum(p["T"][below], 1e-14), z, "r-", label="T [m^2/s^2]")
    a.semilogx(np.maximum(np.abs(p["shear"][below]), 1e-6), z, "b-", label="|du/dz| [1/s]")
    a.invert_yaxis()
    a.set(xlabel="T, shear rate", ylabel="depth [mm]")
    a.legend(fontsize=8)
    a = ax[1, 0]
    rev = [s["revolutions"] for s in series]
    for key in ("core_c", "ring_c", "wall_c", "segregation_index"):
        a.plot(rev, [s[key] for s in series], "o-", ms=3, label=key)
    a.set(xlabel="revolutions", ylabel="c, index", ylim=(0, 1))
    a.legend(fontsize=8)
    a2 = a.twinx()
    a2.plot(rev, [s["ring_radius"] for s in series], "k^:", ms=3)
    a2.set(ylabel="ring radius r/R (triangles)", ylim=(0, 1))
    a = ax[1, 1]
    centre, R, n = f["centre"], f["R"], f["n"]
    d = f["snapshot"]
    extent = [d["x"][0], d["x"][-1], d["y"][0], d["y"][-1]]
    a.imshow(np.ma.masked_where(d["volume_fraction"] <= 0, d["Phi"]), origin="lower", extent=extent, cmap="viridis")
    a.add_patch(plt.Circle(centre, R, fill=False, color="k", lw=1))
    a.plot([centre[0] - R * n[0], centre[0] + R * n[0]], [centre[1] - R * n[1], centre[1] + R * n[1]], "w-")
    a.plot(*f["fitted"], "r.", label=f"surface fit, {f['dynamic_slope']:.1f} deg")
    a.set_aspect("equal")
    a.set_title("Phi, the normal line and the fitted surface")
    a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run(out, case="tumbler", snap=None):
    """Write flow_profile.csv, flow_summary.csv, time_series.csv and figure3.png into out; return the
    summary dict."""
    snaps = pt.snapshots(out, case)
    snap = snap or snaps[-1]
    d = pt.load(snap)
    f = flow(d, out)
    f["snapshot"] = d
    R = f["R"]
    series = []
    for s in snaps:
        ds = pt.load(s)
        fs = flow(ds, out)
        series.append({**mixing(ds, R), **{k: fs[k] for k in ("time", "revolutions", "dynamic_slope", "u_s", "delta_rel", "ratio")}})
    times = np.array([s["time"] for s in series])
    index = np.array([s["segregation_index"] for s in series])
    f["t90"] = time_to_fraction(times, index) if len(series) > 1 else float("nan")
    f["t90_revolutions"] = f["t90"] * f["rps"]
    f["segregation_index_final"] = float(index[-1]) if len(index) else float("nan")
    p = f["profile"]
    with open(os.path.join(out, "flow_profile.csv"), "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["depth", "u_parallel", "u_rigid", "shear_rate", "T", "Phi"])
        for k in np.where(np.isfinite(p["Phi"]))[0]:
            wr.writerow([f"{p[c][k]:.6g}" for c in ("z", "u", "u_rigid", "shear", "T", "Phi")])
    with open(os.path.join(out, "flow_summary.csv"), "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["quantity", "value", "unit"])
        wr.writerows((k, f"{f[k]:.6g}", unit) for k, unit in SUMMARY)
    with open(os.path.join(out, "time_series.csv"), "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(SERIES)
        wr.writerows([f"{s[k]:.6g}" for k in SERIES] for s in series)
    figure(os.path.join(out, "figure3.png"), f, series)
    mm = 1000
    print(f"drum flow at t = {f['time']:.2f} s (mid-chord normal; flow_profile.csv, flow_summary.csv, figure3.png):")
    print(f"  dynamic slope {f['dynamic_slope']:.1f} deg, surface {mm * f['h']:.1f} mm above the centre, "
          f"half-chord {mm * f['L']:.1f} mm")
    print(f"  u_s {mm * f['u_s']:.1f} mm/s; layer depth: sign change {mm * f['delta_sign']:.1f} mm, "
          f"10% of u_s {mm * f['delta_10']:.1f} mm, 10% relative to the drum {mm * f['delta_rel']:.1f} mm; "
          f"creep length {mm * f['creep_length']:.2f} mm")
    print(f"  mass balance: {f['ratio']:.3f} (downslope / rigid upslope), "
          f"{f['ratio_simple']:.3f} (flux relative to the drum / Phi_mean Omega L^2/2 = {f['Q_simple']:.3g} m^2/s)")
    print(f"  segregation index {f['segregation_index_final']:.3f}, 90% of it at t = {f['t90']:.1f} s "
          f"({f['t90_revolutions']:.2f} rev); time_series.csv")
    return f


if __name__ == "__main__":
    run(sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else "tumbler", sys.argv[3] if len(sys.argv) > 3 else None)
