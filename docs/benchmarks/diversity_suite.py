"""Issue 17, goal 5 on the suite: the table of the fuzzy controller's diversity inputs.

Reads the per-run CSV of `examples/diversity_suite.rs` (one row per problem, algorithm,
input and seed) and prints, per problem, algorithm and input: the runs, the generations
whose input is at 1 out of all (generation 1 included, where `init` is 1 by
definition), the median of the runs' median inputs, the F range over all runs, the
median final HV and the two-sided Mann-Whitney U p-value of the HV against the same
algorithm with `init` ("=" when every run of both has the same HV, e.g. all 0).

Usage:
    cargo build --release --example diversity_suite
    target/release/examples/diversity_suite 1..=31 mfde,mfde-hv init,diag,box 2 \
        > docs/benchmarks/suite_diversity.csv
    python3 docs/benchmarks/diversity_suite.py docs/benchmarks/suite_diversity.csv
"""

import csv
import statistics
import sys

from scipy.stats import mannwhitneyu


def main(path):
    cells = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            cells.setdefault((row["problem"], row["algorithm"], row["diversity"]), []).append(row)
    print("| problem | algorithm | input | runs | generations at 1 | median input | F min – max | median HV | p vs init |")
    print("|---|---|---|---:|---:|---:|---:|---:|---:|")
    for (problem, algorithm, measure), rows in cells.items():
        hv = [float(r["hv"]) for r in rows]
        at_one = sum(int(r["at_one"]) for r in rows)
        generations = sum(int(r["generations"]) for r in rows)
        if measure == "init":
            p = "–"
        else:
            base = [float(r["hv"]) for r in cells[(problem, algorithm, "init")]]
            if len(set(hv) | set(base)) == 1:
                p = "="
            else:
                p = f"{mannwhitneyu(hv, base, alternative='two-sided').pvalue:.2g}"
        f_min = min(float(r["f_min"]) for r in rows)
        f_max = max(float(r["f_max"]) for r in rows)
        median_input = statistics.median(float(r["input_median"]) for r in rows)
        print(
            f"| {problem} | {algorithm} | {measure} | {len(rows)} "
            f"| {at_one}/{generations} ({100 * at_one / generations:.1f} %) "
            f"| {median_input:.4f} | {f_min:.3f} – {f_max:.3f} | {statistics.median(hv):.6f} | {p} |"
        )


if __name__ == "__main__":
    main(sys.argv[1])
