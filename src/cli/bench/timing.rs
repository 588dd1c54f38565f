//! Medians of repeated timings: a shared machine makes single timings meaningless.

use serde::Serialize;
use std::time::Instant;

/// One figure measured `samples.len()` times; the figure is the median.
#[derive(Clone, Debug, Serialize)]
pub struct Measured {
    pub median: f64,
    pub min: f64,
    pub max: f64,
    pub samples: Vec<f64>,
}

impl Measured {
    /// The median (the upper one for an even count) and the range of `samples`.
    pub fn from_samples(mut samples: Vec<f64>) -> Measured {
        assert!(
            !samples.is_empty(),
            "a measurement needs at least one sample"
        );
        samples.sort_by(f64::total_cmp);
        Measured {
            median: samples[samples.len() / 2],
            min: samples[0],
            max: samples[samples.len() - 1],
            samples,
        }
    }
}

/// Runs `work` `repetitions` times; each sample is the wall time of one run in seconds
/// divided by `per` (e.g. the number of evaluations in the run).
pub fn repeat<E>(
    repetitions: usize,
    per: f64,
    mut work: impl FnMut() -> Result<(), E>,
) -> Result<Measured, E> {
    let mut samples = Vec::with_capacity(repetitions);
    for _ in 0..repetitions.max(1) {
        let start = Instant::now();
        work()?;
        samples.push(start.elapsed().as_secs_f64() / per);
    }
    Ok(Measured::from_samples(samples))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even_counts() {
        let odd = Measured::from_samples(vec![3.0, 1.0, 2.0]);
        assert_eq!((odd.median, odd.min, odd.max), (2.0, 1.0, 3.0));
        let even = Measured::from_samples(vec![4.0, 1.0, 3.0, 2.0]);
        assert_eq!(even.median, 3.0);
    }

    #[test]
    fn repeat_runs_the_work_each_time() {
        let mut runs = 0;
        let measured = repeat::<()>(4, 2.0, || {
            runs += 1;
            Ok(())
        })
        .unwrap();
        assert_eq!((runs, measured.samples.len()), (4, 4));
    }
}
