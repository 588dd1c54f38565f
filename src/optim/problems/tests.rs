use super::*;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

fn assert_objectives(name: &str, x: &[f64], expected: &[f64]) {
    let problem = Benchmark::by_name(name).expect("registered name");
    assert_eq!(x.len(), problem.bounds().len(), "{name}: variable count");
    let f = problem.objectives(x);
    assert_eq!(f.len(), expected.len(), "{name}: objective count");
    for (got, want) in f.iter().zip(expected) {
        assert!(
            close(*got, *want),
            "{name}: got {f:?}, pymoo gives {expected:?}"
        );
    }
}

/// Values computed by pymoo 0.6.2 (`get_problem(name).evaluate(x)`) at random points.
#[test]
#[allow(
    clippy::approx_constant,
    reason = "a random coordinate happens to be 0.318"
)]
fn objectives_match_pymoo_at_random_points() {
    #[rustfmt::skip]
    let cases: [(&str, &[f64], &[f64]); 8] = [
        ("zdt1", &[0.086, 0.237, 0.801, 0.582, 0.094, 0.433, 0.479, 0.16, 0.735, 0.114, 0.391, 0.517, 0.431, 0.587, 0.738, 0.956, 0.284, 0.649, 0.696, 0.293, 0.001, 0.973, 0.298, 0.314, 0.892, 0.585, 0.471, 0.773, 0.03, 0.707], &[0.086, 4.731098919891017]),
        ("zdt2", &[0.374, 0.091, 0.661, 0.931, 0.207, 0.63, 0.298, 0.742, 0.722, 0.219, 0.83, 0.658, 0.683, 0.82, 0.429, 0.759, 0.878, 0.102, 0.85, 0.394, 0.48, 0.146, 0.698, 0.292, 0.871, 0.275, 0.562, 0.4, 0.613, 0.197], &[0.374, 5.766949847628019]),
        ("zdt3", &[0.18, 0.747, 0.752, 0.567, 0.921, 0.206, 0.851, 0.169, 0.964, 0.624, 0.607, 0.971, 0.787, 0.79, 0.054, 0.369, 0.085, 0.194, 0.214, 0.859, 0.127, 0.297, 0.493, 0.849, 0.965, 0.708, 0.214, 0.545, 0.706, 0.052], &[0.18, 4.946412065138908]),
        ("zdt4", &[0.68, -1.3200000000000003, 0.8999999999999995, 1.7000000000000002, 1.6900000000000004, 0.23000000000000043, 0.5500000000000007, -3.02, -0.04999999999999982, -3.75], &[0.68, 125.73020351694377]),
        ("zdt6", &[0.481, 0.536, 0.774, 0.394, 0.02, 0.528, 0.205, 0.741, 0.389, 0.38], &[0.9997291051871687, 8.213329929415355]),
        ("dtlz1", &[0.909, 0.393, 0.349, 0.348, 0.481, 0.093, 0.547], &[123.6683238672178, 191.00934500610992, 31.502384892709365]),
        ("dtlz2", &[0.921, 0.563, 0.744, 0.947, 0.842, 0.744, 0.813, 0.82, 0.254, 0.482, 0.343, 0.262], &[0.139505362269437, 0.17026028394281317, 1.764672134425765]),
        ("dtlz2-5", &[0.572, 0.318, 0.619, 0.582, 0.104, 0.442, 0.39, 0.707, 0.088, 0.169, 0.513, 0.405, 0.665, 0.333], &[0.29305594854698835, 0.38026624558252425, 0.7040461849063109, 0.4649950126517379, 1.2195454168597721]),
    ];
    for (name, x, f) in cases {
        assert_objectives(name, x, f);
    }
}

#[test]
fn optimal_decision_vectors_land_on_the_front() {
    // ZDT optimum: x1 free, the rest 0; DTLZ optimum: distance variables 0.5.
    for (name, x1) in [("zdt1", 0.25), ("zdt4", 0.25)] {
        let problem = Benchmark::by_name(name).unwrap();
        let mut x = vec![0.0; problem.bounds().len()];
        x[0] = x1;
        assert_objectives(name, &x, &[0.25, 0.5]);
    }
    let mut x = vec![0.0; 30];
    x[0] = 0.5;
    assert_objectives("zdt2", &x, &[0.5, 0.75]);
    let dtlz1 = Benchmark::by_name("dtlz1").unwrap();
    let f = dtlz1.objectives(&[0.3, 0.6, 0.5, 0.5, 0.5, 0.5, 0.5]);
    assert!(
        close(f.iter().sum(), 0.5),
        "DTLZ1 front is sum f = 0.5, got {f:?}"
    );
    let dtlz2 = Benchmark::by_name("dtlz2-5").unwrap();
    let mut x = vec![0.5; 14];
    x[..4].copy_from_slice(&[0.1, 0.7, 0.3, 0.9]);
    let f = dtlz2.objectives(&x);
    assert!(
        close(f.iter().map(|v| v * v).sum(), 1.0),
        "DTLZ2 front is the unit sphere, got {f:?}"
    );
}

#[test]
fn bounds_and_sizes_follow_pymoo_defaults() {
    let expected = [
        ("zdt1", 30, 2),
        ("zdt2", 30, 2),
        ("zdt3", 30, 2),
        ("zdt4", 10, 2),
        ("zdt6", 10, 2),
        ("dtlz1", 7, 3),
        ("dtlz2", 12, 3),
        ("dtlz2-5", 14, 5),
    ];
    for (name, n_variables, n_objectives) in expected {
        let problem = Benchmark::by_name(name).unwrap();
        assert_eq!(problem.name(), name);
        assert_eq!(problem.bounds().len(), n_variables, "{name}");
        assert_eq!(problem.n_objectives(), n_objectives, "{name}");
        assert_eq!(
            problem.hypervolume_reference().len(),
            n_objectives,
            "{name}"
        );
    }
    let zdt4 = Benchmark::by_name("ZDT4").unwrap();
    assert_eq!(zdt4.bounds()[0], (0.0, 1.0));
    assert!(zdt4.bounds()[1..].iter().all(|b| *b == (-5.0, 5.0)));
    assert_eq!(
        Benchmark::by_name("dtlz1").unwrap().hypervolume_reference(),
        [0.6; 3]
    );
    assert_eq!(
        Benchmark::by_name("zdt6").unwrap().hypervolume_reference(),
        [1.1; 2]
    );
}

#[test]
fn unknown_names_are_rejected_with_the_valid_list() {
    let message = Benchmark::by_name("zdt5").unwrap_err().to_string();
    assert!(message.contains("zdt5"), "{message}");
    for name in NAMES {
        assert!(message.contains(name), "{message} lacks {name}");
    }
}

/// Sizes and sample points checked against pymoo 0.6.2's `pareto_front()`.
#[test]
fn fronts_are_sampled_like_pymoo() {
    let front = |name: &str| Benchmark::by_name(name).unwrap().pareto_front();
    for name in ["zdt1", "zdt2", "zdt3", "zdt4", "zdt6"] {
        assert_eq!(front(name).len(), 100, "{name}");
    }
    assert_eq!(front("dtlz1").len(), 136);
    assert_eq!(front("dtlz2").len(), 136);
    assert_eq!(front("dtlz2-5").len(), 210);
    let samples: [(&str, usize, &[f64]); 5] = [
        ("zdt3", 20, &[0.18222878, 0.6696520708602864]),
        ("zdt3", 57, &[0.4491906904894737, -0.11926240871726884]),
        ("zdt6", 50, &[0.6440201074333334, 0.5852381012215577]),
        ("dtlz1", 10, &[0.0, 0.3333333333333333, 0.16666666666666666]),
        ("dtlz2", 70, &[0.4472135954999579, 0.0, 0.8944271909999159]),
    ];
    for (name, index, point) in samples {
        let got = &front(name)[index];
        assert!(
            got.iter().zip(point).all(|(a, b)| close(*a, *b)),
            "{name}[{index}]: got {got:?}, pymoo gives {point:?}"
        );
    }
}

#[test]
fn front_samples_lie_on_the_analytic_fronts() {
    let front = |name: &str| Benchmark::by_name(name).unwrap().pareto_front();
    assert!(front("zdt1").iter().all(|p| close(p[1], 1.0 - p[0].sqrt())));
    assert!(front("zdt2").iter().all(|p| close(p[1], 1.0 - p[0] * p[0])));
    assert!(front("zdt6").iter().all(|p| close(p[1], 1.0 - p[0] * p[0])));
    assert!(front("dtlz1").iter().all(|p| close(p.iter().sum(), 0.5)));
    for name in ["dtlz2", "dtlz2-5"] {
        assert!(
            front(name)
                .iter()
                .all(|p| close(p.iter().map(|v| v * v).sum(), 1.0))
        );
    }
    // Every ZDT3 sample is reachable: its f1 is the f1 of x1 with g = 1.
    let zdt3 = Benchmark::by_name("zdt3").unwrap();
    for p in front("zdt3") {
        let mut x = vec![0.0; 30];
        x[0] = p[0];
        assert!(close(zdt3.objectives(&x)[1], p[1]));
    }
}

#[test]
fn das_dennis_points_cover_the_simplex() {
    let points = das_dennis(4, 3);
    assert_eq!(points.len(), 15);
    assert!(points.iter().all(|p| close(p.iter().sum(), 1.0)));
    assert_eq!(points[0], [0.0, 0.0, 1.0]);
    assert_eq!(points[14], [1.0, 0.0, 0.0]);
}

/// Problem, decision vector, objectives, constraints, feasible.
type ConstrainedCase = (&'static str, &'static [f64], [f64; 2], &'static [f64], bool);

/// Objectives, constraints and feasibility computed by pymoo 0.6.2
/// (`get_problem(name).evaluate(X, return_values_of=["F", "G"])`, feasible when every
/// `G <= 0`) at hand-picked points, feasible and infeasible.
#[test]
fn constrained_problems_match_pymoo() {
    #[rustfmt::skip]
    let cases: [ConstrainedCase; 13] = [
        ("bnh", &[1.2, 0.7], [7.72, 32.93], &[-0.40280000000000005, -6.7831168831168815], true),
        ("bnh", &[4.5, 2.9], [114.64, 4.66], &[-0.6536, -5.111688311688311], true),
        ("bnh", &[0.1, 2.95], [34.85, 28.212500000000006], &[0.3085000000000002, -11.702922077922077], false),
        ("srn", &[-2.5, 7.0], [58.25, -58.5], &[-169.75, -13.5], true),
        ("srn", &[15.0, 10.0], [252.0, 54.0], &[100.0, -5.0], false),
        ("srn", &[-10.0, 0.5], [146.25, -90.25], &[-124.75, -1.5], true),
        ("tnk", &[0.8, 0.6], [0.8, 0.6], &[-0.06438784522453, -0.7999999999999999], true),
        ("tnk", &[0.3, 0.4], [0.3, 0.4], &[0.6856121547754701, -0.9], false),
        ("tnk", &[1.05, 0.1], [1.05, 0.1], &[-0.10734538284549335, -0.07499999999999984], true),
        ("osy", &[5.0, 1.0, 3.0, 0.0, 5.0, 0.0], [-262.0, 60.0], &[-2.0, -0.0, -3.0, -0.0, -1.0, -0.0], true),
        ("osy", &[2.0, 3.0, 2.5, 1.0, 2.0, 4.0], [-13.25, 40.25], &[-1.5, -0.16666666666666666, -0.5, -4.5, -0.6875, -0.25], true),
        ("osy", &[0.5, 1.5, 1.0, 0.0, 1.0, 0.0], [-72.5, 4.5], &[-0.0, -0.6666666666666666, -0.5, -3.0, -0.0, -0.0], true),
        ("osy", &[0.2, 0.3, 4.0, 5.0, 3.0, 6.0], [-97.89, 86.13], &[0.75, -0.9166666666666666, -0.95, -1.35, 0.5, -0.5], false),
    ];
    for (name, x, f, g, feasible) in cases {
        let problem = Benchmark::by_name(name).unwrap();
        assert_eq!(problem.n_constraints(), g.len(), "{name}");
        let e = problem.evaluation(x);
        let matches = |got: &[f64], want: &[f64]| {
            got.len() == want.len() && got.iter().zip(want).all(|(a, b)| close(*a, *b))
        };
        assert!(matches(&e.objectives, &f), "{name} {x:?}: f {e:?}");
        assert!(matches(&e.constraints, g), "{name} {x:?}: g {e:?}");
        assert_eq!(
            e.constraints.iter().all(|v| *v <= 0.0),
            feasible,
            "{name} {x:?}"
        );
        let individual = crate::optim::population::Individual::evaluated(x.to_vec(), Ok(e));
        assert_eq!(individual.is_feasible(), feasible, "{name} {x:?}");
        assert_eq!(individual.violation > 0.0, !feasible);
    }
    // The total violation of BNH's infeasible point is its one positive g.
    let bnh = Benchmark::by_name("bnh").unwrap();
    let violated =
        crate::optim::population::total_violation(&bnh.evaluation(&[0.1, 2.95]).constraints);
    assert!(close(violated, 0.3085000000000002));
}

#[test]
fn constrained_problems_have_pymoo_bounds_and_feasible_fronts() {
    let bounds = |name: &str| Benchmark::by_name(name).unwrap().bounds().to_vec();
    assert_eq!(bounds("bnh"), [(0.0, 5.0), (0.0, 3.0)]);
    assert_eq!(bounds("srn"), [(-20.0, 20.0); 2]);
    assert_eq!(
        bounds("tnk"),
        [(0.0, std::f64::consts::PI), (1e-30, std::f64::consts::PI)]
    );
    assert_eq!(
        bounds("osy"),
        [
            (0.0, 10.0),
            (0.0, 10.0),
            (1.0, 5.0),
            (0.0, 6.0),
            (1.0, 5.0),
            (0.0, 10.0)
        ]
    );
    for name in ["zdt1", "dtlz2"] {
        assert_eq!(Benchmark::by_name(name).unwrap().n_constraints(), 0);
    }
    // pymoo's pareto_front() of BNH and SRN at indices 0, 50 and 99.
    let front = |name: &str| Benchmark::by_name(name).unwrap().pareto_front();
    let samples: [(&str, usize, [f64; 2]); 6] = [
        ("bnh", 0, [0.0, 50.0]),
        ("bnh", 50, [51.01520253035404, 12.248750127538008]),
        ("bnh", 99, [136.0, 4.0]),
        ("srn", 0, [24.5, -24.75]),
        ("srn", 50, [81.65049587797165, -81.90049587797165]),
        ("srn", 99, [212.41961604000002, -212.66961604000002]),
    ];
    for (name, index, point) in samples {
        let got = &front(name)[index];
        assert!(
            got.iter().zip(point).all(|(a, b)| close(*a, b)),
            "{name}[{index}] {got:?}"
        );
    }
    // TNK's and OSY's sampled fronts span the ranges of pymoo's published fronts and
    // lie inside the reference points.
    for (name, lo, hi) in [
        ("tnk", [0.0417, 0.0417], [1.0385, 1.0385]),
        ("osy", [-274.0, 4.0], [-42.0, 76.0]),
    ] {
        let front = front(name);
        let reference = Benchmark::by_name(name).unwrap().hypervolume_reference();
        for k in 0..2 {
            let min = front.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
            let max = front.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max);
            assert!(
                (min - lo[k]).abs() < 2e-3 * lo[k].abs().max(1.0),
                "{name} f{k} min {min}"
            );
            assert!(
                (max - hi[k]).abs() < 2e-3 * hi[k].abs().max(1.0),
                "{name} f{k} max {max}"
            );
            assert!(max < reference[k], "{name}");
        }
    }
    // Every front sample of a constrained problem is the image of a feasible design:
    // TNK's are the designs themselves.
    let tnk = Benchmark::by_name("tnk").unwrap();
    for p in front("tnk") {
        let g = tnk.evaluation(&p).constraints;
        assert!(g.iter().all(|v| *v <= 1e-12), "{p:?}: {g:?}");
    }
}
