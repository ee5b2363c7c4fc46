#!/usr/bin/python3
"""The docs' tables, regenerated from run outputs (Markdown on standard output).

Usage:
  /usr/bin/python3 scripts/report.py claims OUT [OUT ...]      README's table of the paper's claims
  /usr/bin/python3 scripts/report.py drum OUT [OUT ...] REF    docs/validation.md's error against run time
  /usr/bin/python3 scripts/report.py verify DIR [DIR ...]      docs/validation.md's convergence table
  /usr/bin/python3 scripts/report.py tradeoff PNG OUT [OUT ...] docs/drum.md's core against ring, by law

OUT is a drum run's output folder (granflow run cases/tumbler.toml --out OUT; the last snapshot is
used, and flow_summary.csv where scripts/drum_flow.py wrote one); REF the reference run (the finest
grid) that the others' c(r) is compared with over 10 rings. DIR is a granflow verify output folder
(out/verify-NAME). Each table is printed with the command that made it.
"""
import csv
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_tumbler as pt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def last_snapshot(out):
    snaps = pt.snapshots(out, case_name(out))
    if not snaps:
        sys.exit(f"report: no snapshot in {out}")
    return pt.load(snaps[-1])


def case_name(out):
    """The case name from the run's run.toml (the snapshots are <name>_NNNN.h5)."""
    path = os.path.join(out, "run.toml")
    if os.path.exists(path):
        section = ""
        for line in open(path):
            line = line.strip()
            if line.startswith("["):
                section = line.strip("[]")
            elif section == "case" and line.startswith("name"):
                return line.split("=", 1)[1].split("#")[0].strip().strip('"')
    return "tumbler"


def label(out, d):
    return f"{os.path.basename(os.path.normpath(out))} ({len(d['x'])}x{len(d['y'])})"


def run_cost(out):
    """Steps and wall seconds of a run, from the last row of its history.csv."""
    rows = read_csv(os.path.join(out, "history.csv"))
    last = rows[-1]
    return int(float(last["step"])), float(last.get("wall_s", last.get("wall_seconds", "nan")))


def flow_row(k):
    f = k["flow"]
    if not all(q in f for q in ("dynamic_slope", "u_s", "delta_rel")):
        return "-"
    return f"{f['dynamic_slope']:.1f} deg / {1e3 * f['u_s']:.1f} mm/s / {1e3 * f['delta_rel']:.1f} mm"


def claims(outs):
    runs = []
    for o in outs:
        d = last_snapshot(o)
        k = pt.drum_checks(d, pt.drum_radius(o))
        fs = os.path.join(o, "flow_summary.csv")
        k["flow"] = {r["quantity"]: float(r["value"]) for r in read_csv(fs)} if os.path.exists(fs) else {}
        runs.append((label(o, d), k))
    print(f"<!-- scripts/report.py claims {' '.join(outs)} -->")
    print("| paper's claim (t = %.0f s) | %s |" % (runs[0][1]["time"], " | ".join(n for n, _ in runs)))
    print("| --- |" + " --- |" * len(runs))
    rows = [("unchanged core: mean c inside 0.3 R = 0.5 +- 0.03", lambda k: f"{k['core']:.3f}"),
            ("ring of small particles: max c in 0.4..0.8 R >= 0.65", lambda k: f"{k['ring']:.3f}"),
            ("large particles at the wall: mean c in 0.9 R..R < 0.4", lambda k: f"{k['wall']:.3f}"),
            ("static-bed Phi within 0.55..0.67",
             lambda k: "%.3f..%.3f" % k["static_Phi"] if "static_Phi" in k else "-"),
            ("largest Phimax >= 0.675", lambda k: f"{k['Phimax']:.3f}" if "Phimax" in k else "-"),
            ("free surface near the repose angle (~24 deg)", lambda k: f"{k['angle']:.1f} deg"),
            ("segregation index", lambda k: f"{k['index']:.3f}"),
            ("dynamic slope / surface speed / velocity-defined layer (drum_flow.py)", flow_row)]
    for name, f in rows:
        print(f"| {name} | " + " | ".join(f(k) for _, k in runs) + " |")


def drum(outs):
    if len(outs) < 2:
        sys.exit("report: drum needs at least one run and the reference run")
    ref_out = outs[-1]
    ref = pt.radial_profile(last_snapshot(ref_out), pt.drum_radius(ref_out), 10)
    print(f"<!-- scripts/report.py drum {' '.join(outs)} -->")
    print("| run | steps | wall | core c | ring max c | wall c | index | layer | mean (max) \\|c(r) - c_ref(r)\\| |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for o in outs:
        d = last_snapshot(o)
        R = pt.drum_radius(o)
        k = pt.drum_checks(d, R)
        steps, wall = run_cost(o)
        if o == ref_out:
            diff = "-"
        else:
            prof = pt.radial_profile(d, R, 10)
            dc = [abs(a[1] - b[1]) for a, b in zip(prof, ref) if a[3] > 0 and b[3] > 0]
            diff = f"{sum(dc) / len(dc):.4f} ({max(dc):.3f})"
        print(f"| {label(o, d)} | {steps:,} | {wall:.0f} s | {k['core']:.3f} | {k['ring']:.3f} | {k['wall']:.3f} | "
              f"{k['index']:.3f} | {1000 * k['layer']:.1f} mm | {diff} |")


def verify(dirs):
    print(f"<!-- scripts/report.py verify {' '.join(dirs)} -->")
    print("| case | grids | L1 errors | observed orders | wall |")
    print("| --- | --- | --- | --- | --- |")
    for v in dirs:
        rows = read_csv(os.path.join(v, "convergence.csv"))
        name = os.path.basename(os.path.normpath(v)).replace("verify-", "")
        grids = ", ".join(f"{r['nx']}x{r['ny']}" for r in rows)
        errs = ", ".join(f"{float(r['error_l1']):.2e}" for r in rows if r["error_l1"] not in ("", "nan"))
        orders = ", ".join(f"{float(r['order']):.2f}" for r in rows[1:] if r["order"] not in ("", "nan"))
        wall = sum(float(r["wall_s"]) for r in rows)
        print(f"| `{name}` | {grids} | {errs} | {orders or '-'} | {wall:.1f} s |")


def run_law(out):
    """The segregation law and its coefficient of a run, from its run.toml."""
    section, keys = "", {}
    for line in open(os.path.join(out, "run.toml")):
        line = line.split("#")[0].strip()
        if line.startswith("["):
            section = line.strip("[]")
        elif "=" in line and section == "segregation":
            k, v = (x.strip() for x in line.split("=", 1))
            keys[k] = v.strip('"')
    law = keys.get("law", "temperature")
    coef = keys["shear_rate_coefficient"] if law == "shear_rate" else keys["S0"]
    return law, float(coef), keys.get("remixing", "false") == "true"


def tradeoff(args):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    png, outs = args[0], args[1:]
    rows = []
    for o in outs:
        d = last_snapshot(o)
        k = pt.drum_checks(d, pt.drum_radius(o))
        rows.append(run_law(o) + (k, len(d["x"])))
    rows.sort(key=lambda r: (r[0], r[1]))
    print(f"<!-- scripts/report.py tradeoff {png} {' '.join(outs)} -->")
    print("| law | coefficient | remixing | grid | core c | ring max c | wall c | index |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for law, coef, remix, k, n in rows:
        unit = "m (S)" if law == "shear_rate" else "s^2/m (S0)"
        print(f"| {law} | {coef:g} {unit} | {'yes' if remix else 'no'} | {n}x{n} | {k['core']:.3f} | "
              f"{k['ring']:.3f} | {k['wall']:.3f} | {k['index']:.3f} |")
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    for law, marker in (("temperature", "o"), ("shear_rate", "s")):
        pts = [(k["ring"], k["core"], coef) for lw, coef, _, k, _ in rows if lw == law]
        if not pts:
            continue
        ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=marker, label=law)
        for ring, core, coef in pts:
            ax.annotate(f"{coef:g}", (ring, core), textcoords="offset points", xytext=(4, -10), fontsize=7)
    ax.axhspan(0.47, 0.53, color="0.85", label="unchanged core 0.5 +- 0.03")
    ax.axvline(0.8, color="0.5", ls="--", lw=0.8, label="ring 0.8")
    ax.set_xlabel("ring: max c in 0.4..0.8 R")
    ax.set_ylabel("core: mean c inside 0.3 R")
    ax.set_title(f"the paper's drum at t = {rows[0][3]['time']:.0f} s, by segregation law")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    print(f"wrote {png}")


def main():
    commands = {"claims": claims, "drum": drum, "verify": verify, "tradeoff": tradeoff}
    if len(sys.argv) < 3 or sys.argv[1] not in commands:
        sys.exit(__doc__)
    folders = sys.argv[3:] if sys.argv[1] == "tradeoff" else sys.argv[2:]
    for p in folders:
        if not os.path.isdir(p):
            sys.exit(f"report: {p} is not a folder")
    commands[sys.argv[1]](sys.argv[2:])


if __name__ == "__main__":
    main()
