"""Per-seed HV of pymoo 0.6.2's NSGA-II on the constrained problems BNH, SRN, TNK and OSY
at the budget of `mfde bench-suite` (population 80; `n_gen = 241` counts the initial
population, so 80 * 241 = 19,280 evaluations), seeds 1-31, so that our runs can be
compared run by run (Mann-Whitney U, `compare_with_pymoo.py`).

HV counts only the feasible members (pymoo's CV <= 0) of the final population's
non-dominated set, at the reference points of `Benchmark::hypervolume_reference`
(src/optim/problems/mod.rs): the nadir of the true front plus a tenth of its range,
rounded up to a multiple of 5 (of 0.05 for TNK). A run without a feasible member
scores 0.

Usage: python3 docs/benchmarks/pymoo_constrained.py OUT.csv [SEEDS]
Rows already in OUT.csv are kept and not run again, so an interrupted run resumes.
"""

import csv
import os
import sys
import time

import moocore
import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.optimize import minimize
from pymoo.problems import get_problem
from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

PROBLEMS = {
    "bnh": (150.0, 55.0),
    "srn": (235.0, -5.0),
    "tnk": (1.15, 1.15),
    "osy": (-15.0, 85.0),
}
ALGORITHM = "pymoo-0.6.2-nsga2"
N_GEN = 241


def feasible_front(result):
    pop = result.pop
    F = pop.get("F")[pop.get("feasible")[:, 0]]
    if len(F) == 0:
        return F
    return F[NonDominatedSorting().do(F, only_non_dominated_front=True)]


def main(out, seeds):
    done = set()
    if os.path.exists(out):
        with open(out, newline="") as f:
            done = {(r["problem"], r["algorithm"], int(r["seed"])) for r in csv.DictReader(f)}
    with open(out, "a", newline="") as f:
        writer = csv.writer(f)
        if not done:
            writer.writerow(["problem", "algorithm", "seed", "hv", "front_size", "wall_s"])
        for name, reference in PROBLEMS.items():
            problem = get_problem(name)
            for seed in range(1, seeds + 1):
                if (name, ALGORITHM, seed) in done:
                    continue
                started = time.perf_counter()
                result = minimize(problem, NSGA2(pop_size=80), ("n_gen", N_GEN), seed=seed)
                wall = time.perf_counter() - started
                F = feasible_front(result)
                hv = moocore.hypervolume(F, ref=np.array(reference)) if len(F) else 0.0
                writer.writerow([name, ALGORITHM, seed, repr(float(hv)), len(F), f"{wall:.4f}"])
                f.flush()


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 31)
