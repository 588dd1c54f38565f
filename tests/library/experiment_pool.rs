//! The evaluation pool on the real vehicle FMU: thread-count independence, stepped
//! aggregates against the FMU's own, time series, per-job overrides and failures, rmse
//! and mae against reference samples.

use std::sync::Arc;

use mfde_test_support as common;

use mfde::experiment::pool::{Aggregate, FmuPool, Plan, Probe, Settable};
use mfde::fmi::Fmu;

fn plan(fmu: &Fmu, probes: &[(&str, Aggregate)], extra: &[(&str, f64)]) -> Plan {
    let model = fmu.model_description();
    Plan {
        fixed: extra
            .iter()
            .map(|(n, v)| (Settable::parameter(model, n).expect("parameter"), *v))
            .collect(),
        inputs: ["k_ss", "c_ss", "road_seed"]
            .iter()
            .map(|n| Settable::parameter(model, n).expect("parameter"))
            .collect(),
        probes: probes
            .iter()
            .map(|(n, a)| Probe::output(model, n, *a).expect("output"))
            .collect(),
        start_time: 0.0,
        stop_time: 2.0,
        step: 1e-3,
    }
}

fn jobs(n: usize) -> Vec<Vec<f64>> {
    (0..n)
        .map(|i| {
            let u = i as f64 / n as f64;
            vec![
                50_000.0 + 1e5 * u,
                1000.0 + 3000.0 * (1.0 - u),
                (i % 3 + 1) as f64,
            ]
        })
        .collect()
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let fmu = Fmu::open(&common::vehicle_fmu()).expect("open");
    let probes = [
        ("peak_acc_seat", Aggregate::Fmu),
        ("peak_v_1", Aggregate::Fmu),
    ];
    let one = FmuPool::new(&fmu, plan(&fmu, &probes, &[]), 1).expect("pool");
    let two = FmuPool::new(&fmu, plan(&fmu, &probes, &[]), 2).expect("pool");
    let batch = jobs(37);
    let a = one.evaluate_jobs(&batch);
    let b = two.evaluate_jobs(&batch);
    assert_eq!(a, b);
    // The same job twice on a reused instance gives the same bits (reset works).
    assert_eq!(one.evaluate_jobs(&batch[..1]), a[..1].to_vec());
    let values = a[0].as_ref().expect("evaluates");
    assert!(
        values.iter().all(|v| v.is_finite() && *v > 0.0),
        "{values:?}"
    );
    // Different seeds give different roads, so different peaks.
    assert_ne!(a[0], a[1]);
}

#[test]
fn stepped_aggregates_agree_with_the_series_and_the_fmu() {
    let fmu = Fmu::open(&common::vehicle_fmu()).expect("open");
    let probes = [
        ("acc_seat", Aggregate::Peak),
        ("acc_seat", Aggregate::Rms),
        ("acc_seat", Aggregate::Min),
        ("acc_seat", Aggregate::Max),
        ("peak_acc_seat", Aggregate::Final),
        ("peak_acc_seat", Aggregate::Fmu),
    ];
    let pool = FmuPool::new(&fmu, plan(&fmu, &probes, &[]), 2).expect("pool");
    let batch = jobs(3);
    let aggregates = pool.evaluate_jobs(&batch);
    let series = pool.time_series(&batch);
    for (aggregate, series) in aggregates.iter().zip(&series) {
        let a = aggregate.as_ref().expect("evaluates");
        let s = series.as_ref().expect("records");
        assert_eq!(s.time.len(), 2001);
        assert_eq!(s.time[2000], 2.0);
        let acc = &s.values[0];
        let peak = acc.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let rms = (acc.iter().map(|v| v * v).sum::<f64>() / acc.len() as f64).sqrt();
        assert_eq!(a[0], peak);
        assert!((a[1] - rms).abs() <= 1e-12 * rms, "{} vs {rms}", a[1]);
        assert_eq!(a[2], acc.iter().cloned().fold(f64::INFINITY, f64::min));
        assert_eq!(a[3], acc.iter().cloned().fold(f64::NEG_INFINITY, f64::max));
        // The FMU's running peak covers its internal steps, so it is at least the
        // master's peak over the communication points; read at the end it is the same
        // value however the master stepped.
        assert!(a[4] >= peak - 1e-12, "{} < {peak}", a[4]);
        assert_eq!(a[4], a[5]);
        assert_eq!(*s.values[4].last().expect("samples"), a[4]);
    }
}

#[test]
fn a_failing_job_reports_the_fmu_message_and_the_next_job_runs() {
    let fmu = Fmu::open(&common::vehicle_fmu()).expect("open");
    let model = fmu.model_description();
    let probes = [("peak_acc_seat", Aggregate::Fmu)];
    let mut p = plan(&fmu, &probes, &[]);
    p.inputs
        .push(Settable::parameter(model, "fault_time").expect("parameter"));
    let pool = FmuPool::new(&fmu, p, 2).expect("pool");
    let mut batch = jobs(4);
    for (i, job) in batch.iter_mut().enumerate() {
        job.push(if i % 2 == 0 { -1.0 } else { 1.0 });
    }
    let results = pool.evaluate_jobs(&batch);
    assert!(results[0].is_ok() && results[2].is_ok(), "{results:?}");
    for failed in [&results[1], &results[3]] {
        let message = &failed.as_ref().expect_err("fault injected").message;
        assert!(message.contains("fmi2DoStep"), "{message}");
    }
    // A job with the wrong number of values fails alone.
    let results = pool.evaluate_jobs(&[vec![1.0], batch[0].clone()]);
    assert!(results[0].is_err());
    assert!(results[1].is_ok());
}

#[test]
fn rmse_and_mae_compare_the_output_with_the_reference_at_every_point() {
    let fmu = Fmu::open(&common::vehicle_fmu()).expect("open");
    let batch = jobs(2);
    // The first job's own response, shifted, as the reference; the second job's differs.
    let reference: Arc<[f64]> = simulated_d_1(&fmu, &batch[0])
        .iter()
        .map(|v| v + 1e-4)
        .collect();
    let mut p = plan(
        &fmu,
        &[("d_1", Aggregate::Rmse), ("d_1", Aggregate::Mae)],
        &[],
    );
    for probe in &mut p.probes {
        probe.reference_samples = Some(Arc::clone(&reference));
    }
    let pool = FmuPool::new(&fmu, p, 2).expect("pool");
    let values = pool.evaluate_jobs(&batch);
    let first = values[0].as_ref().expect("evaluates");
    // Off by 1e-4 everywhere: both errors are 1e-4, up to round-off.
    assert!(
        (first[0] - 1e-4).abs() < 1e-12 && (first[1] - 1e-4).abs() < 1e-12,
        "{first:?}"
    );
    let second = values[1].as_ref().expect("evaluates");
    let other = simulated_d_1(&fmu, &batch[1]);
    let n = other.len() as f64;
    let errors = other.iter().zip(reference.iter()).map(|(y, r)| y - r);
    let rmse = (errors.clone().map(|e| e * e).sum::<f64>() / n).sqrt();
    let mae = errors.map(f64::abs).sum::<f64>() / n;
    assert!(
        (second[0] - rmse).abs() <= 1e-12 * rmse,
        "{} vs {rmse}",
        second[0]
    );
    assert!(
        (second[1] - mae).abs() <= 1e-12 * mae,
        "{} vs {mae}",
        second[1]
    );
    assert!(second[0] >= second[1] && second[1] > 1e-4, "{second:?}");
}

/// The front suspension travel of `job` at every communication point.
fn simulated_d_1(fmu: &Fmu, job: &[f64]) -> Vec<f64> {
    let pool = FmuPool::new(fmu, plan(fmu, &[("d_1", Aggregate::Final)], &[]), 1).expect("pool");
    let mut series = pool.time_series(&[job.to_vec()]);
    series.remove(0).expect("records").values.remove(0)
}

#[test]
fn a_plan_refuses_reference_samples_that_do_not_fit_its_probes() {
    let fmu = Fmu::open(&common::vehicle_fmu()).expect("open");
    let message = |aggregate, samples: Option<usize>| {
        let mut p = plan(&fmu, &[("d_1", aggregate)], &[]);
        p.probes[0].reference_samples = samples.map(|n| vec![0.0; n].into());
        FmuPool::new(&fmu, p, 1).expect_err("refused").to_string()
    };
    let points = mfde::experiment::pool::communication_points(0.0, 2.0, 1e-3).count();
    assert_eq!(points, 2001);
    assert!(message(Aggregate::Rmse, None).contains("has no reference samples"));
    assert!(message(Aggregate::Peak, Some(points)).contains("takes no reference samples"));
    let err = message(Aggregate::Mae, Some(10));
    assert!(
        err.contains("10 reference samples for 2001 communication points"),
        "{err}"
    );
    assert!(err.contains("output `d_1`"), "{err}");
}

#[test]
fn a_plan_from_a_later_start_time_runs_the_interval_mfde_simulate_runs() {
    use mfde::fmi::simulation::{SimulationSettings, simulate};
    let fmu = Fmu::open(&common::vehicle_fmu()).expect("open");
    let model = fmu.model_description();
    let series_from = |start_time: f64| {
        let plan = Plan {
            fixed: vec![],
            inputs: vec![],
            probes: vec![Probe::output(model, "d_1", Aggregate::Final).expect("output")],
            start_time,
            stop_time: 1.5,
            step: 0.01,
        };
        let pool = FmuPool::new(&fmu, plan, 1).expect("pool");
        pool.time_series(&[Vec::new()]).remove(0).expect("records")
    };
    let later = series_from(1.0);
    assert_eq!(later.time.len(), 51);
    assert_eq!((later.time[0], later.time[50]), (1.0, 1.5));
    let settings = SimulationSettings {
        start_time: Some(1.0),
        stop_time: Some(1.5),
        output_interval: Some(0.01),
        output_variables: Some(vec!["d_1".to_owned()]),
        ..Default::default()
    };
    let simulated = simulate(&fmu, &settings).expect("simulates");
    assert_eq!(simulated.time, later.time);
    // Bit for bit: the same FMU over the same interval on the same grid.
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&simulated.real), bits(&later.values[0]));
    // The interval matters: the road under the wheels is a function of the absolute
    // time, so the same half second from 0 is another response.
    let from_zero = series_from(0.0);
    assert_eq!(from_zero.time[0], 0.0);
    assert_ne!(bits(&from_zero.values[0][..51]), bits(&later.values[0]));
}

#[test]
fn a_plan_refuses_a_stop_time_not_after_its_start_time() {
    let fmu = Fmu::open(&common::vehicle_fmu()).expect("open");
    let mut p = plan(&fmu, &[("d_1", Aggregate::Peak)], &[]);
    p.start_time = 2.0;
    let err = FmuPool::new(&fmu, p, 1).expect_err("refused").to_string();
    assert!(
        err.contains("start_time 2, stop_time 2") && err.contains("stop_time > start_time"),
        "{err}"
    );
}
