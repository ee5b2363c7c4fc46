"""Runs granflow's tumbler case for a solver check and returns rows of its time_series.csv
(scripts/drum_flow.py) within a time window; None (after printing why) if granflow failed."""
import csv
import os
import subprocess
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def tumbler_time_series(granflow, sets, t_lo, t_hi, out=None):
    with tempfile.TemporaryDirectory() as tmp:
        out = out or os.path.join(tmp, "drum")
        cmd = [granflow, "run", os.path.join(ROOT, "cases", "tumbler.toml"), "--out", out]
        for s in list(sets) + ["output.checkpoint_interval=0"]:
            cmd += ["--set", s]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            print(r.stdout[-2000:], r.stderr[-2000:])
            print(f"FAIL granflow exited {r.returncode}")
            return None
        with open(os.path.join(out, "time_series.csv")) as f:
            return [row for row in csv.DictReader(f) if t_lo <= float(row["time"]) <= t_hi]
