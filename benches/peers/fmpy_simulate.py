"""Peer (i): one evaluation as most fmpy users write it.

`fmpy.simulate_fmu` over 5 s with a 1 ms output interval, recording the five signals,
then the five peak objectives with numpy (abs max over the trajectory). The FMU is
extracted once beforehand and the model description read once, as a careful user does
in a loop; each call still instantiates, runs and frees the FMU.
Prints JSON: seconds per evaluation (median of the repetitions) and the objectives of
design 0 (to check against mfde).
"""

import shutil

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu

from common import DESIGN_VARIABLES, HORIZON, SIGNALS, arguments, design, emit, median_seconds_per_evaluation


def main():
    args = arguments(__doc__.splitlines()[0], evaluations=3)
    model_description = read_model_description(args.fmu)
    unzipdir = extract(args.fmu)
    try:

        def evaluate(index):
            result = simulate_fmu(
                unzipdir,
                model_description=model_description,
                stop_time=HORIZON,
                output_interval=1e-3,
                start_values=dict(zip(DESIGN_VARIABLES, design(index))),
                output=SIGNALS,
            )
            return [float(np.max(np.abs(result[name]))) for name in SIGNALS]

        objectives = evaluate(0)
        median, samples = median_seconds_per_evaluation(args.evaluations, args.repeat, evaluate)
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)
    emit(
        {
            "peer": "fmpy.simulate_fmu, 1 ms output interval, numpy abs max",
            "seconds_per_evaluation": median,
            "samples": samples,
            "evaluations_per_repetition": args.evaluations,
            "objectives_design_0": objectives,
        }
    )


if __name__ == "__main__":
    main()
