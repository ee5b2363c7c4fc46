"""What a calibration writes: runs.csv, fit.csv, sensitivity.csv and the fitted case with its provenance."""
import csv
import datetime
import json
import os

from .spec import PARAMETERS, ROOT, fmt, target_label

def set_in_toml(text, key, value):
    """Sets section.key = value in a TOML text of plain [section] tables (adds what is missing)."""
    sec, k = key.split(".", 1)
    lines = text.split("\n")
    start = next((i for i, l in enumerate(lines) if l.strip() == f"[{sec}]"), None)
    if start is None:
        return text.rstrip("\n") + f"\n\n[{sec}]\n{k} = {value}\n"
    end = next((i for i in range(start + 1, len(lines)) if lines[i].lstrip().startswith("[")), len(lines))
    for i in range(start + 1, end):
        if lines[i].split("=", 1)[0].strip() == k and "=" in lines[i]:
            lines[i] = f"{k} = {value}"
            return "\n".join(lines)
    lines.insert(start + 1, f"{k} = {value}")
    return "\n".join(lines)


def toml_value(v):
    if v in ("true", "false"):
        return v
    try:
        float(v)
        return v
    except ValueError:
        return json.dumps(v)


def write_outputs(spec, runner, out, coarse, fine, sens):
    names = [p["name"] for p in spec["parameters"]]
    labels = [target_label(t) for t in spec["targets"]]
    with open(os.path.join(out, "runs.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["run", "stage", *names, *labels, "misfit", "exit", "wall_s", "dir"])
        for i, r in enumerate(runner.distinct()):
            d = r.get("diagnostics", {})
            w.writerow([i + 1, r["stage"], *[fmt(r["values"][n]) for n in names],
                        *[fmt(d[l]) if l in d else "" for l in labels], fmt(r["misfit"]), r["exit"],
                        "%.1f" % r["wall_s"], os.path.relpath(r["dir"], out)])
    with open(os.path.join(out, "fit.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["target", "value", "tolerance", "weight", "coarse_target", "coarse", "coarse_residual",
                    "fine", "fine_residual"])
        for t, l in zip(spec["targets"], labels):
            ct = t["value"] + runner.shift.get(l, 0.0)
            row = [l, fmt(t["value"]), fmt(t["tolerance"]), fmt(t["weight"]), fmt(ct)]
            for r, v in ((coarse, ct), (fine, t["value"])):
                ok = r is not None and r["exit"] == 0
                row += [fmt(r["diagnostics"][l]), fmt((r["diagnostics"][l] - v) / t["tolerance"])] if ok else ["", ""]
            w.writerow(row)
    final = fine if fine is not None and fine["exit"] == 0 else coarse
    sd = spec.get("uncertainty") or {}
    with open(os.path.join(out, "parameters.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["parameter", "lower", "upper", "start", "fitted", "standard_error_relative"])
        for p in spec["parameters"]:
            n = p["name"]
            w.writerow([n, fmt(p["lower"]), fmt(p["upper"]), fmt(p["start"]), fmt(final["values"][n]),
                        fmt(sd[n]) if n in sd else ""])
    with open(os.path.join(out, "sensitivity.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["parameter", "quantity", "at_minus_10pct", "at_plus_10pct", "per_unit_ln_parameter"])
        w.writerows(sens)
    with open(spec["case"]) as f:
        lines = f.read().split("\n")
    while lines and lines[0].startswith("#"):  # the base case's own header describes the base case
        lines.pop(0)
    text = "\n".join(lines)
    # The common overrides, the fine stage's (the grid the fit was confirmed on) and the fitted values.
    sets = dict(spec["set"], **(spec["fine"] if fine is not None else {}), **runner.sets_for(final["values"]))
    sets["case.name"] = spec["name"]  # its own output folder, out/<name>
    for k, v in sets.items():
        text = set_in_toml(text, k, toml_value(v))
    head = [f"# Calibrated by scripts/calibrate.py on {datetime.date.today()} from {os.path.relpath(spec['case'], ROOT)}",
            f"# with the spec {os.path.relpath(spec['path'], ROOT)} (its header gives the targets' sources in full).",
            "# Fitted parameters (each moves the keys listed in the driver's PARAMETERS):"]
    head += [f"#   {n} = {fmt(final['values'][n])}   ({PARAMETERS[n]})" for n in names]
    if spec.get("uncertainty"):
        head.append("#   standard errors of the coarse fit (one tolerance = one standard deviation): "
                    + ", ".join(f"{k} {100 * v:.2g}%" for k, v in spec["uncertainty"].items()))
    if spec["hold_segregation_law"] and "grain_scale" in names and "S0" not in names:
        head.append(f"#   segregation.S0 = {sets['segregation.S0']}: its start value / grain_scale (hold_segregation_law)")
    head += ["# Targets (value +- tolerance, weight; source) and the result on the coarse / fine grid:"]
    for t, l in zip(spec["targets"], labels):
        res = " / ".join(fmt(r["diagnostics"][l]) if r is not None and r["exit"] == 0 else "-" for r in (coarse, fine))
        head.append(f"#   {l} = {fmt(t['value'])} +- {fmt(t['tolerance'])}, w {fmt(t['weight'])}: {res}"
                    + (f"   [{t['source']}]" if t.get("source") else ""))
    if runner.shift:
        head.append("# Grid correction: the coarse fit's targets are shifted by the coarse - fine difference at the start: "
                    + ", ".join(f"{k} {fmt(v)}" for k, v in runner.shift.items()))
    head += [f"# Stages: coarse {' '.join(f'{k}={v}' for k, v in spec['coarse'].items())}; "
             f"fine {' '.join(f'{k}={v}' for k, v in spec['fine'].items())}.",
             f"# Misfit sum w ((d - value) / tol)^2: coarse {fmt(coarse['misfit'])}"
             + (f", fine {fmt(fine['misfit'])}" if fine is not None else "") + ".",
             "# Every run (stage, parameters, misfit):"]
    for i, r in enumerate(runner.distinct()):
        head.append(f"#   {i + 1:3d} {r['stage']:6s} " + " ".join(f"{n}={fmt(r['values'][n])}" for n in names)
                    + f"  misfit {fmt(r['misfit'])}" + ("" if r["exit"] == 0 else f"  FAILED (exit {r['exit']})"))
    os.makedirs(os.path.dirname(os.path.abspath(spec["fitted_case"])), exist_ok=True)
    with open(spec["fitted_case"], "w") as f:
        f.write("\n".join(head) + "\n" + text)
    return final
