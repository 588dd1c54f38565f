"""Peer (iii): pymoo's NSGA-II on the five-objective problem at a reduced budget.

7 variables within the bounds of docs/MODEL.md §1.4, the 5 peak objectives from the FMU
through the FMU2Slave path of peer (ii), population 80, 3 generations (240 evaluations).
Reports the wall of the run per evaluation and extrapolates it to the paper's budget
(80 x 241 = 19,280 evaluations); pymoo's own overhead per generation is included.
Prints JSON.
"""

import argparse
import statistics
import time

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.core.problem import ElementwiseProblem
from pymoo.optimize import minimize

from common import BOUNDS, PAPER_EVALUATIONS, emit
from slave import SlaveEvaluator


class VehicleProblem(ElementwiseProblem):
    def __init__(self, evaluator):
        lower, upper = zip(*BOUNDS)
        super().__init__(n_var=7, n_obj=5, xl=np.array(lower), xu=np.array(upper))
        self.evaluator = evaluator

    def _evaluate(self, x, out, *args, **kwargs):
        out["F"] = self.evaluator.evaluate(x)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", default="target/fmu/Vehicle5Dof.fmu")
    parser.add_argument("--repeat", type=int, default=3, help="repetitions (median reported)")
    parser.add_argument("--generations", type=int, default=3)
    parser.add_argument("--population", type=int, default=80)
    args = parser.parse_args()
    samples = []
    with SlaveEvaluator(args.fmu) as evaluator:
        for seed in range(1, args.repeat + 1):
            start = time.perf_counter()
            result = minimize(
                VehicleProblem(evaluator),
                NSGA2(pop_size=args.population),
                ("n_gen", args.generations),
                seed=seed,
            )
            wall = time.perf_counter() - start
            samples.append(wall / result.algorithm.evaluator.n_eval)
            evaluations = result.algorithm.evaluator.n_eval
    per_evaluation = statistics.median(samples)
    emit(
        {
            "peer": "pymoo NSGA-II, objectives via FMU2Slave",
            "seconds_per_evaluation": per_evaluation,
            "samples": samples,
            "evaluations_per_repetition": evaluations,
            "generations": args.generations,
            "population": args.population,
            "paper_evaluations": PAPER_EVALUATIONS,
            "paper_run_seconds_extrapolated": per_evaluation * PAPER_EVALUATIONS,
        }
    )


if __name__ == "__main__":
    main()
