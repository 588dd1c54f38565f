"""`mfde decide` against pymoo 0.6.2's decision making, on the same fronts.

The fronts: ZDT1's and DTLZ2's (3 objectives) Pareto fronts from pymoo, each with a
little noise so that no two points tie, and the paper's five-objective vehicle front
(`data/paper_5obj_front.csv`: the first front of `mfde optimize --preset paper-5obj`,
seed 1). Each front is written as a CSV and given to `mfde decide --front FILE --json`;
the chosen row is compared with what pymoo chooses on the same array. The relations
tested are the ones docs/DECIDE.md states:

- pseudo-weights: pymoo's `PseudoWeights(w)` with weights summing to 1 chooses what we
  choose; we scale the target to sum 1, so ours with `c * w` is pymoo's with `w`;
- knee: pymoo's `HighTradeoffPoints` on the normalised front returns a set of outliers
  (or None); our knee is the point of largest trade-off `mu` over pymoo's own
  neighbourhoods (its `NeighborFinder`), so it is in pymoo's set whenever pymoo
  returns one, and its score is that `mu`;
- asf: pymoo's `ASF` divides by its weights and takes the utopian point as given; on
  the normalised front, with the normalised reference as the utopian point and the
  weights `1 / w`, it chooses what our `asf` chooses with weights `w` (ours adds an
  augmentation of 1e-6 times the sum, which only breaks ties of the maximum).

Needs the `mfde` binary: $MFDE_BIN, else target/debug/mfde (built by `cargo test` or
`cargo build -p mfde-cli`), and pymoo 0.6.2 (tests/requirements.txt). A missing binary
or package fails the tests; nothing is skipped.
"""

import csv
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from pymoo.core.decision_making import NeighborFinder
from pymoo.decomposition.asf import ASF
from pymoo.mcdm.high_tradeoff import HighTradeoffPoints
from pymoo.mcdm.pseudo_weights import PseudoWeights
from pymoo.problems import get_problem
from pymoo.util.ref_dirs import get_reference_directions

ROOT = Path(__file__).resolve().parents[2]
VEHICLE_FRONT = Path(__file__).resolve().parent / "data" / "paper_5obj_front.csv"
VEHICLE_OBJECTIVES = ["peak_acc_seat", "peak_v_1", "peak_v_2", "peak_d_1", "peak_d_2"]


@pytest.fixture(scope="module")
def mfde():
    path = Path(os.environ.get("MFDE_BIN", ROOT / "target" / "debug" / "mfde"))
    if not path.is_file():
        pytest.fail(f"{path} does not exist: run `cargo build -p mfde-cli` or set MFDE_BIN")
    return str(path)


def noisy(F, seed):
    rng = np.random.default_rng(seed)
    return F + rng.normal(scale=1e-3, size=F.shape)


def vehicle_front():
    with open(VEHICLE_FRONT, newline="") as f:
        rows = list(csv.DictReader(f))
    return np.array([[float(r[name]) for name in VEHICLE_OBJECTIVES] for r in rows])


FRONTS = {
    "zdt1": lambda: noisy(get_problem("zdt1").pareto_front(n_pareto_points=60), 1),
    "dtlz2": lambda: noisy(
        get_problem("dtlz2").pareto_front(
            get_reference_directions("das-dennis", 3, n_partitions=12)
        ),
        2,
    ),
    "vehicle": vehicle_front,
}


@pytest.fixture(scope="module", params=sorted(FRONTS))
def front(request, tmp_path_factory):
    """(name, F, the CSV file holding F)."""
    F = FRONTS[request.param]()
    path = tmp_path_factory.mktemp(request.param) / "front.csv"
    names = [f"f{k + 1}" for k in range(F.shape[1])]
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(names)
        # repr: every digit, so that mfde reads the array pymoo sees.
        writer.writerows([[repr(float(v)) for v in row] for row in F])
    return request.param, F, str(path)


def decide(mfde, path, *args):
    output = subprocess.run(
        [mfde, "decide", "--front", path, "--json", *args],
        capture_output=True,
        text=True,
        check=False,
    )
    assert output.returncode == 0, output.stderr
    return json.loads(output.stdout)


def listed(values):
    return ",".join(repr(float(v)) for v in values)


def normalised(F):
    ideal, nadir = F.min(axis=0), F.max(axis=0)
    return (F - ideal) / (nadir - ideal), ideal, nadir


def target_weights(m, count=5, seed=3):
    rng = np.random.default_rng(seed)
    return [np.full(m, 1.0 / m), *rng.dirichlet(np.ones(m), size=count - 1)]


def test_pseudo_weights_choose_what_pymoo_chooses(mfde, front):
    name, F, path = front
    for w in target_weights(F.shape[1]):
        ours = decide(mfde, path, "--method", "pseudo-weights", "--weights", listed(w))
        theirs = PseudoWeights(w).do(F)
        assert ours["row"] == theirs, f"{name}, weights {w}"
        # Ours scales the target to sum 1: three times the weights choose the same.
        scaled = decide(mfde, path, "--method", "pseudo-weights", "--weights", listed(3 * w))
        assert scaled["row"] == theirs, f"{name}, weights 3 * {w}"
        # The score is the L1 distance of the chosen pseudo-weights to the target.
        _, pseudo = PseudoWeights(w).do(F, return_pseudo_weights=True)
        distance = np.abs(pseudo[theirs] - w).sum()
        assert ours["score"] == pytest.approx(distance, rel=1e-9, abs=1e-12)


def pymoo_tradeoffs(N):
    """pymoo's HighTradeoffPoints `mu`, computed with pymoo's own NeighborFinder."""
    finder = NeighborFinder(N, epsilon=0.125, n_min_neigbors="auto", consider_2d=False)
    mu = np.full(len(N), -np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        for i in range(len(N)):
            diff = N[finder.find(i)] - N[i]
            sacrifice = np.maximum(0, diff).sum(axis=1)
            gain = np.maximum(0, -diff).sum(axis=1)
            mu[i] = np.nanmin(sacrifice / gain)
    return mu


def test_the_knee_is_the_largest_pymoo_tradeoff_and_in_pymoos_set(mfde, front):
    name, F, path = front
    ours = decide(mfde, path, "--method", "knee")
    N, ideal, nadir = normalised(F)
    mu = pymoo_tradeoffs(N)
    assert ours["row"] == int(np.argmax(mu)), name
    assert ours["score"] == pytest.approx(mu.max(), rel=1e-9)
    chosen = HighTradeoffPoints(zero_to_one=True, ideal=ideal, nadir=nadir).do(F)
    if chosen is not None:
        assert ours["row"] in set(chosen.tolist()), f"{name}: {chosen}"


def test_the_knee_of_a_sharp_front_is_pymoos_single_outlier(mfde, tmp_path):
    # A front with one pronounced knee: pymoo's outlier test returns exactly it.
    t = np.linspace(0.0, 1.0, 41)
    F = np.column_stack([t, (1.0 - t) ** 8])
    F = noisy(F, 4)
    path = tmp_path / "front.csv"
    np.savetxt(path, F, delimiter=",", header="f1,f2", comments="", fmt="%.17g")
    chosen = HighTradeoffPoints(zero_to_one=True, ideal=F.min(0), nadir=F.max(0)).do(F)
    assert chosen is not None and len(chosen) >= 1
    ours = decide(mfde, str(path), "--method", "knee")
    assert ours["row"] in set(chosen.tolist())


def test_asf_with_weights_w_is_pymoos_asf_with_weights_one_over_w(mfde, front):
    name, F, path = front
    N, ideal, nadir = normalised(F)
    m = F.shape[1]
    rng = np.random.default_rng(5)
    references = [ideal, ideal + 0.3 * (nadir - ideal), F[len(F) // 2]]
    for reference in references:
        for w in [np.ones(m), rng.uniform(0.2, 2.0, size=m)]:
            ours = decide(
                mfde,
                path,
                "--method",
                "asf",
                "--reference",
                listed(reference),
                "--weights",
                listed(w),
            )
            r = (reference - ideal) / (nadir - ideal)
            theirs = ASF().do(N, weights=1.0 / w, utopian_point=r)
            assert ours["row"] == int(np.argmin(theirs)), f"{name}, r {reference}, w {w}"
            augmentation = 1e-6 * (N[ours["row"]] - r).sum()
            assert ours["score"] == pytest.approx(theirs.min() + augmentation, rel=1e-9, abs=1e-12)
