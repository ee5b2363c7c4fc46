"""The calibration spec (TOML): its parameters, targets and stages, checked before any run."""
import math
import os
import tomllib

METHODS = ("surrogate", "nelder-mead")
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# name -> what it moves. grain_scale s: eta0 and lambda0 scale with the grain size d, eps0 with 1/d, so
# mu = sqrt(2 eta0 eps0 / 3) stays and l = sqrt(3 eta0 / (2 eps0)) ~ d. The remixing law's grain
# diameter (segregation.grain_diameter) is the beads' measured size: it stays.
# mu: eps0 = 3 mu^2 / (2 eta0) at the (scaled) eta0. lambda0 alone. S0. remixing_coefficient C_D.
PARAMETERS = {
    "grain_scale": "material.eta0, lambda0 x s; eps0 / s (mu unchanged)",
    "mu": "material.eps0 = 3 mu^2 / (2 eta0), eta0 fixed",
    "lambda0": "material.lambda0",
    "S0": "segregation.S0",
    "remixing_coefficient": "segregation.remixing_coefficient (needs segregation.remixing = true)",
}


class SpecError(Exception):
    pass


def fmt(v):
    return "%.6g" % v if isinstance(v, float) else str(v)


def parse_sets(items, where):
    out = {}
    for s in items:
        if not isinstance(s, str) or "=" not in s or "." not in s.split("=", 1)[0]:
            raise SpecError(f"{where}: '{s}' is not section.key=value")
        k, v = s.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def load_spec(path):
    try:
        with open(path, "rb") as f:
            spec = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise SpecError(f"{path}: {e}")
    cal = spec.get("calibration")
    if not isinstance(cal, dict):
        raise SpecError(f"{path}: no [calibration] table")
    base = os.path.dirname(os.path.abspath(path))
    case = cal.get("case")
    if not isinstance(case, str):
        raise SpecError("calibration.case: missing (the base case file)")
    case = os.path.join(base, case)  # relative paths: to the spec's folder
    if not os.path.isfile(case):
        raise SpecError(f"calibration.case: no file {case}")
    c = {"path": os.path.abspath(path), "case": case, "name": cal.get("name", os.path.splitext(os.path.basename(path))[0]),
         "set": parse_sets(cal.get("set", []), "calibration.set"),
         "coarse": parse_sets(cal.get("coarse", []), "calibration.coarse"),
         "fine": parse_sets(cal.get("fine", []), "calibration.fine"),
         "fine_fit": bool(cal.get("fine_fit", False)),
         "hold_segregation_law": bool(cal.get("hold_segregation_law", False)),
         "grid_correction": bool(cal.get("grid_correction", False)), "jobs": int(cal.get("jobs", 2)),
         "max_runs": int(cal.get("max_runs", 40)), "xtol": float(cal.get("xtol", 0.01)),
         "method": cal.get("method", "surrogate"), "radius": float(cal.get("radius", 0.15)),
         "output": (os.path.join(base, cal["output"]) if "output" in cal
                    else os.path.join("out", "calibration", os.path.splitext(os.path.basename(path))[0]))}
    c["fitted_case"] = cal.get("fitted_case")
    if c["fitted_case"] is not None and not os.path.isabs(c["fitted_case"]):
        c["fitted_case"] = os.path.join(base, c["fitted_case"])
    if c["grid_correction"] and not c["fine"]:
        raise SpecError("calibration.grid_correction: needs a fine stage (calibration.fine)")
    if c["jobs"] < 1 or c["max_runs"] < 1 or not 0 < c["xtol"] < 1:
        raise SpecError("calibration.jobs and max_runs must be >= 1 and xtol in (0, 1)")
    if c["method"] not in METHODS:
        raise SpecError(f"calibration.method: '{c['method']}' is none of {', '.join(METHODS)}")
    if not c["xtol"] < c["radius"] <= 0.5:
        raise SpecError("calibration.radius: must be in (xtol, 0.5] (a fraction of each parameter's log range)")
    params = spec.get("parameter", [])
    if not params:
        raise SpecError("parameter: none given ([[parameter]] with name, lower, upper, start)")
    seen = set()
    for i, p in enumerate(params):
        w = f"parameter[{i}]"
        if p.get("name") not in PARAMETERS:
            raise SpecError(f"{w}.name: '{p.get('name')}' is none of {', '.join(PARAMETERS)}")
        if p["name"] in seen:
            raise SpecError(f"{w}.name: '{p['name']}' given twice")
        seen.add(p["name"])
        try:
            lo, hi = float(p["lower"]), float(p["upper"])
            st = float(p.get("start", math.sqrt(lo * hi)))
        except (KeyError, TypeError, ValueError) as e:
            raise SpecError(f"{w} ({p['name']}): lower and upper must be numbers ({e})")
        if not 0 < lo < hi or not lo <= st <= hi:
            raise SpecError(f"{w} ({p['name']}): need 0 < lower < upper and lower <= start <= upper")
        p.update(lower=lo, upper=hi, start=st)
    if "remixing_coefficient" in seen and c["set"].get("segregation.remixing") != "true":
        raise SpecError("parameter remixing_coefficient: calibration.set must contain segregation.remixing=true")
    targets = spec.get("target", [])
    if not targets:
        raise SpecError("target: none given ([[target]] with quantity, value, tolerance)")
    for i, t in enumerate(targets):
        w = f"target[{i}]"
        if not isinstance(t.get("quantity"), str):
            raise SpecError(f"{w}.quantity: missing")
        try:
            t["value"], t["tolerance"] = float(t["value"]), float(t["tolerance"])
            t["weight"] = float(t.get("weight", 1.0))
        except (KeyError, TypeError, ValueError) as e:
            raise SpecError(f"{w} ({t['quantity']}): value and tolerance must be numbers ({e})")
        if t["tolerance"] <= 0 or t["weight"] < 0:
            raise SpecError(f"{w} ({t['quantity']}): tolerance must be > 0 and weight >= 0")
        if "time" in t and "window" in t:
            raise SpecError(f"{w} ({t['quantity']}): give time or window, not both")
    c["parameters"], c["targets"] = params, targets
    return c


def target_label(t):
    if "time" in t:
        return f"{t['quantity']}@{fmt(float(t['time']))}s"
    if "window" in t:
        return f"{t['quantity']}@{fmt(float(t['window'][0]))}-{fmt(float(t['window'][1]))}s"
    return t["quantity"]
