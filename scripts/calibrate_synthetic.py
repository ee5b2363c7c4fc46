#!/usr/bin/python3
"""The calibration driver's end-to-end check with granflow itself: run the drum with a known
S0 and grain scale, take its own diagnostics as the targets, fit both back from another start with
scripts/calibrate.py, and fail (exit 1) unless each is recovered within 5%.

Usage: /usr/bin/python3 scripts/calibrate_synthetic.py [--granflow build/granflow] [--out DIR]
                                                       [--grid 32] [--t-end 6] [--jobs 2]
                                                       [--start S0 GRAIN_SCALE]
Targets: the window means (from t_end / 2 on, snapshots every 0.25 s) of the dynamic slope, u_s and
delta_rel, and the segregation index at t_end / 2 and t_end, each with its run-to-run scatter as the
tolerance. Measured on 32x32 to 6 s (the defaults; 1 thread a run, two at a time, 2026-12-20): from
the start 0.2 / 1.0, S0 0.09925 and grain scale 0.8077 (-0.75%, +0.96%) after 21 runs; from 0.05 / 1.25,
0.09892 and 0.8074 (-1.08%, +0.93%) after 23 runs, about 10 minutes each. Both found the same
basin (misfit 3.5, 3.0); a second one at S0 +11%, grain scale -10% scores 9.0: on 32x32 the flow's
diagnostics jump between branches (the slope by 0.3 deg, the layer by 0.5 mm for 2.5% of grain
scale), which the response surface's standard errors (4-5%) report. Nelder-Mead with the former
tolerances (1.4-4x the scatter) stopped at S0 -19%, grain scale +20%. A stopped check started again
reuses its finished runs.
"""
import argparse
import os
import sys
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import calibrate  # noqa: E402

TRUTH = {"S0": 0.1, "grain_scale": 0.8}
START = {"S0": 0.2, "grain_scale": 1.0}
BOUNDS = {"S0": (0.03, 0.5), "grain_scale": (0.5, 1.5)}
# Each target's tolerance is its run-to-run scatter on 32x32 to 6 s: the rms residual of a quadratic
# fit in (ln S0, ln s) through 42 runs of an earlier fit (2026-12-20), so the misfit weighs each
# target by how well a run can reproduce it (generalised least squares).
TOLERANCE = {"dynamic_slope": 0.05, "u_s": 7e-4, "delta_rel": 1e-4, "segregation_index@half": 1.3e-3,
             "segregation_index@end": 2.3e-3}


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--granflow", default=os.path.join(calibrate.ROOT, "build", "granflow"))
    ap.add_argument("--out", default=os.path.join("out", "calibration", "synthetic"))
    ap.add_argument("--grid", type=int, default=32)
    ap.add_argument("--t-end", type=float, default=6.0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--start", type=float, nargs=2, metavar=("S0", "GRAIN_SCALE"),
                    default=(START["S0"], START["grain_scale"]), help="where the fit starts")
    a = ap.parse_args(argv)
    start = {"S0": a.start[0], "grain_scale": a.start[1]}
    os.makedirs(a.out, exist_ok=True)
    half = a.t_end / 2
    targets = [f'[[target]]\nquantity = "{q}"\nwindow = [{half}, {a.t_end}]\n' for q in ("dynamic_slope", "u_s", "delta_rel")]
    targets += [f'[[target]]\nquantity = "segregation_index"\ntime = {t}\n' for t in (half, a.t_end)]
    head = ('[calibration]\ncase = "%s"\nset = ["flow.pressure=implicit",'
            ' "output.interval=0.25", "output.checkpoint_interval=0"]\ncoarse = ["grid.nx=%d", "grid.ny=%d", "time.t_end=%g"]\n'
            'jobs = %d\nmax_runs = 60\nxtol = 0.01\n' % (os.path.join(calibrate.ROOT, "cases", "tumbler.toml"),
                                                          a.grid, a.grid, a.t_end, a.jobs))
    params = "".join(f'[[parameter]]\nname = "{n}"\nlower = {lo}\nupper = {hi}\nstart = {start[n]}\n'
                     for n, (lo, hi) in BOUNDS.items())
    # 1. The truth run: the targets' values are its diagnostics.
    os.makedirs(os.path.join(a.out, "specs"), exist_ok=True)
    probe = os.path.join(a.out, "specs", "truth.toml")
    with open(probe, "w") as f:
        f.write(head + params + "".join(t + "value = 0\ntolerance = 1\n" for t in targets))
    spec = calibrate.load_spec(probe)
    runner = calibrate.Runner(spec, os.path.abspath(a.granflow), a.out)
    truth = runner.run("coarse", TRUTH)
    if truth["exit"] != 0:
        print(f"calibrate_synthetic: the truth run failed: {truth['dir']}", file=sys.stderr)
        return 1
    # 2. Fit S0 and the grain scale back to them from START.
    fit_spec = os.path.join(a.out, "specs", "fit.toml")
    with open(fit_spec, "w") as f:
        f.write(head + params)
        for t, target in zip(targets, spec["targets"]):
            lab = calibrate.target_label(target)
            key = target["quantity"] + ("" if "time" not in target else "@end" if target["time"] == a.t_end else "@half")
            f.write(t + f"value = {truth['diagnostics'][lab]!r}\ntolerance = {TOLERANCE[key]}\n"
                    f'source = "granflow at S0 = {TRUTH["S0"]}, grain_scale = {TRUTH["grain_scale"]}"\n')
    rc = calibrate.main([fit_spec, "--granflow", a.granflow, "--out", a.out, "--jobs", str(a.jobs)])
    if rc != 0:
        return rc
    with open(os.path.join(a.out, "fit.toml"), "rb") as f:  # the fitted case the driver wrote
        case = tomllib.load(f)
    got = {"S0": case["segregation"]["S0"], "grain_scale": case["material"]["eta0"] / runner.base["material"]["eta0"]}
    ok = True
    for n, v in TRUTH.items():
        err = got[n] / v - 1
        print(f"{n}: truth {v}, fitted {got[n]:.5g} ({100 * err:+.2f}%)")
        ok &= abs(err) <= 0.05
    print("recovered within 5%" if ok else "NOT recovered within 5%")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
