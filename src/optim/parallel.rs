//! The primitives for parallel work. [`indexed_map`] runs jobs on a set of workers,
//! each worker owned by one thread at a time, an idle worker taking the next job from a
//! shared index, and every result stored at its job's index. Results therefore do not
//! depend on the number of workers or on which worker ran which job, as long as a job's
//! result depends on the job alone (an FMU instance reset before each evaluation, a
//! child process, a seeded run).
//!
//! With one worker, or at most one job, everything runs on the calling thread: no
//! thread is started and nothing is synchronised. Otherwise one scoped thread per
//! worker is started for the batch; each keeps its results locally and they are put in
//! order once, after the batch, so no thread wakes another per job.
//!
//! [`join`] runs two independent tasks side by side (a run's output files).

use std::sync::atomic::{AtomicUsize, Ordering};

use super::problem::{EvalError, Evaluation, Problem};

/// `(first(), second())`, `first` on a scoped thread and `second` on the calling one. A
/// panic in `first` is resumed on the calling thread once both have finished.
pub fn join<A, B>(first: impl FnOnce() -> A + Send, second: impl FnOnce() -> B) -> (A, B)
where
    A: Send,
{
    std::thread::scope(|scope| {
        let handle = scope.spawn(first);
        let second = second();
        let first = handle
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (first, second)
    })
}

/// `job(worker, index, item)` for every item, spread over `workers`; the result of item
/// `k` is at index `k`. A panic in a job is resumed on the calling thread once every
/// worker has stopped.
pub fn indexed_map<W, T, R, F>(workers: &mut [W], items: &[T], job: F) -> Vec<R>
where
    W: Send,
    T: Sync,
    R: Send,
    F: Fn(&mut W, usize, &T) -> R + Sync,
{
    indexed_map_in_groups(workers, items, 1, job)
}

/// [`indexed_map`] with an idle worker taking the next `group` consecutive items at a
/// time (the last group may be shorter), so that items that share work stay on one
/// worker: a Monte Carlo's designs on one road, each worker's FMU instance generating
/// that road once. The results are the same for every `group` (0 is taken as 1).
pub fn indexed_map_in_groups<W, T, R, F>(
    workers: &mut [W],
    items: &[T],
    group: usize,
    job: F,
) -> Vec<R>
where
    W: Send,
    T: Sync,
    R: Send,
    F: Fn(&mut W, usize, &T) -> R + Sync,
{
    let group = group.max(1);
    if items.is_empty() {
        return Vec::new();
    }
    assert!(
        !workers.is_empty(),
        "indexed_map needs at least one worker for {} jobs",
        items.len()
    );
    if workers.len() == 1 || items.len() == 1 {
        let worker = &mut workers[0];
        return items
            .iter()
            .enumerate()
            .map(|(index, item)| job(worker, index, item))
            .collect();
    }
    let next = AtomicUsize::new(0);
    let busy = workers.len().min(items.len());
    let parts: Vec<Vec<(usize, R)>> = std::thread::scope(|scope| {
        let handles: Vec<_> = workers[..busy]
            .iter_mut()
            .map(|worker| {
                let (next, job) = (&next, &job);
                scope.spawn(move || {
                    let mut done = Vec::new();
                    loop {
                        let first = next.fetch_add(group, Ordering::Relaxed);
                        if first >= items.len() {
                            return done;
                        }
                        let last = (first + group).min(items.len());
                        for (index, item) in items.iter().enumerate().take(last).skip(first) {
                            done.push((index, job(worker, index, item)));
                        }
                    }
                })
            })
            .collect();
        let joined: Vec<_> = handles.into_iter().map(|h| h.join()).collect();
        joined
            .into_iter()
            .map(|part| part.unwrap_or_else(|panic| std::panic::resume_unwind(panic)))
            .collect()
    });
    let mut slots: Vec<Option<R>> = (0..items.len()).map(|_| None).collect();
    for (index, result) in parts.into_iter().flatten() {
        slots[index] = Some(result);
    }
    slots
        .into_iter()
        .map(|slot| slot.expect("every job index is claimed exactly once"))
        .collect()
}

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
    ) -> Vec<Result<Evaluation, EvalError>> {
        if self.threads == 1 || xs.len() <= 1 {
            return problem.evaluate_batch(xs);
        }
        // Contiguous chunks, one per thread: a problem evaluates its part as one batch.
        let chunk = xs.len().div_ceil(self.threads);
        let parts: Vec<&[Vec<f64>]> = xs.chunks(chunk).collect();
        let mut workers = vec![(); parts.len()];
        indexed_map(&mut workers, &parts, |(), _, part| {
            problem.evaluate_batch(part)
        })
        .into_iter()
        .flatten()
        .collect()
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
        fn evaluate_batch(&self, xs: &[Vec<f64>]) -> Vec<Result<Evaluation, EvalError>> {
            xs.iter().map(|x| Ok(vec![x[0] * 2.0].into())).collect()
        }
    }

    #[test]
    fn order_is_preserved_for_any_thread_count() {
        let xs: Vec<Vec<f64>> = (0..37).map(|i| vec![f64::from(i)]).collect();
        let one = ParallelEvaluator::new(1).evaluate(&Echo, &xs);
        for threads in [2, 4, 8, 64] {
            assert_eq!(ParallelEvaluator::new(threads).evaluate(&Echo, &xs), one);
        }
        assert_eq!(one[36], Ok(vec![72.0].into()));
    }
}

#[cfg(test)]
mod indexed_map_tests {
    use super::*;

    #[test]
    fn results_are_in_job_order_and_each_worker_is_used_by_one_thread() {
        let items: Vec<u64> = (0..100).collect();
        let serial = indexed_map(&mut [0_usize], &items, |count, index, item| {
            *count += 1;
            (index as u64) * 1000 + item * item
        });
        for workers in [2, 3, 8, 200] {
            let mut counts = vec![0_usize; workers];
            let parallel = indexed_map(&mut counts, &items, |count, index, item| {
                *count += 1;
                (index as u64) * 1000 + item * item
            });
            assert_eq!(parallel, serial, "{workers} workers");
            assert_eq!(counts.iter().sum::<usize>(), items.len());
        }
        assert_eq!(serial[7], 7049);
        assert!(indexed_map(&mut Vec::<()>::new(), &[] as &[u8], |_, _, _| 0).is_empty());
    }

    #[test]
    fn a_group_of_consecutive_items_runs_on_one_worker_with_the_same_results() {
        // Items are (group, member); each worker records the groups it saw.
        let items: Vec<(usize, usize)> = (0..103).map(|i| (i / 18, i % 18)).collect();
        let value = |index: usize, &(group, member): &(usize, usize)| index * 7 + group + member;
        let serial = indexed_map(&mut [()], &items, |_, index, item| value(index, item));
        for (workers, group) in [(2, 18), (3, 18), (8, 5), (2, 0), (2, 1000)] {
            let mut seen = vec![Vec::new(); workers];
            let results = indexed_map_in_groups(&mut seen, &items, group, |seen, index, item| {
                seen.push(item.0);
                value(index, item)
            });
            assert_eq!(results, serial, "{workers} workers, groups of {group}");
            if group == 18 {
                // Every road-like group of 18 was taken whole by one worker.
                for road in 0..=102 / 18 {
                    let takers = seen.iter().filter(|s| s.contains(&road)).count();
                    assert_eq!(takers, 1, "group {road} on {takers} workers");
                }
            }
            assert_eq!(seen.iter().map(Vec::len).sum::<usize>(), items.len());
        }
    }

    #[test]
    fn join_runs_the_first_task_on_another_thread_and_resumes_its_panic() {
        let caller = std::thread::current().id();
        let (first, second) = join(
            || (std::thread::current().id(), (1..=10).sum::<u32>()),
            || (std::thread::current().id(), "second"),
        );
        assert_ne!(first.0, caller);
        assert_eq!((first.1, second), (55, (caller, "second")));
        let panic = std::panic::catch_unwind(|| join(|| panic!("first failed"), || 2));
        let message = panic.expect_err("the first task's panic is resumed");
        assert_eq!(message.downcast_ref::<&str>(), Some(&"first failed"));
    }

    #[test]
    fn one_worker_runs_on_the_calling_thread() {
        let caller = std::thread::current().id();
        let threads = indexed_map(&mut [()], &[1, 2, 3], |_, _, _| std::thread::current().id());
        assert!(threads.iter().all(|&id| id == caller));
    }

    #[test]
    #[should_panic(expected = "job 5 failed")]
    fn a_panicking_job_panics_the_caller() {
        let items: Vec<usize> = (0..10).collect();
        indexed_map(&mut [(), ()], &items, |_, index, _| {
            assert!(index != 5, "job 5 failed");
        });
    }
}
