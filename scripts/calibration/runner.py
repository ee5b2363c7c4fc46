"""Runs granflow once per parameter vector, each in its own cached folder, and reads its diagnostics."""
import concurrent.futures as cf
import csv
import hashlib
import json
import os
import shutil
import subprocess
import time
import tomllib

import numpy as np

from .spec import SpecError, fmt, target_label

FAILED_MISFIT = 1e6
SUMMARY_FILE, SERIES_FILE = "flow_summary.csv", "time_series.csv"


class Stopped(Exception):
    pass


def read_diagnostics(out_dir, targets):
    """The value of every target's quantity in a finished run's folder (KeyError if one is absent)."""
    summary = {}
    p = os.path.join(out_dir, SUMMARY_FILE)
    if os.path.isfile(p):
        with open(p) as f:
            summary = {r["quantity"]: float(r["value"]) for r in csv.DictReader(f)}
    series = {}
    p = os.path.join(out_dir, SERIES_FILE)
    if os.path.isfile(p):
        with open(p) as f:
            rows = list(csv.DictReader(f))
        series = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]} if rows else {}
    got = {}
    for t in targets:
        q = t["quantity"]
        if "time" in t or "window" in t or q not in summary:
            if q not in series:
                raise KeyError(f"quantity '{q}' is in neither {SUMMARY_FILE} nor {SERIES_FILE}")
            ts, v = series["time"], series[q]
            if "time" in t:
                tt = float(t["time"])
                if not ts[0] <= tt <= ts[-1]:
                    raise KeyError(f"{target_label(t)}: the run covers t = {ts[0]}..{ts[-1]} s")
                got[target_label(t)] = float(np.interp(tt, ts, v))
            elif "window" in t:
                sel = (ts >= float(t["window"][0])) & (ts <= float(t["window"][1]))
                if not sel.any():
                    raise KeyError(f"{target_label(t)}: no snapshot in the window")
                got[target_label(t)] = float(np.mean(v[sel]))
            else:
                got[target_label(t)] = float(v[-1])
        else:
            got[target_label(t)] = summary[q]
    return got


class Runner:
    """Runs granflow once per parameter set, caching each result in its own folder."""

    def __init__(self, spec, granflow, out):
        self.spec, self.granflow, self.out = spec, granflow, out
        self.records, self.started = [], 0
        self.shift = {}  # grid correction: coarse-stage targets are value + shift (coarse - fine at the start)
        self.base = self._base_values()

    def _base_values(self):
        """The base case's resolved material and segregation values (granflow writes them to run.toml)."""
        d = os.path.join(self.out, "runs", "base")
        if not os.path.isfile(os.path.join(d, "run.toml")):
            sets = dict(self.spec["set"], **self.spec["coarse"])
            sets.update({"time.max_steps": "1", "output.interval": "0"})
            self._granflow(sets, d)
        with open(os.path.join(d, "run.toml"), "rb") as f:
            return tomllib.load(f)

    def _granflow(self, sets, d):
        if os.path.isdir(d):
            shutil.rmtree(d)
        os.makedirs(d)
        cmd = [self.granflow, "run", self.spec["case"], "--out", d]
        for k, v in sets.items():
            cmd += ["--set", f"{k}={v}"]
        env = dict(os.environ, OMP_NUM_THREADS="1")
        t0 = time.time()
        with open(os.path.join(d, "granflow.log"), "w") as log:
            rc = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT, env=env)
        if rc != 0 and not os.path.isfile(os.path.join(d, "run.toml")):
            raise SpecError(f"granflow refused the case (exit {rc}): see {d}/granflow.log")
        return rc, time.time() - t0

    def sets_for(self, values):
        """--set overrides of a parameter vector {name: value}."""
        m = self.base["material"]
        s = values.get("grain_scale", 1.0)
        eta0 = m["eta0"] * s
        out = {}
        if "grain_scale" in values:
            out["material.eta0"] = eta0
            out["material.lambda0"] = m["lambda0"] * s
            out["material.eps0"] = m["eps0"] / s
        if "mu" in values:
            out["material.eps0"] = 1.5 * values["mu"] ** 2 / eta0
        if "lambda0" in values:
            out["material.lambda0"] = values["lambda0"]
        if "S0" in values:
            out["segregation.S0"] = values["S0"]
        elif "grain_scale" in values and self.spec["hold_segregation_law"]:
            # q = S0 |g| sqrt(T) = S0 |g| l gamma_dot: S0 / s keeps q(gamma_dot), the law the S0 was set from.
            out["segregation.S0"] = self.base["segregation"]["S0"] / s
        if "remixing_coefficient" in values:
            out["segregation.remixing_coefficient"] = values["remixing_coefficient"]
        return {k: fmt(float(v)) for k, v in out.items()}

    def run(self, stage, values):
        sets = dict(self.spec["set"], **self.spec[stage])
        sets.update(self.sets_for(values))
        key = hashlib.sha1(json.dumps(sorted(sets.items())).encode()).hexdigest()[:12]
        d = os.path.join(self.out, "runs", f"{stage}-{key}")
        res = os.path.join(d, "result.json")
        if os.path.isfile(res):
            with open(res) as f:
                r = json.load(f)
            r["reused"] = True
            if r["exit"] == 0 and any(target_label(t) not in r["diagnostics"] for t in self.spec["targets"]):
                try:  # a target added since: read it from the run's own files
                    r["diagnostics"] = read_diagnostics(d, self.spec["targets"])
                except KeyError as e:
                    r["exit"], r["error"] = -1, str(e)
        else:
            self.started += 1
            rc, wall = self._granflow(sets, d)
            if rc >= 128:  # stopped by a signal (Ctrl-C, a time limit): unfinished, not failed
                raise Stopped(f"granflow was stopped by a signal (exit {rc}) in {d}; start the calibration "
                              "again to resume (finished runs are reused)")
            r = {"stage": stage, "values": values, "sets": sets, "dir": d, "exit": rc, "wall_s": wall}
            if rc == 0:
                try:
                    r["diagnostics"] = read_diagnostics(d, self.spec["targets"])
                except KeyError as e:
                    r["exit"], r["error"] = -1, str(e)
            with open(res, "w") as f:
                json.dump(r, f, indent=1)
            r["reused"] = False
        r["misfit"] = (misfit(self.spec["targets"], r["diagnostics"], self.shift if stage == "coarse" else {})
                       if r["exit"] == 0 else FAILED_MISFIT)
        self.records.append(r)
        return r

    def distinct(self, stage=None):
        """Every run asked for (of one stage), once each, in the order first asked, as last scored (a
        coarse start run is scored again once the grid correction shifts the targets)."""
        done = {}
        for r in self.records:
            if stage is None or r["stage"] == stage:
                done[r["dir"]] = r
        return list(done.values())

    def run_many(self, stage, vectors, stages=None):
        n0 = len(self.records)
        with cf.ThreadPoolExecutor(max_workers=self.spec["jobs"]) as ex:
            got = list(ex.map(lambda sv: self.run(*sv), zip(stages or [stage] * len(vectors), vectors)))
        # Runs finish in any order: list them as asked, so a rerun writes the same files.
        order = {id(r): i for i, r in enumerate(got)}
        self.records[n0:] = sorted(self.records[n0:], key=lambda r: order.get(id(r), len(got)))
        return got


def residuals(targets, diag, shift=None):
    """Each target's (d - value - shift) / tolerance."""
    shift = shift or {}
    return np.array([(diag[target_label(t)] - t["value"] - shift.get(target_label(t), 0.0)) / t["tolerance"]
                     for t in targets])


def misfit(targets, diag, shift=None):
    return float(np.sum(np.array([t["weight"] for t in targets]) * residuals(targets, diag, shift) ** 2))

