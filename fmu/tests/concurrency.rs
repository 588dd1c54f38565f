//! 16 instances of the built cdylib stepped from 4 threads must produce, bit for bit,
//! what stepping them one after the other produces. The FMI standard allows different
//! instances on different threads and one instance on several threads as long as the
//! calls do not overlap; both are exercised: any thread takes the next step of any
//! instance, so an instance's steps wander between threads.
// It drives the FMU through its raw C ABI, which takes unsafe calls.
#![allow(unsafe_code)]

#[path = "support/cabi.rs"]
mod cabi;
#[path = "support/misuse_matrix.rs"]
mod misuse_matrix;
#[path = "support/recorder.rs"]
mod recorder;

use cabi::api;
use misuse_matrix::{Instance, OK};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use vehicle5dof::model_description::vr;

const INSTANCES: usize = 16;
const THREADS: usize = 4;
const STEPS: usize = 1000;
const STEP_SIZE: f64 = 0.005;
const RECORDED: [u32; 5] = [
    vr::ACC_SEAT,
    vr::Z_C,
    vr::D_1,
    vr::PEAK_ACC_SEAT,
    vr::RMS_V_2,
];

/// An instance with its trajectory so far: the recorded outputs' bits after each step.
struct Run {
    instance: Instance,
    steps_done: usize,
    trajectory: Vec<u64>,
}

// The standard allows an instance to move between threads between calls; the mutex
// around each `Run` keeps its calls from overlapping.
unsafe impl Send for Run {}

/// Instance `index` with its own design and road seed, initialized at t = 0.
fn start(index: usize) -> Run {
    let instance = Instance::new();
    let c = instance.c;
    let s = index as f64 / INSTANCES as f64;
    let design = [
        (vr::K_SS, 50_000.0 + 100_000.0 * s),
        (vr::C_SS, 1_000.0 + 3_000.0 * (1.0 - s)),
        (vr::R, 0.5 * s),
    ];
    let (refs, values): (Vec<u32>, Vec<f64>) = design.into_iter().unzip();
    let seed = index as i32 + 1;
    unsafe {
        assert_eq!((api().fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(
            (api().fmi2SetReal)(c, refs.as_ptr(), refs.len(), values.as_ptr()),
            OK,
            "{}",
            instance.recorder.last_error()
        );
        assert_eq!((api().fmi2SetInteger)(c, &vr::ROAD_SEED, 1, &seed), OK);
        assert_eq!((api().fmi2EnterInitializationMode)(c), OK);
        assert_eq!((api().fmi2ExitInitializationMode)(c), OK);
    }
    Run {
        instance,
        steps_done: 0,
        trajectory: Vec::with_capacity(STEPS * RECORDED.len()),
    }
}

impl Run {
    fn step(&mut self) {
        let c = self.instance.c;
        let time = self.steps_done as f64 * STEP_SIZE;
        let mut values = [0.0; RECORDED.len()];
        unsafe {
            assert_eq!(
                (api().fmi2DoStep)(c, time, STEP_SIZE, 1),
                OK,
                "{}",
                self.instance.recorder.last_error()
            );
            assert_eq!(
                (api().fmi2GetReal)(c, RECORDED.as_ptr(), RECORDED.len(), values.as_mut_ptr()),
                OK
            );
        }
        self.steps_done += 1;
        self.trajectory.extend(values.map(f64::to_bits));
    }
}

fn serial() -> Vec<Vec<u64>> {
    (0..INSTANCES)
        .map(|index| {
            let mut run = start(index);
            (0..STEPS).for_each(|_| run.step());
            run.trajectory
        })
        .collect()
}

/// Task `t` is one step of instance `t % 16`, taken by whichever thread pulls it.
fn parallel() -> Vec<Vec<u64>> {
    let runs: Vec<Mutex<Run>> = (0..INSTANCES).map(|i| Mutex::new(start(i))).collect();
    let next_task = AtomicUsize::new(0);
    std::thread::scope(|scope| {
        for _ in 0..THREADS {
            scope.spawn(|| {
                loop {
                    let task = next_task.fetch_add(1, Ordering::Relaxed);
                    if task >= INSTANCES * STEPS {
                        break;
                    }
                    runs[task % INSTANCES].lock().unwrap().step();
                }
            });
        }
    });
    runs.into_iter()
        .map(|run| {
            let run = run.into_inner().unwrap();
            assert_eq!(run.steps_done, STEPS);
            run.trajectory
        })
        .collect()
}

#[test]
fn sixteen_instances_on_four_threads_match_serial_stepping_bit_for_bit() {
    let expected = serial();
    for (i, trajectory) in expected.iter().enumerate().skip(1) {
        assert_ne!(
            trajectory, &expected[0],
            "instance {i} must differ from instance 0"
        );
    }
    for repetition in 0..3 {
        let actual = parallel();
        for (index, (actual, expected)) in actual.iter().zip(&expected).enumerate() {
            assert!(
                actual == expected,
                "repetition {repetition}: instance {index} differs from its serial run"
            );
        }
    }
}
