"""Issue 17, goal 5: what the fuzzy controller's diversity input does on the vehicle presets.

Faithful MFDE (each preset's own settings; only `diversity` changed) with the inputs
`init` (D(g)/D(0) clipped to 1, the default), `diag` (D(g)/sqrt(n)) and `box`
(D(g)/(sqrt(n)/2), the spread relative to the box's largest), seeds FIRST..LAST, one
thread. For each preset and input it prints the share of generations whose input is at
1 (generation 1 included, where `init` is 1 by definition), the median input, the F
range, and the median HV of the rank-0 fronts at the fixed reference points of
vehicle_hv.py (pymoo's HV) with the two-sided Mann-Whitney U p-value against `init`.

Usage: MFDE_FMU=target/fmu/Vehicle5Dof.fmu python3 docs/benchmarks/diversity_effect.py \
    MFDE_BINARY WORK_DIR [FIRST LAST]
Runs already in WORK_DIR (with a run.json) are reused.
"""

import csv
import os
import statistics
import subprocess
import sys

import numpy as np
from pymoo.indicators.hv import HV
from scipy.stats import mannwhitneyu

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from vehicle_hv import OBJECTIVES, REFERENCE  # noqa: E402

MEASURES = ["init", "diag", "box"]


def run(mfde, work, preset, measure, seed):
    out = os.path.join(work, preset, measure, str(seed))
    if not os.path.exists(os.path.join(out, "run.json")):
        os.makedirs(out, exist_ok=True)
        printed = subprocess.run(
            [mfde, "optimize", "--print-config", preset], check=True, capture_output=True, text=True
        ).stdout
        lines = printed.splitlines()
        assert any(line.startswith('diversity = "init"') for line in lines), preset
        config = os.path.join(out, "config-in.toml")
        with open(config, "w") as f:
            for line in lines:
                f.write(f'diversity = "{measure}"\n' if line.startswith("diversity = ") else line + "\n")
        subprocess.run(
            [mfde, "optimize", "--config", config, "--seed", str(seed), "--threads", "1",
             "--quiet", "--out", out],
            check=True, stdout=subprocess.DEVNULL,
        )
    return out


def front_hv(out, preset):
    with open(os.path.join(out, "front.csv")) as f:
        rows = [r for r in csv.DictReader(f) if r["rank"] == "0"]
    points = np.array([[float(r[o]) for o in OBJECTIVES[preset]] for r in rows])
    return float(HV(ref_point=np.array(REFERENCE[preset]))(points))


def history(out):
    with open(os.path.join(out, "history.csv")) as f:
        rows = list(csv.DictReader(f))
    div = [float(r["diversity"]) for r in rows if r["diversity"] not in ("", "nan")]
    f_values = [float(r["F"]) for r in rows if r["F"] not in ("", "nan")]
    return div, f_values


def main():
    mfde, work = sys.argv[1], sys.argv[2]
    first, last = (int(sys.argv[3]), int(sys.argv[4])) if len(sys.argv) > 4 else (1, 5)
    seeds = range(first, last + 1)
    print("| preset | input | runs | generations at 1 | median input | F min – max | median HV | p vs init |")
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    for preset in OBJECTIVES:
        hvs = {}
        for measure in MEASURES:
            divs, fs, hv = [], [], []
            for seed in seeds:
                out = run(mfde, work, preset, measure, seed)
                d, f = history(out)
                divs.extend(d)
                fs.extend(f)
                hv.append(front_hv(out, preset))
            hvs[measure] = hv
            at_one = sum(v >= 1.0 for v in divs)
            p = "–" if measure == "init" else f"{mannwhitneyu(hv, hvs['init'], alternative='two-sided').pvalue:.2g}"
            print(
                f"| {preset} | {measure} | {len(hv)} | {at_one}/{len(divs)} ({100 * at_one / len(divs):.1f} %) "
                f"| {statistics.median(divs):.4f} | {min(fs):.3f} – {max(fs):.3f} "
                f"| {statistics.median(hv):.8g} | {p} |"
            )


if __name__ == "__main__":
    main()
