//! The evaluation's work shared by the machine's cores: a list of jobs
//! taken in turn by up to `threads` threads, the calling thread among
//! them (it alone may report progress). With one thread, and in wasm
//! (which has no threads), every job runs on the calling thread and no
//! thread is started.

use super::{CoverageError, Stage};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};

/// The progress of one stage shared by its threads: the logging length
/// all of them have done (millimetres) and whether the stage was
/// cancelled. Every thread adds its work ([`Shared::add`]); the calling
/// thread also reports the share done ([`Shared::report`]) and, when the
/// caller cancels, stops the others at their next addition.
pub(super) struct Shared {
    done_mm: AtomicU64,
    cancelled: AtomicBool,
    total_m: f64,
}

impl Shared {
    /// For a stage of `total_m` metres of logging length.
    pub(super) fn new(total_m: f64) -> Shared {
        Shared {
            done_mm: AtomicU64::new(0),
            cancelled: AtomicBool::new(false),
            total_m: total_m.max(1e-9),
        }
    }

    /// Adds `m` metres done; `Err(Cancelled)` once the stage is cancelled.
    pub(super) fn add(&self, m: f64) -> Result<(), CoverageError> {
        self.done_mm
            .fetch_add((m.max(0.0) * 1e3) as u64, Ordering::Relaxed);
        if self.cancelled.load(Ordering::Relaxed) {
            Err(CoverageError::Cancelled)
        } else {
            Ok(())
        }
    }

    /// [`Shared::add`], then the share done told to `stage`; a refusal
    /// there cancels the stage for every thread.
    pub(super) fn report(&self, m: f64, stage: &mut Stage) -> Result<(), CoverageError> {
        self.add(m)?;
        let r = stage.at(self.done_mm.load(Ordering::Relaxed) as f64 * 1e-3 / self.total_m);
        if r.is_err() {
            self.cancelled.store(true, Ordering::Relaxed);
        }
        r
    }
}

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

    /// Every thread's work counts towards the share reported; a refusal
    /// on the calling thread stops the others at their next addition.
    #[test]
    fn shared_progress_reports_all_threads_and_spreads_a_cancel() {
        let seen = std::cell::RefCell::new(Vec::new());
        let mut refuse_after = |f: f64| {
            seen.borrow_mut().push(f);
            f < 0.5
        };
        let mut stage = Stage {
            progress: &mut refuse_after,
            from: 0.0,
            span: 1.0,
            last: -1.0,
        };
        let p = Shared::new(100.0);
        assert_eq!(p.add(30.0), Ok(())); // another thread
        assert_eq!(p.report(10.0, &mut stage), Ok(()));
        assert!((seen.borrow()[0] - 0.4).abs() < 1e-9, "{:?}", seen.borrow());
        assert_eq!(p.add(-5.0), Ok(()), "nothing is taken back");
        assert_eq!(p.report(20.0, &mut stage), Err(CoverageError::Cancelled));
        assert!((seen.borrow()[1] - 0.6).abs() < 1e-9, "{:?}", seen.borrow());
        assert_eq!(p.add(1.0), Err(CoverageError::Cancelled));
    }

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
