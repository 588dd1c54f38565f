"""Per-seed HV and IGD of pymoo 0.6.2's NSGA-II and GDE3 on the benchmark suite, with
the settings of data/pymoo_nsga2_baseline.csv (population 80, 240 generations, seeds
1-31), so that `mfde bench-suite` results can be compared run by run (Mann-Whitney U)
and not only by medians.

Usage: python3 docs/benchmarks/pymoo_per_seed.py OUT.csv [SEEDS [ALGORITHM,...]]
Rows already in OUT.csv are kept and not run again, so an interrupted run resumes.
"""

import csv
import os
import sys
import time

import moocore
from pymoo.algorithms.moo.gde3 import GDE3
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.indicators.igd import IGD
from pymoo.optimize import minimize
from pymoo.problems import get_problem
from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

PROBLEMS = {
    "zdt1": (dict(), (1.1, 1.1)),
    "zdt2": (dict(), (1.1, 1.1)),
    "zdt3": (dict(), (1.1, 1.1)),
    "zdt4": (dict(), (1.1, 1.1)),
    "zdt6": (dict(), (1.1, 1.1)),
    "dtlz1": (dict(n_var=7, n_obj=3), (0.6, 0.6, 0.6)),
    "dtlz2": (dict(n_var=12, n_obj=3), (1.1, 1.1, 1.1)),
}
ALGORITHMS = {
    "pymoo-0.6.2-nsga2": lambda: NSGA2(pop_size=80),
    "pymoo-0.6.2-gde3": lambda: GDE3(pop_size=80, variant="DE/rand/1/bin", CR=0.5, F=(0, 1)),
}


def main(out, seeds, algorithms):
    done = set()
    if os.path.exists(out):
        with open(out, newline="") as f:
            done = {(r["problem"], r["algorithm"], int(r["seed"])) for r in csv.DictReader(f)}
    with open(out, "a", newline="") as f:
        writer = csv.writer(f)
        if not done:
            writer.writerow(["problem", "algorithm", "seed", "hv", "igd", "wall_s"])
        for name, (kwargs, reference) in PROBLEMS.items():
            problem = get_problem(name, **kwargs)
            front = problem.pareto_front()
            for algorithm in algorithms:
                make = ALGORITHMS[algorithm]
                for seed in range(1, seeds + 1):
                    if (name, algorithm, seed) in done:
                        continue
                    started = time.perf_counter()
                    result = minimize(problem, make(), ("n_gen", 240), seed=seed)
                    wall = time.perf_counter() - started
                    F = result.pop.get("F")
                    F = F[NonDominatedSorting().do(F, only_non_dominated_front=True)]
                    hv = moocore.hypervolume(F, ref=reference)
                    writer.writerow([name, algorithm, seed, hv, IGD(front)(F), f"{wall:.4f}"])
                    f.flush()


if __name__ == "__main__":
    seeds = int(sys.argv[2]) if len(sys.argv) > 2 else 31
    algorithms = sys.argv[3].split(",") if len(sys.argv) > 3 else list(ALGORITHMS)
    main(sys.argv[1], seeds, algorithms)
