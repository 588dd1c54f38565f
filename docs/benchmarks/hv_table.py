"""The issue-17 table: per problem, the best of pymoo 0.6.2's four algorithms (NSGA-II,
GDE3, SMS-EMOA, MOEA/D; best = highest median HV over its seeds), MFDE-plus and
MFDE-HV, with the two-sided Mann-Whitney U test of MFDE-HV against that pymoo
algorithm, on the tuning seeds 1-31 and on the held-out seeds 32-62 (pymoo's runs are
its seeds 1-31 in both tests: the seeds of different programs are unrelated, so both
are independent samples).

Usage: python3 docs/benchmarks/hv_table.py SUITE.csv HELD_OUT.csv PYMOO.csv [PYMOO.csv ...]
(SUITE.csv from `mfde bench-suite`, HELD_OUT.csv from `examples/suite_seeds.rs`,
PYMOO.csv from pymoo_per_seed.py / pymoo_peers_per_seed.py). Prints Markdown.
"""

import csv
import statistics
import sys

from scipy.stats import mannwhitneyu

PROBLEMS = ["zdt1", "zdt2", "zdt3", "zdt4", "zdt6", "dtlz1", "dtlz2"]
NEW, OLD = "mfde-hv", "mfde-plus"


def load(paths):
    runs = {}
    for path in paths:
        with open(path, newline="") as f:
            for row in csv.DictReader(f):
                runs.setdefault((row["problem"], row["algorithm"]), []).append(float(row["hv"]))
    return runs


def verdict(ours, theirs):
    if set(ours) | set(theirs) == {0.0}:
        return 1.0, "tie"
    test = mannwhitneyu(ours, theirs, alternative="two-sided")
    if test.pvalue >= 0.05:
        return test.pvalue, "no significant difference"
    better = test.statistic > len(ours) * len(theirs) / 2
    return test.pvalue, "better" if better else "worse"


def main(suite, held_out, pymoo_paths):
    ours, later, theirs = load([suite]), load([held_out]), load(pymoo_paths)
    print("| problem | best pymoo | n | its median | mfde-plus | mfde-hv 1-31 | p | verdict | mfde-hv 32-62 | p | verdict |")
    print("|---|---|---:|---:|---:|---:|---:|---|---:|---:|---|")
    wins = [0, 0]
    for problem in PROBLEMS:
        peers = {a: v for (p, a), v in theirs.items() if p == problem}
        best = max(peers, key=lambda a: statistics.median(peers[a]))
        reference = peers[best]
        cells = [problem, best.replace("pymoo-0.6.2-", ""), str(len(reference)),
                 f"{statistics.median(reference):.6f}",
                 f"{statistics.median(ours[(problem, OLD)]):.6f}"]
        for k, runs in enumerate((ours[(problem, NEW)], later[(problem, NEW)])):
            p, word = verdict(runs, reference)
            median = statistics.median(runs)
            wins[k] += median > statistics.median(reference)
            cells += [f"{median:.6f}", f"{p:.2g}", word]
        print("| " + " | ".join(cells) + " |")
    print()
    print(f"Median HV above the best pymoo algorithm's: {wins[0]} of 7 on seeds 1-31, "
          f"{wins[1]} of 7 on seeds 32-62.")
    print()
    print("All four pymoo algorithms (median HV, number of seeds):")
    print()
    algorithms = sorted({a for _, a in theirs})
    print("| problem | " + " | ".join(a.replace("pymoo-0.6.2-", "") for a in algorithms) + " |")
    print("|---|" + "---:|" * len(algorithms))
    for problem in PROBLEMS:
        row = []
        for a in algorithms:
            v = theirs.get((problem, a))
            row.append(f"{statistics.median(v):.6f} ({len(v)})" if v else "")
        print(f"| {problem} | " + " | ".join(row) + " |")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3:])
