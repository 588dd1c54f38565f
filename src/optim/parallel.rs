//! Parallel evaluation: a batch split into contiguous chunks over scoped threads, results
//! in input order, so a run gives the same bits for 1 or N threads.

use super::problem::{EvalError, Problem};

/// Evaluates batches on up to `threads` scoped threads.
#[derive(Clone, Copy, Debug)]
pub struct ParallelEvaluator {
    threads: usize,
}

impl ParallelEvaluator {
    /// An evaluator using `threads` threads (at least 1).
    pub fn new(threads: usize) -> ParallelEvaluator {
        ParallelEvaluator {
            threads: threads.max(1),
        }
    }

    /// Number of threads used.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// One result per decision vector, in order. With one thread (or one vector) the
    /// problem gets the whole batch on the calling thread.
    pub fn evaluate(
        &self,
        problem: &dyn Problem,
        xs: &[Vec<f64>],
    ) -> Vec<Result<Vec<f64>, EvalError>> {
        if self.threads == 1 || xs.len() <= 1 {
            return problem.evaluate_batch(xs);
        }
        let chunk = xs.len().div_ceil(self.threads);
        std::thread::scope(|scope| {
            let handles: Vec<_> = xs
                .chunks(chunk)
                .map(|part| scope.spawn(move || problem.evaluate_batch(part)))
                .collect();
            handles
                .into_iter()
                .flat_map(|h| {
                    h.join()
                        .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
                })
                .collect()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Echo;
    impl Problem for Echo {
        fn name(&self) -> &str {
            "echo"
        }
        fn bounds(&self) -> &[(f64, f64)] {
            &[(0.0, 1.0)]
        }
        fn n_objectives(&self) -> usize {
            1
        }
        fn evaluate_batch(&self, xs: &[Vec<f64>]) -> Vec<Result<Vec<f64>, EvalError>> {
            xs.iter().map(|x| Ok(vec![x[0] * 2.0])).collect()
        }
    }

    #[test]
    fn order_is_preserved_for_any_thread_count() {
        let xs: Vec<Vec<f64>> = (0..37).map(|i| vec![f64::from(i)]).collect();
        let one = ParallelEvaluator::new(1).evaluate(&Echo, &xs);
        for threads in [2, 4, 8, 64] {
            assert_eq!(ParallelEvaluator::new(threads).evaluate(&Echo, &xs), one);
        }
        assert_eq!(one[36], Ok(vec![72.0]));
    }
}
