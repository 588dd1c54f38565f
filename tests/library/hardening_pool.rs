//! The evaluation pool when evaluations fail at random: `fault_time` is a per-job input,
//! and a seeded random subset of the jobs gets a fault time inside the run. Exactly
//! those jobs must fail, each with the FMU's message naming its own fault time; every
//! other job must equal its result from a one-thread pool that never saw a failure, and
//! the same pool must keep giving the same answers batch after batch.

use mfde_test_support as common;

use mfde::experiment::pool::{Aggregate, Evaluator, FmuPool, Plan, Probe, Settable};
use mfde::fmi::Fmu;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const JOBS: usize = 120;
const STOP_TIME: f64 = 0.5;

fn plan(fmu: &Fmu) -> Plan {
    let model = fmu.model_description();
    Plan {
        fixed: vec![],
        inputs: ["k_ss", "c_ss", "r", "road_seed", "fault_time"]
            .iter()
            .map(|n| Settable::parameter(model, n).expect("parameter"))
            .collect(),
        // A stepped aggregate makes the master step, so faults hit mid-run.
        probes: vec![
            Probe::output(model, "peak_acc_seat", Aggregate::Fmu).expect("output"),
            Probe::output(model, "d_1", Aggregate::Rms).expect("output"),
        ],
        start_time: 0.0,
        stop_time: STOP_TIME,
        step: 1e-3,
    }
}

/// Random designs; a random third of them get a fault time inside the run.
fn jobs() -> (Vec<Vec<f64>>, Vec<bool>) {
    let mut rng = ChaCha8Rng::from_seed([7; 32]);
    (0..JOBS)
        .map(|_| {
            let fails = rng.random_bool(1.0 / 3.0);
            let fault_time = if fails {
                rng.random_range(0.0..STOP_TIME)
            } else {
                -1.0
            };
            let job = vec![
                rng.random_range(50_000.0..150_000.0),
                rng.random_range(1_000.0..4_000.0),
                rng.random_range(0.0..0.5),
                f64::from(rng.random_range(1..1000)),
                fault_time,
            ];
            (job, fails)
        })
        .unzip()
}

#[test]
fn exactly_the_faulty_evaluations_fail_and_the_others_equal_serial_results() {
    let fmu = Fmu::open(&common::vehicle_fmu()).expect("open");
    let (jobs, fails) = jobs();
    let failing = fails.iter().filter(|f| **f).count();
    assert!(
        failing > 10 && failing < JOBS - 10,
        "{failing} of {JOBS} fail"
    );

    // The reference: each healthy job alone on one thread, no failure anywhere.
    let serial = FmuPool::new(&fmu, plan(&fmu), 1).expect("pool");
    let healthy: Vec<Vec<f64>> = jobs
        .iter()
        .zip(&fails)
        .filter(|(_, f)| !**f)
        .map(|(j, _)| j.clone())
        .collect();
    let expected: Vec<Vec<f64>> = serial
        .evaluate(&healthy)
        .into_iter()
        .map(|r| r.expect("a job without a fault time succeeds"))
        .collect();

    let pool = FmuPool::new(&fmu, plan(&fmu), 4).expect("pool");
    assert_eq!(pool.threads(), 4);
    for batch in 0..3 {
        let results = pool.evaluate(&jobs);
        assert_eq!(results.len(), JOBS);
        let mut healthy_results = Vec::new();
        for (index, (result, job)) in results.iter().zip(&jobs).enumerate() {
            match (result, fails[index]) {
                (Err(error), true) => {
                    let fault_time = format!("fault_time = {} s", job[4]);
                    assert!(
                        error.message.contains("injected fault")
                            && error.message.contains(&fault_time),
                        "batch {batch}, job {index}: {}",
                        error.message
                    );
                }
                (Ok(values), false) => healthy_results.push(values.clone()),
                (result, fails) => {
                    panic!("batch {batch}, job {index} (fault: {fails}): {result:?}")
                }
            }
        }
        assert_eq!(healthy_results, expected, "batch {batch}");
    }
}
