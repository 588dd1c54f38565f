"""Run-by-run comparison of `mfde bench-suite` results with pymoo's (from
pymoo_per_seed.py): per problem, the medians of HV and IGD of our implementation and
pymoo's, and the two-sided Mann-Whitney U p-value of the difference.

Usage: python3 docs/benchmarks/compare_with_pymoo.py SUITE.csv PYMOO.csv
Prints a Markdown table. A PYMOO.csv without an `igd` column (pymoo_constrained.py's)
gets "-" in the IGD cells. With a third argument `--against-nsga2` every algorithm of
SUITE.csv is compared with pymoo's NSGA-II (the constrained baseline has no GDE3).
"""

import csv
import statistics
import sys

from scipy.stats import mannwhitneyu

PAIRS = [
    ("nsga2", "pymoo-0.6.2-nsga2"),
    ("gde3", "pymoo-0.6.2-gde3"),
    ("mfde-plus", "pymoo-0.6.2-nsga2"),
    ("mfde", "pymoo-0.6.2-nsga2"),
]


def load(path):
    runs = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            key = (row["problem"], row["algorithm"])
            igd = row.get("igd")
            runs.setdefault(key, []).append((float(row["hv"]), None if igd is None else float(igd)))
    return runs


def main(suite_path, pymoo_path, against_nsga2=False):
    ours, theirs = load(suite_path), load(pymoo_path)
    pairs = PAIRS
    if against_nsga2:
        pairs = [(a, "pymoo-0.6.2-nsga2") for a in dict.fromkeys(a for _, a in ours)]
    print("| problem | ours | pymoo | n | HV median ours | HV median pymoo | HV p | IGD median ours | IGD median pymoo | IGD p |")
    print("|---|---|---|---:|---:|---:|---:|---:|---:|---:|")
    problems = list(dict.fromkeys(p for p, _ in ours))
    for mine, reference in pairs:
        for problem in problems:
            a, b = ours.get((problem, mine)), theirs.get((problem, reference))
            if not a or not b:
                continue
            cells = []
            for k in (0, 1):
                x, y = [r[k] for r in a], [r[k] for r in b]
                if None in x or None in y:
                    cells += ["-", "-", "-"]
                    continue
                p = mannwhitneyu(x, y, alternative="two-sided").pvalue if set(x) | set(y) != {0.0} else 1.0
                cells += [f"{statistics.median(x):.6f}", f"{statistics.median(y):.6f}", f"{p:.2g}"]
            print(f"| {problem} | {mine} | {reference} | {len(a)}/{len(b)} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3:] == ["--against-nsga2"])
