#!/usr/bin/python3
"""Tests of scripts/calibrate.py against a stand-in solver whose diagnostics are known closed forms.

The stand-in takes granflow's command line (run CASE --out DIR --set k=v ...), writes run.toml with the
resolved material and segregation values, and flow_summary.csv / time_series.csv from:
  mu = sqrt(2 eta0 eps0 / 3), l = sqrt(3 eta0 / (2 eps0)) (MODEL.md 5.4),
  dynamic_slope = atan(mu) in degrees + 2, delta_rel = 6 l, u_s = 0.05 sqrt(l / l_ref),
  segregation_index(t) = 1 - exp(-S0 t l / (10 l_ref)),
and exits 3 (a numerical failure) when S0 > 4; FAKE_NOISE adds a run-to-run scatter fixed by the
parameters (and FAKE_SEED). It checks the driver's mechanics, which no granflow run could check
exactly: a two-parameter fit recovers known values, its standard errors are Gauss-Newton's of the
closed forms, with scattered diagnostics the response surface misses by less than a single run would,
a restarted calibration reuses every run, the sensitivity table matches the closed-form derivatives,
failed runs are scored and listed, the fitted case carries the fitted keys and its provenance, and
bad specs exit 2 naming the key. scripts/calibrate_synthetic.py does the same fit with granflow
itself (docs/drum.md).
Usage: /usr/bin/python3 scripts/test_calibrate.py
"""
import csv
import math
import os
import subprocess
import sys
import tempfile
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
CAL = os.path.join(HERE, "calibrate.py")
ETA0, EPS0, LAMBDA0, S0, DBAR = 8e-4, 371.0, 2e-3, 1.5, 1.5e-3
L_REF = math.sqrt(1.5 * ETA0 / EPS0)

FAKE = r'''#!/usr/bin/python3
import math, os, sys
args = sys.argv[1:]
out = args[args.index("--out") + 1]
sets = dict(a.split("=", 1) for i, a in enumerate(args) if i > 0 and args[i - 1] == "--set")
with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "calls"), "a") as f:
    f.write(out + "\n")
v = lambda k, d: float(sets.get(k, d))
eta0, eps0, lam = v("material.eta0", %(eta0)r), v("material.eps0", %(eps0)r), v("material.lambda0", %(lam)r)
s0, dbar, cd = v("segregation.S0", %(s0)r), v("segregation.grain_diameter", %(dbar)r), v("segregation.remixing_coefficient", 0.042)
os.makedirs(out, exist_ok=True)
with open(os.path.join(out, "run.toml"), "w") as f:
    f.write("[material]\neta0 = %%r\neps0 = %%r\nlambda0 = %%r\n[segregation]\nS0 = %%r\ngrain_diameter = %%r\nremixing_coefficient = %%r\n" %% (eta0, eps0, lam, s0, dbar, cd))
if sets.get("time.max_steps") == "1":
    sys.exit(0)
if s0 > 4.0:
    sys.exit(3)
if os.environ.get("FAKE_STOP"):  # as granflow does when stopped by SIGTERM
    sys.exit(143)
mu, l = math.sqrt(2 * eta0 * eps0 / 3), math.sqrt(1.5 * eta0 / eps0)
t_end = v("time.t_end", 30.0)
# FAKE_NOISE = a: a scatter from run to run, uniform in +-a x (2e-4, 1e-3, 0.01) on (delta_rel, u_s,
# index), fixed by the parameters (as a drum's diagnostics scatter with them).
import hashlib
h = hashlib.sha1((os.environ.get("FAKE_SEED", "") + repr(sorted(sets.items()))).encode()).digest()
noise = [float(os.environ.get("FAKE_NOISE", 0)) * (h[i] / 127.5 - 1) * s for i, s in enumerate((2e-4, 1e-3, 0.01))]
grid_error = 16.0 / v("grid.nx", 24) if os.environ.get("FAKE_GRID_ERROR") else 0.0  # like a coarse grid's
with open(os.path.join(out, "flow_summary.csv"), "w") as f:
    f.write("quantity,value,unit\n")
    f.write("dynamic_slope,%%.12g,deg\n" %% (math.degrees(math.atan(mu)) + 2 + 2 * grid_error))
    f.write("delta_rel,%%.12g,m\n" %% (6 * l + 2e-3 * grid_error + noise[0]))
    f.write("u_s,%%.12g,m/s\n" %% (0.05 * math.sqrt(l / %(lref)r) + noise[1]))
with open(os.path.join(out, "time_series.csv"), "w") as f:
    f.write("time,segregation_index,lambda0\n")
    for i in range(int(t_end) + 1):
        f.write("%%d,%%.12g,%%.12g\n" %% (i, 1 - math.exp(-s0 * i * l / (10 * %(lref)r)) + noise[2], lam))
''' % {"eta0": ETA0, "eps0": EPS0, "lam": LAMBDA0, "s0": S0, "dbar": DBAR, "lref": L_REF}

FAILURES = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        FAILURES.append(what)


def exact(S0_, s, t=10.0):
    eta0, eps0 = ETA0 * s, EPS0 / s
    mu, l = math.sqrt(2 * eta0 * eps0 / 3), math.sqrt(1.5 * eta0 / eps0)
    return {"dynamic_slope": math.degrees(math.atan(mu)) + 2, "delta_rel": 6 * l,
            "u_s": 0.05 * math.sqrt(l / L_REF), "segregation_index": 1 - math.exp(-S0_ * t * l / (10 * L_REF))}


def write_spec(d, name, body):
    p = os.path.join(d, name)
    with open(p, "w") as f:
        f.write('[calibration]\ncase = "case.toml"\nset = ["flow.pressure=implicit"]\n'
                'coarse = ["grid.nx=16", "time.t_end=10"]\nfine = ["grid.nx=32", "time.t_end=10"]\n'
                'jobs = 2\nmax_runs = 80\nxtol = 0.001\n' + body)
    return p


def calibrate(d, spec, *extra):
    r = subprocess.run([sys.executable, CAL, spec, "--granflow", os.path.join(d, "granflow"),
                        "--out", os.path.join(d, "out-" + os.path.basename(spec))] + list(extra),
                       capture_output=True, text=True)
    return r


def fit_case(d, name, body):
    """Calibrates the spec `body` as NAME.toml: the result, the fitted case (parsed) and the output folder."""
    r = calibrate(d, write_spec(d, name + ".toml", body))
    out = os.path.join(d, "out-" + name + ".toml")
    p = os.path.join(out, name + ".toml")
    case = {}
    if os.path.exists(p):
        with open(p, "rb") as f:
            case = tomllib.load(f)
    return r, case, out


def calls(d):
    p = os.path.join(d, "calls")
    return len(open(p).read().split()) if os.path.exists(p) else 0


def main():
    with tempfile.TemporaryDirectory() as d:
        with open(os.path.join(d, "granflow"), "w") as f:
            f.write(FAKE)
        os.chmod(os.path.join(d, "granflow"), 0o755)
        with open(os.path.join(d, "case.toml"), "w") as f:
            f.write('# base case\n[case]\nname = "tumbler"\nscene = "tumbler"\n\n[segregation]\nenabled = true\nS0 = 1.5\n')
        # 1. Recover a known S0 and grain scale from their own diagnostics.
        truth = exact(1.2, 0.7)
        body = "".join(f'[[target]]\nquantity = "{q}"\nvalue = {truth[q]!r}\ntolerance = {tol}\n'
                       for q, tol in (("delta_rel", 2e-4), ("u_s", 1e-3)))
        body += f'[[target]]\nquantity = "segregation_index"\ntime = 10\nvalue = {truth["segregation_index"]!r}\ntolerance = 0.01\nsource = "synthetic"\n'
        body += ('[[parameter]]\nname = "S0"\nlower = 0.3\nupper = 5.0\nstart = 2.0\n'
                 '[[parameter]]\nname = "grain_scale"\nlower = 0.4\nupper = 2.0\nstart = 1.0\n')
        spec = os.path.join(d, "fit.toml")
        r, case, out = fit_case(d, "fit", body)
        check(r.returncode == 0, f"the fit exits 0 (got {r.returncode}: {r.stderr.strip()[-300:]})")
        s_fit = case["material"]["eta0"] / ETA0
        S0_fit = case["segregation"]["S0"]
        check(abs(S0_fit / 1.2 - 1) < 0.01, f"S0 recovered within 1%: {S0_fit:.5g} (truth 1.2)")
        check(abs(s_fit / 0.7 - 1) < 0.01, f"grain scale recovered within 1%: {s_fit:.5g} (truth 0.7)")
        check(abs(case["material"]["eps0"] * s_fit / EPS0 - 1) < 1e-4 and
              abs(case["material"]["lambda0"] / (LAMBDA0 * s_fit) - 1) < 1e-4 and
              "grain_diameter" not in case["segregation"],
              "grain scale moves eps0 with 1/s and lambda0 with s, not the beads' measured diameter")
        check(case["flow"]["pressure"] == "implicit" and case["case"]["scene"] == "tumbler" and
              case["grid"]["nx"] == 32 and "# base case" not in open(os.path.join(out, "fit.toml")).read(),
              "the fitted case: the base case without its header, the common and the fine stage's overrides")
        text = open(os.path.join(out, "fit.toml")).read()
        check("delta_rel =" in text and "[synthetic]" in text and "Every run" in text and " fine " in text,
              "the fitted case's header lists the targets with sources, the stages and every run")
        with open(os.path.join(out, "runs.csv")) as f:
            runs = list(csv.DictReader(f))
        check(len(runs) == calls(d) - 1 and {r["stage"] for r in runs} == {"coarse", "fine"},
              f"runs.csv lists every granflow run once ({len(runs)} runs + the base probe)")
        # 1b. The standard errors: Gauss-Newton's sqrt(diag((J^T J)^-1)) of the closed forms at the truth,
        # residuals scaled by the tolerances (d/d ln s and d/d ln S0 of delta_rel, u_s, index@10s).
        x = 1.2 * 10 * 0.7 / 10  # the index's exponent
        J = [[0.0, 6 * L_REF * 0.7 / 2e-4], [0.0, 0.025 * math.sqrt(0.7) / 1e-3],
             [math.exp(-x) * x / 0.01, math.exp(-x) * x / 0.01]]
        a = sum(r[0] ** 2 for r in J); b = sum(r[0] * r[1] for r in J); c = sum(r[1] ** 2 for r in J)
        det = a * c - b * b
        with open(os.path.join(out, "parameters.csv")) as f:
            sd = {r["parameter"]: float(r["standard_error_relative"]) for r in csv.DictReader(f)}
        check(abs(sd["S0"] / math.sqrt(c / det) - 1) < 0.03 and abs(sd["grain_scale"] / math.sqrt(a / det) - 1) < 0.03,
              f"standard errors S0 {sd['S0']:.4g}, grain scale {sd['grain_scale']:.4g} "
              f"(Gauss-Newton of the closed forms: {math.sqrt(c / det):.4g}, {math.sqrt(a / det):.4g})")
        # 1c. Diagnostics that scatter from run to run (standard deviation half their tolerance, four
        # draws of the scatter): single runs would miss by half the standard errors; the response surface
        # must do at least as well, in rms over the draws.
        os.environ["FAKE_NOISE"] = str(0.5 * math.sqrt(3))  # uniform in +-a: standard deviation a / sqrt(3)
        err = {"surrogate": [], "nelder-mead": []}
        for seed in range(4):
            os.environ["FAKE_SEED"] = str(seed)
            for method in err:
                r, case, _ = fit_case(d, f"noisy-{method}-{seed}", f'method = "{method}"\n' + body)
                err[method].append((case["segregation"]["S0"] / 1.2 - 1, case["material"]["eta0"] / ETA0 / 0.7 - 1))
        del os.environ["FAKE_NOISE"], os.environ["FAKE_SEED"]
        rms = {m: [math.sqrt(sum(e[k] ** 2 for e in v) / len(v)) for k in (0, 1)] for m, v in err.items()}
        e = rms["surrogate"]
        check(e[0] < 0.5 * sd["S0"] and e[1] < 0.5 * sd["grain_scale"],
              f"with scattered diagnostics the response surface misses S0 by {100 * e[0]:.2f}%, the grain scale "
              f"by {100 * e[1]:.2f}% (rms of 4; half the standard errors: {50 * sd['S0']:.2g}%, "
              f"{50 * sd['grain_scale']:.2g}%; Nelder-Mead: {100 * rms['nelder-mead'][0]:.2f}%, "
              f"{100 * rms['nelder-mead'][1]:.2f}%)")
        # 2. A calibration started again reuses every finished run.
        n = calls(d)
        r2 = calibrate(d, spec)
        check(r2.returncode == 0 and calls(d) == n and "0 granflow runs started" in r2.stdout,
              f"a restarted calibration starts no run ({calls(d) - n} started)")
        os.remove(os.path.join(out, "runs", runs[-1]["dir"].split("/")[-1], "result.json"))
        os.environ["FAKE_STOP"] = "1"
        r3 = calibrate(d, spec)
        del os.environ["FAKE_STOP"]
        check(r3.returncode == 130 and "resume" in r3.stderr and
              not os.path.exists(os.path.join(out, "runs", runs[-1]["dir"].split("/")[-1], "result.json")),
              f"a granflow run stopped by a signal stops the calibration (exit {r3.returncode}), recorded as unfinished")
        r3 = calibrate(d, spec)
        check(r3.returncode == 0 and calls(d) == n + 2,
              "a run without its result.json (stopped mid-run) is run again, alone")
        # 3. Sensitivity: central differences of +-10% in ln p against the closed forms.
        with open(os.path.join(out, "sensitivity.csv")) as f:
            sens = {(r["parameter"], r["quantity"]): float(r["per_unit_ln_parameter"]) for r in csv.DictReader(f)}
        e = exact(S0_fit, s_fit)
        d_delta = e["delta_rel"]  # delta_rel ~ s: d delta / d ln s = delta
        check(abs(sens[("grain_scale", "delta_rel")] / d_delta - 1) < 0.01,
              f"d delta_rel / d ln s = {sens[('grain_scale', 'delta_rel')]:.5g} (exact {d_delta:.5g})")
        check(abs(sens[("S0", "delta_rel")]) < 1e-12 and abs(sens[("S0", "u_s")]) < 1e-12,
              "S0 moves neither the layer nor the surface speed")
        x = -math.log(1 - e["segregation_index"])
        check(abs(sens[("S0", "segregation_index@10s")] / (x * (1 - e["segregation_index"])) - 1) < 0.01,
              "d index / d ln S0 matches the closed form")
        # 3b. hold_segregation_law: S0 / s with the grain scale.
        sys.path.insert(0, HERE)
        import calibrate as cal
        spec_h = cal.load_spec(write_spec(d, "hold.toml", "hold_segregation_law = true\n" + body.split("[[target]]", 1)[0]
                                          + "[[target]]\nquantity = \"u_s\"\nvalue = 0.05\ntolerance = 0.01\n"
                                          + '[[parameter]]\nname = "grain_scale"\nlower = 0.4\nupper = 2.0\n'))
        runner = cal.Runner(spec_h, os.path.join(d, "granflow"), os.path.join(d, "out-hold"))
        sets = runner.sets_for({"grain_scale": 0.5})
        check(abs(float(sets["segregation.S0"]) - 2 * S0) < 1e-9 and abs(float(sets["material.eps0"]) - 2 * EPS0) < 1e-9,
              f"hold_segregation_law: S0 {sets['segregation.S0']} at grain scale 0.5 (base {S0})")
        # 3c. grid_correction: a grid error that a coarse fit would take for the parameters' effect.
        os.environ["FAKE_GRID_ERROR"] = "1"
        truth = exact(1.0, 0.8)  # + the fine grid's (nx = 32) error below
        gc = ('[[target]]\nquantity = "dynamic_slope"\nvalue = %r\ntolerance = 0.1\n'
              '[[target]]\nquantity = "delta_rel"\nvalue = %r\ntolerance = 1e-4\n'
              '[[parameter]]\nname = "grain_scale"\nlower = 0.4\nupper = 2.0\nstart = 1.0\n'
              '[[parameter]]\nname = "mu"\nlower = 0.2\nupper = 1.0\nstart = 0.445\n'
              % (truth["dynamic_slope"] + 1.0, truth["delta_rel"] + 1e-3))
        got = {}
        for corr in ("true", "false"):
            r, case, _ = fit_case(d, f"grid-{corr}", f"grid_correction = {corr}\n" + gc)
            got[corr] = case["material"]["eta0"] / ETA0
        del os.environ["FAKE_GRID_ERROR"]
        check(r.returncode == 0 and abs(got["true"] / 0.8 - 1) < 0.01 and abs(got["false"] / 0.8 - 1) > 0.1,
              f"grid_correction recovers the fine grid's grain scale 0.8: {got['true']:.4g} (uncorrected {got['false']:.4g})")
        # 4. mu through eps0 at fixed eta0; lambda0 alone; failed runs are scored, listed and avoided.
        body = (f'[[target]]\nquantity = "dynamic_slope"\nvalue = {math.degrees(math.atan(0.5)) + 2!r}\ntolerance = 0.05\n'
                f'[[target]]\nquantity = "lambda0"\nwindow = [5, 10]\nvalue = 3e-3\ntolerance = 1e-5\n'
                f'[[target]]\nquantity = "segregation_index"\ntime = 5\nvalue = 0.5\ntolerance = 0.5\nweight = 0\n'
                '[[parameter]]\nname = "mu"\nlower = 0.2\nupper = 1.0\nstart = 0.3\n'
                '[[parameter]]\nname = "lambda0"\nlower = 1e-3\nupper = 1e-2\nstart = 1.5e-3\n'
                '[[parameter]]\nname = "S0"\nlower = 1.0\nupper = 5.0\nstart = 4.9\n')
        r, case, out = fit_case(d, "mu", body)
        check(r.returncode == 0, f"the mu / lambda0 fit exits 0 ({r.stderr.strip()[-300:]})")
        m = case["material"]
        check("eta0" not in m and abs(math.sqrt(2 * ETA0 * m["eps0"] / 3) / 0.5 - 1) < 0.01,
              f"mu fitted through eps0 at fixed eta0 (mu {math.sqrt(2 * ETA0 * m['eps0'] / 3):.4g}, truth 0.5)")
        check(abs(m["lambda0"] / 3e-3 - 1) < 0.01, f"lambda0 alone: {m['lambda0']:.4g} (truth 3e-3)")
        with open(os.path.join(out, "runs.csv")) as f:
            runs = list(csv.DictReader(f))
        failed = [r for r in runs if r["exit"] != "0"]
        check(failed and all(float(r["misfit"]) == 1e6 for r in failed) and case["segregation"]["S0"] <= 4.0,
              f"runs that fail are scored 1e6 and listed ({len(failed)}), the fit ends where runs succeed")
        # 5. Bad specs: exit 2 naming the key, before any run.
        n = calls(d)
        for body, key in (('[[parameter]]\nname = "friction"\nlower = 1\nupper = 2\n', "parameter[0].name"),
                          ('[[parameter]]\nname = "S0"\nlower = 2\nupper = 1\n'
                           '[[target]]\nquantity = "u_s"\nvalue = 1\ntolerance = 1\n', "parameter[0] (S0)"),
                          ('[[parameter]]\nname = "S0"\nlower = 1\nupper = 2\n'
                           '[[target]]\nquantity = "u_s"\nvalue = 1\n', "target[0] (u_s)"),
                          ('[[parameter]]\nname = "remixing_coefficient"\nlower = 0.01\nupper = 0.1\n'
                           '[[target]]\nquantity = "u_s"\nvalue = 1\ntolerance = 1\n', "segregation.remixing=true")):
            spec = write_spec(d, "bad.toml", body)
            r = calibrate(d, spec)
            check(r.returncode == 2 and key in r.stderr, f"bad spec exits 2 naming {key}: {r.stderr.strip()}")
        check(calls(d) == n, "no run was started for a bad spec")
    print("all passed" if not FAILURES else f"{len(FAILURES)} FAILED")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
