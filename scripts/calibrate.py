#!/usr/bin/python3
"""Calibration driver: fits model coefficients of a granflow case to measured targets.

Usage: /usr/bin/python3 scripts/calibrate.py SPEC.toml [--granflow PATH] [--out DIR] [--jobs N]
                                             [--sensitivity-only]
SPEC.toml (example: cases/calibration/glass-beads.toml):
  [calibration]  case (the base case file), set (overrides for every run), coarse and fine (overrides
                 of each stage: grid, end time), fine_fit (false: the fine grid only confirms the coarse
                 fit), jobs (parallel runs, 1 thread each), max_runs, xtol, method, radius, output (default
                 out/calibration/<spec name>), fitted_case (default OUTPUT/<name>.toml), name.
                 Relative paths in the spec are to the spec's folder. hold_segregation_law = true:
                 S0 moves as 1/grain_scale (when S0 is not fitted), so the segregation speed
                 q = S0 |g| l gamma_dot stays the same function of the shear rate (a law S0 was set from).
                 grid_correction = true: the start runs on both grids first, and the coarse fit aims at
                 value + (coarse - fine) of the start (an additive correction of the coarse grid's
                 error, as in multi-fidelity fitting); the fine run then confirms.
  [[parameter]]  name, lower, upper, start (see PARAMETERS)
  [[target]]     quantity, value, tolerance, weight, and optionally time (s) or window = [t0, t1], source
Quantities are the tumbler's flow diagnostics (scripts/drum_flow.py): without a time, a row of
flow_summary.csv (dynamic_slope, delta_rel, u_s, ratio, ...) of the run's last snapshot, or the last
row of a time_series.csv column; with time (interpolated) or window (mean over the snapshots in it), a
column of time_series.csv (core_c, ring_c, ring_radius, wall_c, segregation_index, u_s, delta_rel,
ratio).

Method. Each parameter is mapped to [0, 1] on a log scale between its bounds; the misfit is
sum w ((d - value) / tolerance)^2. method = "surrogate" (the default): a trust-region response surface
(calibration/search.py) - a central composite design of half-width `radius` (default 0.15) around the
start, then rounds of a quadratic least-squares model of each target fitted to the nearest runs, its
minimum inside the trust region run together with one point that keeps the design well spread; it
averages the run-to-run scatter of a drum's diagnostics, and gives standard errors of the fitted
parameters (one tolerance taken as one standard deviation). method = "nelder-mead": scipy's bounded
Nelder-Mead (derivative free), which stops at the first run whose scatter happens to lie low. Every
run is a separate granflow process (OMP_NUM_THREADS=1) in OUT/runs/<stage>-<hash of its --set
list>, with its result in result.json: a stopped calibration started again reuses every finished run
(a run without result.json is started anew; a granflow stopped by a signal, exit >= 128, stops the
calibration with exit 130 and leaves its run unfinished). Designs, rounds, simplices and the sensitivity runs go in parallel
(jobs at a time). A failed run (non-zero exit) scores 1e6 and is listed.
Writes OUT/runs.csv (every run: stage, parameters, diagnostics, misfit, status), OUT/fit.csv (each
target against the coarse and fine result), OUT/parameters.csv (bounds, start, fitted value, standard
error), OUT/sensitivity.csv (each diagnostic's change per unit
relative change of each parameter, central differences of +-10% at the coarse optimum) and the fitted
case (fitted_case, default OUT/<name>.toml): the base case with the common and the fine stage's
overrides and the fitted values, its header giving the targets, the fitted numbers, each run and the
residuals. Exit 2 on a bad spec, naming the key.
"""
import argparse
import os
import sys

from calibration.outputs import write_outputs
from calibration.runner import Runner, Stopped  # noqa: F401 (scripts/calibrate_synthetic.py)
from calibration.search import Space, nelder_mead, sensitivity, surrogate
from calibration.spec import ROOT, SpecError, fmt, load_spec, target_label  # noqa: F401


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("spec")
    ap.add_argument("--granflow", default=os.path.join(ROOT, "build", "granflow"))
    ap.add_argument("--out", help="output folder (default: calibration.output)")
    ap.add_argument("--jobs", type=int, help="parallel runs (default: calibration.jobs)")
    ap.add_argument("--sensitivity-only", action="store_true", help="the sensitivity table at the start values")
    a = ap.parse_args(argv)
    try:
        spec = load_spec(a.spec)
        if a.jobs is not None:
            if a.jobs < 1:
                raise SpecError("--jobs must be >= 1")
            spec["jobs"] = a.jobs
        if not os.access(a.granflow, os.X_OK):
            raise SpecError(f"--granflow: {a.granflow} is not an executable (build granflow first)")
        out = a.out or spec["output"]
        spec["fitted_case"] = spec["fitted_case"] or os.path.join(out, spec["name"] + ".toml")
        os.makedirs(out, exist_ok=True)
        runner = Runner(spec, os.path.abspath(a.granflow), out)
    except SpecError as e:
        print(f"calibrate: error: {e}", file=sys.stderr)
        return 2
    try:
        return calibrate(a, spec, runner, out)
    except (Stopped, KeyboardInterrupt) as e:
        print(f"calibrate: stopped: {e or 'interrupted'}; start it again to resume", file=sys.stderr)
        return 130


def calibrate(a, spec, runner, out):
    space = Space(spec["parameters"])
    start = {p["name"]: p["start"] for p in spec["parameters"]}
    if a.sensitivity_only:
        coarse, fine = runner.run("coarse", start), None
    else:
        if spec["grid_correction"]:
            # The start on both grids: the coarse grid's error at the start shifts its targets.
            c0, f0 = runner.run_many(None, [start, start], stages=["coarse", "fine"])
            if c0["exit"] or f0["exit"]:
                print("calibrate: error: a start run failed: see " + (c0 if c0["exit"] else f0)["dir"], file=sys.stderr)
                return 1
            runner.shift = {k: c0["diagnostics"][k] - f0["diagnostics"][k] for k in c0["diagnostics"]}
            print("grid correction (coarse - fine at the start): "
                  + ", ".join(f"{k} {fmt(v)}" for k, v in runner.shift.items()))
        search = surrogate if spec["method"] == "surrogate" else nelder_mead
        coarse, res = search(runner, space, "coarse", start, spec["radius"], spec["max_runs"], spec["xtol"])
        print(f"coarse fit: {res.message.strip()} after {res.nfev} runs; misfit {fmt(coarse['misfit'])}")
        if res.uncertainty:
            spec["uncertainty"] = res.uncertainty
            print("standard errors (one tolerance = one standard deviation): "
                  + ", ".join(f"{k} {100 * v:.2g}%" for k, v in res.uncertainty.items()))
        if spec["fine"]:
            if spec["fine_fit"]:
                fine, _ = search(runner, space, "fine", coarse["values"], spec["radius"] / 3, spec["max_runs"],
                                 spec["xtol"])
            else:
                fine = runner.run("fine", coarse["values"])
        else:
            fine = None
    sens = sensitivity(runner, space, coarse["values"])
    final = write_outputs(spec, runner, out, coarse, fine, sens)
    print(f"{len(runner.records)} evaluations, {runner.started} granflow runs started (the rest reused)")
    print("fitted: " + ", ".join(f"{k} = {fmt(v)}" for k, v in final["values"].items()))
    for t in spec["targets"]:
        l = target_label(t)
        got = [fmt(r["diagnostics"][l]) if r is not None and r["exit"] == 0 else "-" for r in (coarse, fine)]
        print(f"  {l}: target {fmt(t['value'])} +- {fmt(t['tolerance'])}; coarse {got[0]}, fine {got[1]}")
    print(f"wrote {out}/runs.csv, fit.csv, parameters.csv, sensitivity.csv and {spec['fitted_case']}")
    if final["exit"] != 0:
        print("calibrate: error: the final run failed: see " + final["dir"] + "/granflow.log", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
