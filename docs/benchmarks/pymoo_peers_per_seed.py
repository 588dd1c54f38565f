"""Per-seed HV and IGD of pymoo 0.6.2's SMS-EMOA and MOEA/D on the benchmark suite, the
peers that `mfde-hv` is measured against in optimizer.md (the NSGA-II and GDE3 runs are
in pymoo_per_seed.py / pymoo_per_seed.csv).

Settings: default operators of each algorithm; SMS-EMOA with population 80; MOEA/D with
80 uniform reference directions on two objectives (`n_partitions=79`) and 78 on the
three-objective DTLZ problems (`n_partitions=11`), the population being one member per
direction; `n_gen = 241` counts the initial population, so a run makes 80 * 241 =
19,280 evaluations (78 * 241 = 18,798 for MOEA/D on DTLZ), as `mfde bench-suite
--generations 240 --population 80`. HV of the final population's non-dominated set at
the reference points of data/pymoo_nsga2_baseline.csv (moocore), IGD against
`pareto_front()`.

Runs go seed by seed (all problems and algorithms of seed 1, then seed 2, ...), so an
interrupted run leaves every cell with the same number of seeds. Rows already in
OUT.csv are kept and not run again, so an interrupted run resumes.

Usage: python3 docs/benchmarks/pymoo_peers_per_seed.py OUT.csv [FIRST_SEED LAST_SEED [ALGORITHM,...]]
(default seeds 1 31, both algorithms)
"""

import csv
import os
import sys
import time

import moocore
from pymoo.algorithms.moo.moead import MOEAD
from pymoo.algorithms.moo.sms import SMSEMOA
from pymoo.indicators.igd import IGD
from pymoo.optimize import minimize
from pymoo.problems import get_problem
from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting
from pymoo.util.ref_dirs import get_reference_directions

N_GEN = 241
PROBLEMS = {
    "zdt1": (dict(), (1.1, 1.1)),
    "zdt2": (dict(), (1.1, 1.1)),
    "zdt3": (dict(), (1.1, 1.1)),
    "zdt4": (dict(), (1.1, 1.1)),
    "zdt6": (dict(), (1.1, 1.1)),
    "dtlz1": (dict(n_var=7, n_obj=3), (0.6, 0.6, 0.6)),
    "dtlz2": (dict(n_var=12, n_obj=3), (1.1, 1.1, 1.1)),
}


def moead(n_obj):
    partitions = {2: 79, 3: 11}[n_obj]
    return MOEAD(get_reference_directions("uniform", n_obj, n_partitions=partitions))


ALGORITHMS = {
    "pymoo-0.6.2-sms-emoa": lambda n_obj: SMSEMOA(pop_size=80),
    "pymoo-0.6.2-moead": moead,
}


def main(out, first, last, algorithms):
    done = set()
    if os.path.exists(out):
        with open(out, newline="") as f:
            done = {(r["problem"], r["algorithm"], int(r["seed"])) for r in csv.DictReader(f)}
    problems = {name: get_problem(name, **kwargs) for name, (kwargs, _) in PROBLEMS.items()}
    fronts = {name: p.pareto_front() for name, p in problems.items()}
    with open(out, "a", newline="") as f:
        writer = csv.writer(f)
        if not done:
            writer.writerow(["problem", "algorithm", "seed", "hv", "igd", "wall_s"])
        for seed in range(first, last + 1):
            for name, (_, reference) in PROBLEMS.items():
                problem = problems[name]
                for algorithm in algorithms:
                    if (name, algorithm, seed) in done:
                        continue
                    started = time.perf_counter()
                    make = ALGORITHMS[algorithm]
                    result = minimize(problem, make(problem.n_obj), ("n_gen", N_GEN), seed=seed)
                    wall = time.perf_counter() - started
                    F = result.pop.get("F")
                    F = F[NonDominatedSorting().do(F, only_non_dominated_front=True)]
                    hv = moocore.hypervolume(F, ref=reference)
                    writer.writerow([name, algorithm, seed, hv, IGD(fronts[name])(F), f"{wall:.4f}"])
                    f.flush()


if __name__ == "__main__":
    first = int(sys.argv[2]) if len(sys.argv) > 2 else 1
    last = int(sys.argv[3]) if len(sys.argv) > 3 else 31
    algorithms = sys.argv[4].split(",") if len(sys.argv) > 4 else list(ALGORITHMS)
    main(sys.argv[1], first, last, algorithms)
