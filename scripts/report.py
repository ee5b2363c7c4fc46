#!/usr/bin/python3
"""The docs' tables, regenerated from run outputs (Markdown on standard output).

Usage:
  /usr/bin/python3 scripts/report.py claims OUT [OUT ...]      README's table of the paper's claims
  /usr/bin/python3 scripts/report.py drum OUT [OUT ...] REF    docs/validation.md's error against run time
  /usr/bin/python3 scripts/report.py verify DIR [DIR ...]      docs/validation.md's convergence table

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


def main():
    if len(sys.argv) < 3 or sys.argv[1] not in ("claims", "drum", "verify"):
        sys.exit(__doc__)
    for p in sys.argv[2:]:
        if not os.path.isdir(p):
            sys.exit(f"report: {p} is not a folder")
    {"claims": claims, "drum": drum, "verify": verify}[sys.argv[1]](sys.argv[2:])


if __name__ == "__main__":
    main()
