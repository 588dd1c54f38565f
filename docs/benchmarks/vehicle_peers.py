"""Issue 17, goal 2, step 3: pymoo 0.6.2's SMS-EMOA and NSGA-II on the vehicle problem.

Same FMU, same budget as `mfde optimize --preset P` (population 80, 240 generations),
pymoo's default operators. Each evaluation goes through fmpy's FMU2Slave as
benches/peers/slave.py does it: reset, setupExperiment, set the 7 design parameters and
road_seed = 1 (the presets' road), initialise, one 5 s step, read the preset's
objectives (the FMU's own running peaks, aggregate = "fmu").

Writes <out>/<preset>/<peer>/<seed>/front.csv (objectives of the final rank-0 front,
plus `rank`) and run.json (wall_seconds), the layout docs/benchmarks/vehicle_hv.py reads.
Usage: python3 docs/benchmarks/vehicle_peers.py --fmu F --preset paper-acc-v1 \
           --peer nsga2 --seeds 1-11 [--out /tmp/vehicle-runs]
"""

import argparse
import csv
import json
import os
import shutil
import sys
import time

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.algorithms.moo.sms import SMSEMOA
from pymoo.core.problem import ElementwiseProblem
from pymoo.optimize import minimize
from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "benches", "peers"))
from common import BOUNDS, DESIGN_VARIABLES, HORIZON  # noqa: E402

PRESET_OBJECTIVES = {
    "paper-5obj": ["peak_acc_seat", "peak_v_1", "peak_v_2", "peak_d_1", "peak_d_2"],
    "paper-acc-v1": ["peak_acc_seat", "peak_v_1"],
}
ROAD_SEED = 1


class Evaluator:
    def __init__(self, fmu, objectives):
        md = read_model_description(fmu)
        self.unzipdir = extract(fmu)
        refs = {v.name: v.valueReference for v in md.modelVariables}
        self.design_refs = [refs[n] for n in DESIGN_VARIABLES]
        self.objective_refs = [refs[n] for n in objectives]
        self.road_seed_ref = refs["road_seed"]
        self.slave = FMU2Slave(
            guid=md.guid,
            unzipDirectory=self.unzipdir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName="peer",
        )
        self.slave.instantiate()

    def evaluate(self, values):
        s = self.slave
        s.reset()
        s.setupExperiment(startTime=0.0, stopTime=HORIZON)
        s.setReal(self.design_refs, [float(v) for v in values])
        s.setInteger([self.road_seed_ref], [ROAD_SEED])
        s.enterInitializationMode()
        s.exitInitializationMode()
        s.doStep(currentCommunicationPoint=0.0, communicationStepSize=HORIZON)
        return s.getReal(self.objective_refs)

    def close(self):
        self.slave.freeInstance()
        shutil.rmtree(self.unzipdir, ignore_errors=True)


class VehicleProblem(ElementwiseProblem):
    def __init__(self, evaluator, n_obj):
        lower, upper = zip(*BOUNDS)
        super().__init__(n_var=7, n_obj=n_obj, xl=np.array(lower), xu=np.array(upper))
        self.evaluator = evaluator

    def _evaluate(self, x, out, *args, **kwargs):
        out["F"] = self.evaluator.evaluate(x)


def seeds(text):
    if "-" in text:
        a, b = text.split("-")
        return list(range(int(a), int(b) + 1))
    return [int(s) for s in text.split(",")]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--fmu", default="target/fmu/Vehicle5Dof.fmu")
    p.add_argument("--preset", choices=sorted(PRESET_OBJECTIVES), required=True)
    p.add_argument("--peer", choices=["nsga2", "sms-emoa"], required=True)
    p.add_argument("--seeds", type=seeds, default=seeds("1-11"))
    p.add_argument("--population", type=int, default=80)
    p.add_argument("--generations", type=int, default=240)
    p.add_argument("--out", default="/tmp/vehicle-runs")
    args = p.parse_args()
    objectives = PRESET_OBJECTIVES[args.preset]
    name = "pymoo-" + args.peer
    evaluator = Evaluator(args.fmu, objectives)
    try:
        for seed in args.seeds:
            out = os.path.join(args.out, args.preset, name, str(seed))
            if os.path.exists(os.path.join(out, "run.json")):
                continue
            algorithm = (NSGA2 if args.peer == "nsga2" else SMSEMOA)(pop_size=args.population)
            start = time.perf_counter()
            # n_gen counts the initial population as generation 1: 1 + 240 generations
            # = 80 x 241 evaluations, the same budget as mfde's 240 generations.
            result = minimize(
                VehicleProblem(evaluator, len(objectives)),
                algorithm,
                ("n_gen", args.generations + 1),
                seed=seed,
            )
            wall = time.perf_counter() - start
            pop = result.algorithm.pop
            X, F = pop.get("X"), pop.get("F")
            front = NonDominatedSorting().do(F, only_non_dominated_front=True)
            os.makedirs(out, exist_ok=True)
            with open(os.path.join(out, "front.csv"), "w", newline="") as f:
                w = csv.writer(f)
                w.writerow(DESIGN_VARIABLES + objectives + ["rank"])
                for i in front:
                    w.writerow([repr(float(v)) for v in X[i]] + [repr(float(v)) for v in F[i]] + [0])
            with open(os.path.join(out, "run.json"), "w") as f:
                json.dump(
                    {
                        "peer": name,
                        "preset": args.preset,
                        "seed": seed,
                        "evaluations": int(result.algorithm.evaluator.n_eval),
                        "wall_seconds": wall,
                    },
                    f,
                    indent=2,
                )
            print(f"{args.preset} {name} seed {seed}: {wall:.1f} s, "
                  f"{result.algorithm.evaluator.n_eval} evaluations, {len(front)} on the front",
                  flush=True)
    finally:
        evaluator.close()


if __name__ == "__main__":
    main()
