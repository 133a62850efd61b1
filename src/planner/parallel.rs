//! Work shared out over threads in fixed jobs and gathered in job order: the planner's
//! results never depend on how many threads ran them.

/// `job(0..jobs)` on up to `threads` threads, thread t taking jobs t, t + threads, ...; the
/// results in job order.
pub fn on_threads<T: Send>(jobs: usize, threads: usize, job: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let threads = threads.clamp(1, jobs.max(1));
    if threads == 1 {
        return (0..jobs).map(job).collect();
    }
    let job = &job;
    let mut done: Vec<(usize, T)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                scope.spawn(move || {
                    (t..jobs)
                        .step_by(threads)
                        .map(|k| (k, job(k)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect()
    });
    done.sort_by_key(|&(k, _)| k);
    done.into_iter().map(|(_, result)| result).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jobs_come_back_in_order_on_any_thread_count() {
        for threads in [1, 2, 3, 8] {
            let out = on_threads(10, threads, |k| k * k);
            assert_eq!(out, (0..10).map(|k| k * k).collect::<Vec<_>>());
        }
        assert!(on_threads(0, 4, |k| k).is_empty());
    }
}
