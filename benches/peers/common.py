"""What the peer scripts share: the FMU, the design sequence, timing, JSON output.

The design sequence is the one `mfde bench` uses (src/cli/bench/evaluation.rs): design i moves
every variable across its bounds (docs/MODEL.md §1.4) with s = (i mod 17) / 16, so
consecutive evaluations never repeat a parameter set and nothing can be cached between
them.
"""

import argparse
import json
import platform
import statistics
import sys
import time

DESIGN_VARIABLES = ["k_ss", "c_ss", "k_s1", "c_s1", "k_s2", "c_s2", "r"]
# docs/MODEL.md §1.4, in the order above.
BOUNDS = [
    (50000.0, 150000.0),
    (1000.0, 4000.0),
    (10000.0, 20000.0),
    (500.0, 2000.0),
    (10000.0, 20000.0),
    (500.0, 2000.0),
    (0.0, 0.5),
]
SIGNALS = ["acc_seat", "v_1", "v_2", "d_1", "d_2"]
OBJECTIVES = ["peak_acc_seat", "peak_v_1", "peak_v_2", "peak_d_1", "peak_d_2"]
HORIZON = 5.0
PAPER_EVALUATIONS = 80 * 241


def design(index):
    s = (index % 17) / 16.0
    return [
        50000.0 + 1e5 * s,
        1000.0 + 3000.0 * s,
        10000.0 + 1e4 * s,
        500.0 + 1500.0 * s,
        20000.0 - 1e4 * s,
        2000.0 - 1500.0 * s,
        0.5 * s,
    ]


def arguments(description, evaluations):
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--fmu", default="target/fmu/Vehicle5Dof.fmu")
    parser.add_argument("--repeat", type=int, default=5, help="repetitions (median reported)")
    parser.add_argument(
        "--evaluations", type=int, default=evaluations, help="evaluations per repetition"
    )
    return parser.parse_args()


def median_seconds_per_evaluation(evaluations, repetitions, evaluate):
    """Each evaluation is timed alone; a repetition's sample is the median of its
    `evaluations` timings, and the figure is the median of the samples. On a shared
    machine this keeps other processes' time slices out of the figure, as mfde does."""
    samples = []
    for _ in range(repetitions):
        timings = []
        for i in range(evaluations):
            start = time.perf_counter()
            evaluate(i)
            timings.append(time.perf_counter() - start)
        samples.append(statistics.median(timings))
    return statistics.median(samples), samples


def versions():
    import fmpy
    import numpy

    found = {"python": platform.python_version(), "fmpy": fmpy.__version__, "numpy": numpy.__version__}
    try:
        import pymoo

        found["pymoo"] = pymoo.__version__
    except ImportError:
        pass
    return found


def emit(result):
    result["versions"] = versions()
    json.dump(result, sys.stdout, indent=2)
    sys.stdout.write("\n")
