//! The evaluation's work shared by the machine's cores: a list of jobs
//! taken in turn by up to `threads` threads, the calling thread among
//! them (it alone may report progress). With one thread, and in wasm
//! (which has no threads), every job runs on the calling thread and no
//! thread is started.

use super::CoverageError;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Runs jobs `0..jobs`, `main(k)` on the calling thread and `other(k)` on
/// the others, each thread taking the next job not yet taken; after a job
/// fails no new job starts. Returns the results in job order, or the
/// error of the first failed job.
pub(super) fn run_jobs<T: Send>(
    jobs: usize,
    threads: usize,
    main: &mut dyn FnMut(usize) -> Result<T, CoverageError>,
    other: &(dyn Fn(usize) -> Result<T, CoverageError> + Sync),
) -> Result<Vec<T>, CoverageError> {
    let next = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    let take = |job: &mut dyn FnMut(usize) -> Result<T, CoverageError>| {
        let mut done = Vec::new();
        while !failed.load(Ordering::Relaxed) {
            let k = next.fetch_add(1, Ordering::Relaxed);
            if k >= jobs {
                break;
            }
            let r = job(k);
            failed.fetch_or(r.is_err(), Ordering::Relaxed);
            done.push((k, r));
        }
        done
    };
    let threads = threads.clamp(1, jobs.max(1));
    let mut done = if threads == 1 {
        take(main)
    } else {
        std::thread::scope(|sc| {
            let handles: Vec<_> = (1..threads)
                .map(|_| sc.spawn(|| take(&mut |k| other(k))))
                .collect();
            let mut done = take(main);
            for h in handles {
                done.extend(h.join().expect("an evaluation thread panicked"));
            }
            done
        })
    };
    done.sort_by_key(|d| d.0);
    done.into_iter().map(|d| d.1).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jobs_run_once_each_in_order_and_stop_after_a_failure() {
        for threads in [1, 2, 5] {
            let mut on_main = 0;
            let r = run_jobs(
                40,
                threads,
                &mut |k| {
                    on_main += 1;
                    Ok(k * k)
                },
                &|k| Ok(k * k),
            )
            .unwrap();
            assert_eq!(r, (0..40).map(|k| k * k).collect::<Vec<_>>());
            // The other threads may take every job before the calling one
            // starts; with one thread it runs them all.
            if threads == 1 {
                assert_eq!(on_main, 40);
            }
            let started = AtomicUsize::new(0);
            let fail = |k: usize| {
                started.fetch_add(1, Ordering::Relaxed);
                if k == 3 {
                    Err(CoverageError::Cancelled)
                } else {
                    Ok(k)
                }
            };
            let e = run_jobs(1000, threads, &mut |k| fail(k), &fail);
            assert_eq!(e, Err(CoverageError::Cancelled));
            if threads == 1 {
                assert_eq!(started.load(Ordering::Relaxed), 4);
            }
        }
        assert!(
            run_jobs::<u8>(0, 3, &mut |_| unreachable!(), &|_| unreachable!())
                .unwrap()
                .is_empty()
        );
    }
}
