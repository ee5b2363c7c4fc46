"""The searches over the parameters: a trust-region response surface (default) and Nelder-Mead, both
on the unit cube of log-scaled parameters, and the sensitivity table."""
import math
import types

import numpy as np
from scipy.optimize import minimize

from .runner import residuals
from .spec import fmt, target_label


class Space:
    """Log map of each parameter's [lower, upper] onto [0, 1]."""

    def __init__(self, params):
        self.p = params

    def to_unit(self, values):
        return np.array([math.log(values[p["name"]] / p["lower"]) / math.log(p["upper"] / p["lower"])
                         for p in self.p])

    def from_unit(self, x):
        return {p["name"]: float(p["lower"] * (p["upper"] / p["lower"]) ** min(1.0, max(0.0, xi)))
                for p, xi in zip(self.p, x)}


def nelder_mead(runner, space, stage, start, step, max_runs, xtol):
    """Bounded Nelder-Mead on the unit cube from start (a dict), initial simplex edges `step`."""
    x0 = space.to_unit(start)
    n = len(x0)
    simplex = [x0.copy()]
    for i in range(n):
        x = x0.copy()
        x[i] = x[i] + step if x[i] + step <= 1 else x[i] - step
        simplex.append(x)
    runner.run_many(stage, [space.from_unit(x) for x in simplex])  # in parallel; then cached
    res = minimize(lambda x: runner.run(stage, space.from_unit(x))["misfit"], x0, method="Nelder-Mead",
                   bounds=[(0.0, 1.0)] * n,
                   options={"initial_simplex": np.array(simplex), "xatol": xtol, "fatol": 1e-3,
                            "maxfev": max_runs})
    best = min(runner.distinct(stage), key=lambda r: r["misfit"])
    return best, types.SimpleNamespace(message=res.message, nfev=res.nfev, uncertainty=None)


def quadratic_terms(X):
    """Columns 1, x_i, x_i x_j (i <= j) of the points X (m x n)."""
    n = X.shape[1]
    cols = [np.ones(len(X))] + [X[:, i] for i in range(n)]
    cols += [X[:, i] * X[:, j] for i in range(n) for j in range(i, n)]
    return np.stack(cols, axis=1)


def linear_terms(X):
    return np.concatenate([np.ones((len(X), 1)), X], axis=1)


def design(center, r):
    """Central composite design: the centre, 2n axial and 2^n corner points at distance r per axis."""
    n = len(center)
    pts = [center.copy()]
    for i in range(n):
        for s in (-1, 1):
            x = center.copy()
            x[i] += s * r
            pts.append(x)
    for k in range(2 ** n):
        pts.append(center + r * np.array([1 if k >> i & 1 else -1 for i in range(n)]))
    pts = [np.clip(x, 0, 1) for x in pts]
    return [x for i, x in enumerate(pts) if all(np.linalg.norm(x - y) > 1e-9 for y in pts[:i])]


class ResponseSurface:
    """Each target's scaled residual (d - value) / tolerance, least-squares fitted by a quadratic (a
    linear model while there are too few points) to the runs nearest a centre."""

    def __init__(self, X, R, w, center):
        n = X.shape[1]
        p = (n + 1) * (n + 2) // 2
        near = np.argsort(np.linalg.norm(X - center, axis=1))[:2 * p]
        self.terms = quadratic_terms if len(near) >= p + n else linear_terms
        self.coef = np.linalg.lstsq(self.terms(X[near]), R[near], rcond=None)[0]
        self.w = w

    def residuals(self, x):
        return (self.terms(np.atleast_2d(x)) @ self.coef)[0]

    def misfit(self, x):
        return float(np.sum(self.w * self.residuals(x) ** 2))

    def jacobian(self, x, h=1e-6):
        return np.stack([(self.residuals(x + h * e) - self.residuals(x - h * e)) / (2 * h)
                         for e in np.eye(len(x))], axis=1)

    def minimise(self, lo, hi, starts):
        best = None
        for x0 in starts:
            res = minimize(self.misfit, np.clip(x0, lo, hi), method="L-BFGS-B", bounds=list(zip(lo, hi)))
            if best is None or res.fun < best.fun:
                best = res
        return best.x, float(best.fun)


def surrogate(runner, space, stage, start, radius, max_runs, xtol):
    """Trust-region search on response surfaces. A central composite design of half-width `radius`
    around the start; then, each round, a quadratic model of every target's residual least-squares
    fitted to the runs nearest the best run so far, its misfit minimised within the trust region (a
    box of half-width r about the best run); that minimum runs together with a point half a radius
    from it along the direction the model knows least (it keeps the runs able to fit a quadratic).
    A round that finds a better run moves the region there (and doubles it when the step reached its
    edge); one that does not halves it. Regression over many runs steps through the diagnostics'
    run-to-run scatter, which a simplex of single runs mistakes for structure. Ends when the region
    is below xtol or after max_runs runs; the answer is the best run."""
    targets = runner.spec["targets"]
    shift = runner.shift if stage == "coarse" else {}
    w = np.array([t["weight"] for t in targets])
    n = len(space.p)

    def runs():
        return runner.distinct(stage)

    def model_around(ok, x):
        X = np.array([space.to_unit(rec["values"]) for rec in ok])
        R = np.array([residuals(targets, rec["diagnostics"], shift) for rec in ok])
        return ResponseSurface(X, R, w, x)

    r = radius
    runner.run_many(stage, [space.from_unit(x) for x in design(space.to_unit(start), r)])
    rounds, message, model = 0, f"max_runs ({max_runs}) reached", None
    while len(runs()) < max_runs:
        ok = [rec for rec in runs() if rec["exit"] == 0]
        if len(ok) < n + 1:
            message = "too few successful runs to fit a model"
            break
        best = min(ok, key=lambda rec: rec["misfit"])
        center = space.to_unit(best["values"])
        if r < xtol:
            message = f"the trust region shrank below xtol ({fmt(xtol)})"
            break
        model = model_around(ok, center)
        lo, hi = np.clip(center - r, 0, 1), np.clip(center + r, 0, 1)
        x_new, predicted = model.minimise(lo, hi, [center] + [center + 0.5 * r * e for e in np.eye(n)])
        step = float(np.max(np.abs(x_new - center)))
        # The direction the model constrains least: the smallest eigenvalue of J^T W J.
        J = model.jacobian(x_new)
        vecs = np.linalg.eigh(J.T @ (w[:, None] * J))[1]
        probe = np.clip(x_new + (-1) ** rounds * 0.5 * r * vecs[:, 0], 0, 1)
        got = runner.run_many(stage, [space.from_unit(x_new), space.from_unit(probe)])
        rounds += 1
        improved = min(g["misfit"] for g in got) < best["misfit"]
        print(f"  round {rounds}: best {fmt(best['misfit'])}; model minimum "
              + ", ".join(f"{k} {fmt(v)}" for k, v in space.from_unit(x_new).items())
              + f" (predicted {fmt(predicted)}, run {fmt(got[0]['misfit'])}, probe {fmt(got[1]['misfit'])});"
              f" radius {fmt(r)}", flush=True)
        r = (min(0.5, 2 * r) if step > 0.9 * r else r) if improved else 0.5 * r
    ok = [rec for rec in runs() if rec["exit"] == 0]
    best = min(runs(), key=lambda rec: rec["misfit"])
    sd = None
    if model is not None and best["exit"] == 0:
        # One tolerance of each target as one standard deviation: the fit's standard errors, relative.
        x = space.to_unit(best["values"])
        J = model_around(ok, x).jacobian(x)
        try:
            cov = np.linalg.inv(J.T @ (w[:, None] * J))
            sd = {p["name"]: float(math.sqrt(max(cov[i, i], 0.0)) * math.log(p["upper"] / p["lower"]))
                  for i, p in enumerate(space.p)}
        except np.linalg.LinAlgError:
            pass
    return best, types.SimpleNamespace(message=message, nfev=len(runs()), uncertainty=sd)


def sensitivity(runner, space, values, h=0.1):
    """d(diagnostic)/d(ln p) by central differences of +-h (relative), clipped to the bounds."""
    vecs, pairs = [], []
    for p in space.p:
        lo = dict(values, **{p["name"]: max(p["lower"], values[p["name"]] * (1 - h))})
        hi = dict(values, **{p["name"]: min(p["upper"], values[p["name"]] * (1 + h))})
        vecs += [lo, hi]
        pairs.append((p["name"], lo[p["name"]], hi[p["name"]]))
    res = runner.run_many("coarse", vecs)
    rows = []
    for k, (name, plo, phi) in enumerate(pairs):
        rl, rh = res[2 * k], res[2 * k + 1]
        for t in runner.spec["targets"]:
            lab = target_label(t)
            if rl["exit"] or rh["exit"]:
                rows.append([name, lab, "", "", "failed"])
                continue
            a, b = rl["diagnostics"][lab], rh["diagnostics"][lab]
            rows.append([name, lab, fmt(a), fmt(b), fmt((b - a) / math.log(phi / plo))])
    return rows
