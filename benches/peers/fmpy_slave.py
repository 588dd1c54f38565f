"""Peer (ii): the fastest evaluation a Python user gets from fmpy.

fmpy's low-level `FMU2Slave`, instantiated once; per evaluation: reset, setup
experiment, set the 7 design variables, enter/exit initialization, one 5 s step, read
the FMU's 5 peak aggregates. The same calls as `mfde bench`'s C ABI path.
Prints JSON: seconds per evaluation (median of the repetitions).
"""



from common import arguments, emit, median_seconds_per_evaluation
from slave import SlaveEvaluator


def main():
    args = arguments(__doc__.splitlines()[0], evaluations=500)
    with SlaveEvaluator(args.fmu) as evaluator:
        objectives = evaluator.evaluate_index(0)
        median, samples = median_seconds_per_evaluation(
            args.evaluations, args.repeat, evaluator.evaluate_index
        )
    emit(
        {
            "peer": "fmpy FMU2Slave, one 5 s step, FMU aggregates",
            "seconds_per_evaluation": median,
            "samples": samples,
            "evaluations_per_repetition": args.evaluations,
            "objectives_design_0": objectives,
        }
    )


if __name__ == "__main__":
    main()
