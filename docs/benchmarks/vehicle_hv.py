"""Issue 17, goal 2, step 2: hypervolume of every vehicle run at a fixed reference point.

Reads <runs>/<preset>/<pipeline>/<seed>/{front.csv,run.json} (written by vehicle_runs.sh
and vehicle_peers.py), takes each run's rank-0 front, and computes its hypervolume with
pymoo's pymoo.indicators.hv.HV (independent of mfde's own code) at the reference point
REFERENCE below. Writes docs/benchmarks/vehicle.csv (preset, algorithm, seed, hv, wall_s)
and prints a Markdown table: median HV, IQR, median wall per run, and a two-sided
Mann-Whitney U test of mfde-hv against the best other pipeline (by median HV).

`--suggest` prints, per preset, 1.1 x the worst value of each objective over all rank-0
fronts of all runs: the rule the fixed points below were chosen by (rounded up).
Usage: python3 docs/benchmarks/vehicle_hv.py [--runs /tmp/vehicle-runs] [--suggest] [--merge]
"""

import argparse
import csv
import json
import os

import numpy as np
from pymoo.indicators.hv import HV
from scipy.stats import mannwhitneyu

OBJECTIVES = {
    "paper-5obj": ["peak_acc_seat", "peak_v_1", "peak_v_2", "peak_d_1", "peak_d_2"],
    "paper-acc-v1": ["peak_acc_seat", "peak_v_1"],
}
# Fixed once from the data (1.1 x worst over all first fronts of all runs, rounded up).
REFERENCE = {
    # worst over all rank-0 fronts: 3.138, 1.304, 1.266, 0.0670, 0.0716 -> x1.1 -> rounded up
    "paper-5obj": [3.5, 1.5, 1.4, 0.075, 0.08],
    # worst: 3.129, 1.298 -> x1.1 -> rounded up
    "paper-acc-v1": [3.5, 1.5],
}
ORDER = ["mfde", "mfde-plus", "mfde-hv", "nsga2", "gde3", "pymoo-nsga2", "pymoo-sms-emoa"]
HERE = os.path.dirname(os.path.abspath(__file__))


def runs(root):
    for preset in OBJECTIVES:
        base = os.path.join(root, preset)
        if not os.path.isdir(base):
            continue
        for pipeline in sorted(os.listdir(base), key=lambda p: ORDER.index(p) if p in ORDER else 99):
            for seed in sorted(os.listdir(os.path.join(base, pipeline)), key=int):
                d = os.path.join(base, pipeline, seed)
                if not os.path.exists(os.path.join(d, "run.json")):
                    continue
                with open(os.path.join(d, "front.csv")) as f:
                    rows = [r for r in csv.DictReader(f) if int(r["rank"]) == 0]
                F = np.array([[float(r[o]) for o in OBJECTIVES[preset]] for r in rows])
                with open(os.path.join(d, "run.json")) as f:
                    wall = json.load(f)["wall_seconds"]
                yield preset, pipeline, int(seed), F, wall


def quartiles(values):
    q1, q2, q3 = np.percentile(values, [25, 50, 75])
    return q1, q2, q3


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", default="/tmp/vehicle-runs")
    p.add_argument("--suggest", action="store_true")
    p.add_argument("--csv", default=os.path.join(HERE, "vehicle.csv"))
    p.add_argument("--merge", action="store_true",
                   help="keep the CSV's rows of the pipelines that --runs does not hold "
                        "(to rerun one pipeline)")
    args = p.parse_args()
    all_runs = list(runs(args.runs))
    if args.suggest:
        for preset in OBJECTIVES:
            F = [r[3] for r in all_runs if r[0] == preset]
            if F:
                worst = np.vstack(F).max(axis=0)
                print(preset, "worst", worst.tolist(), "1.1x", (1.1 * worst).tolist())
        return
    records = []
    for preset, pipeline, seed, F, wall in all_runs:
        hv = float(HV(ref_point=np.array(REFERENCE[preset]))(F))
        records.append((preset, pipeline, seed, hv, wall))
    if args.merge:
        rerun = {(r[0], r[1]) for r in records}
        with open(args.csv) as f:
            kept = [(r["preset"], r["algorithm"], int(r["seed"]), float(r["hv"]), float(r["wall_s"]))
                    for r in csv.DictReader(f) if (r["preset"], r["algorithm"]) not in rerun]
        records = sorted(kept + records,
                         key=lambda r: (list(OBJECTIVES).index(r[0]),
                                        ORDER.index(r[1]) if r[1] in ORDER else 99, r[2]))
    with open(args.csv, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["preset", "algorithm", "seed", "hv", "wall_s"])
        for preset, pipeline, seed, hv, wall in records:
            w.writerow([preset, pipeline, seed, f"{hv:.9g}", f"{wall:.4f}"])
    for preset in OBJECTIVES:
        rows = [r for r in records if r[0] == preset]
        if not rows:
            continue
        print(f"\n### {preset} (reference point {REFERENCE[preset]})\n")
        print("| pipeline | runs | median HV | IQR (Q1 – Q3) | p vs mfde-hv | median wall per run (s) |")
        print("|---|---:|---:|---:|---:|---:|")
        ours = [r[3] for r in rows if r[1] == "mfde-hv"]
        medians = {}
        for pipeline in [p for p in ORDER if any(r[1] == p for r in rows)]:
            hv = [r[3] for r in rows if r[1] == pipeline]
            wall = [r[4] for r in rows if r[1] == pipeline]
            q1, q2, q3 = quartiles(hv)
            medians[pipeline] = q2
            pv = ("–" if pipeline == "mfde-hv" or not ours
                  else f"{mannwhitneyu(ours, hv, alternative='two-sided').pvalue:.2g}")
            print(f"| {pipeline} | {len(hv)} | {q2:.6g} | {q1:.6g} – {q3:.6g} | {pv} | {np.median(wall):.2f} |")
        if "mfde-hv" in medians and len(medians) > 1:
            best = max((p for p in medians if p != "mfde-hv"), key=medians.get)
            a = [r[3] for r in rows if r[1] == "mfde-hv"]
            b = [r[3] for r in rows if r[1] == best]
            u = mannwhitneyu(a, b, alternative="two-sided")
            print(f"\nmfde-hv ({len(a)} runs) vs best other by median HV, {best} ({len(b)} runs): "
                  f"Mann-Whitney U = {u.statistic:.1f}, two-sided p = {u.pvalue:.3g}")


if __name__ == "__main__":
    main()
