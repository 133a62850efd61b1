//! Work shared out over threads in fixed jobs and gathered in job order: the planner's
//! results never depend on how many threads ran them.

use std::sync::atomic::{AtomicUsize, Ordering};

/// `job(0..jobs)` on up to `threads` threads, each thread taking the next job not yet taken;
/// the results in job order. A job's result depends on its index alone, so which thread ran
/// it never shows.
pub fn on_threads<T: Send>(jobs: usize, threads: usize, job: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let threads = threads.clamp(1, jobs.max(1));
    if threads == 1 {
        return (0..jobs).map(job).collect();
    }
    let (job, next) = (&job, &AtomicUsize::new(0));
    let mut done: Vec<(usize, T)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                scope.spawn(move || {
                    let mut mine = Vec::new();
                    loop {
                        let k = next.fetch_add(1, Ordering::Relaxed);
                        if k >= jobs {
                            break mine;
                        }
                        mine.push((k, job(k)));
                    }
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
