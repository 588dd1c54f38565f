"""Peer (iii): the whole paper run as a Python user would write it.

pymoo's NSGA-II on the five-objective problem at the paper's budget: 7 variables within
the bounds of docs/MODEL.md §1.4, population 80, 241 generations (80 x 241 = 19,280
evaluations, as `mfde optimize --preset paper-5obj`), each evaluation through fmpy's
`FMU2Slave` on the same FMU (reset, setup, set the 7 parameters, initialise, one 5 s
step, read the 5 peaks; road 1 as the preset). With `--processes N > 1` the evaluations
of a generation go to a `multiprocessing` pool of N processes, each with its own FMU
instance, through pymoo's `StarmapParallelization`.

Each repetition's wall time runs from before the FMU is extracted to after it is freed
and the pool closed: the Python interpreter's start and pymoo's import are left out
(they favour the peer by about half a second). Prints JSON.
"""

import argparse
import multiprocessing
import time

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.core.problem import ElementwiseProblem
from pymoo.optimize import minimize
from pymoo.parallelization import StarmapParallelization

from common import BOUNDS, emit
from slave import SlaveEvaluator

# The evaluator of this process: the serial run's, or one pool worker's. A module global
# because pymoo pickles the problem to the workers, and an FMU instance cannot be pickled.
EVALUATOR = None


def open_evaluator(fmu):
    global EVALUATOR
    EVALUATOR = SlaveEvaluator(fmu)


def close_evaluator():
    global EVALUATOR
    if EVALUATOR is not None:
        EVALUATOR.__exit__()
        EVALUATOR = None


class VehicleProblem(ElementwiseProblem):
    def __init__(self, **kwargs):
        lower, upper = zip(*BOUNDS)
        super().__init__(n_var=7, n_obj=5, xl=np.array(lower), xu=np.array(upper), **kwargs)

    def _evaluate(self, x, out, *args, **kwargs):
        out["F"] = EVALUATOR.evaluate(x)


def run_once(fmu, seed, generations, population, processes):
    """One whole run; returns (wall seconds, evaluations)."""
    start = time.perf_counter()
    if processes > 1:
        # fork: each worker imports nothing again and opens its own FMU instance.
        context = multiprocessing.get_context("fork")
        with context.Pool(processes, initializer=open_evaluator, initargs=(fmu,)) as pool:
            problem = VehicleProblem(elementwise_runner=StarmapParallelization(pool.starmap))
            result = minimize(problem, NSGA2(pop_size=population), ("n_gen", generations), seed=seed)
            pool.close()
            pool.join()
    else:
        open_evaluator(fmu)
        try:
            result = minimize(VehicleProblem(), NSGA2(pop_size=population), ("n_gen", generations), seed=seed)
        finally:
            close_evaluator()
    return time.perf_counter() - start, result.algorithm.evaluator.n_eval


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", default="target/fmu/Vehicle5Dof.fmu")
    parser.add_argument("--repeat", type=int, default=1, help="repetitions (median reported)")
    parser.add_argument("--generations", type=int, default=241, help="241: the paper's budget")
    parser.add_argument("--population", type=int, default=80)
    parser.add_argument("--processes", type=int, default=1, help="1: serial")
    parser.add_argument("--seed", type=int, default=1, help="the first repetition's seed")
    args = parser.parse_args()
    if args.processes < 1 or args.generations < 1 or args.population < 2 or args.repeat < 1:
        parser.error("--processes, --generations and --repeat must be >= 1, --population >= 2")
    walls, evaluations = [], None
    for k in range(args.repeat):
        wall, evaluations = run_once(
            args.fmu, args.seed + k, args.generations, args.population, args.processes
        )
        walls.append(wall)
    emit(
        {
            "peer": "pymoo NSGA-II + fmpy FMU2Slave"
            + (f", {args.processes}-process pool" if args.processes > 1 else ", serial"),
            "processes": args.processes,
            "generations": args.generations,
            "population": args.population,
            "evaluations": evaluations,
            "wall_seconds": walls,
        }
    )


if __name__ == "__main__":
    main()
