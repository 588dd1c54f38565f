"""pymoo 0.6.2's GDE3 with classic DE's crossover patched in (the mutant's coordinate
`j_rand` forced in every child, instead of pymoo's "force one only if none was drawn"),
on DTLZ1 for seeds 1-31 with the settings of pymoo_per_seed.py. It shows from pymoo's
side that this crossover detail alone makes GDE3 converge much worse on DTLZ1.

Usage: python3 docs/benchmarks/pymoo_gde3_forced_jrand.py
Prints the median HV and the per-seed HVs.
"""

import statistics

import moocore
import numpy as np
import pymoo.algorithms.moo.nsde as nsde
from pymoo.algorithms.moo.gde3 import GDE3
from pymoo.optimize import minimize
from pymoo.problems import get_problem
from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting


def forced_j_rand(n, m, prob, at_least_once=True, random_state=None):
    mask = random_state.random((n, m)) < prob
    mask[np.arange(n), random_state.integers(m, size=n)] = True
    return mask


def main():
    nsde.mut_binomial = forced_j_rand
    problem = get_problem("dtlz1", n_var=7, n_obj=3)
    hvs = []
    for seed in range(1, 32):
        algorithm = GDE3(pop_size=80, variant="DE/rand/1/bin", CR=0.5, F=(0, 1))
        F = minimize(problem, algorithm, ("n_gen", 240), seed=seed).pop.get("F")
        F = F[NonDominatedSorting().do(F, only_non_dominated_front=True)]
        hvs.append(moocore.hypervolume(F, ref=(0.6, 0.6, 0.6)))
    print("DTLZ1, pymoo GDE3 with a forced j_rand: median HV", statistics.median(hvs))
    print(",".join(f"{hv:.6f}" for hv in hvs))


if __name__ == "__main__":
    main()
