//! Independent jobs side by side, each on its share of the cores: the cases of a sweep, the tail
//! phases of an off-centre case.
//!
//! One free-swimming solve leaves a core idle much of the time: METIS, the symbolic analysis,
//! the triangular solves and the output are sequential, and the mesher and the numeric
//! factorisation are only partly parallel. On this project's 2-core machine two single-thread
//! solves side by side finish about 1.25x sooner than the same two one after the other on both
//! threads, for twice the memory (docs/performance.md). Each job runs in its own rayon pool, so
//! the parallelism inside it (faer's `Par::rayon(0)`, the mesher's `par_iter`) follows that pool.
//! A pool's size changes a job's numbers only in their rounding (the factor's application is split
//! by the thread count: 1e-16-1e-14 relative measured, at the same 1e-12 residual); for a given
//! size they are the same run after run (tests/cli.rs).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Run `work(0)`, ..., `work(n - 1)`, at most `jobs` at a time, and return their results in
/// index order.
///
/// With `jobs > 1` (and more than one job) `min(jobs, n)` workers each take the next index as
/// they come free, each in its own rayon pool of `max(1, threads / jobs)` threads, `threads`
/// being the current pool's. Otherwise the jobs run one after the other on the calling thread,
/// in the current pool. A panicking job panics the caller once all workers have stopped.
pub fn run<T: Send>(
    n: usize,
    jobs: usize,
    work: impl Fn(usize) -> T + Sync,
) -> Result<Vec<T>, rayon::ThreadPoolBuildError> {
    if jobs <= 1 || n <= 1 {
        return Ok((0..n).map(work).collect());
    }
    let threads = (rayon::current_num_threads() / jobs).max(1);
    let pools = (0..jobs.min(n))
        .map(|_| rayon::ThreadPoolBuilder::new().num_threads(threads).build())
        .collect::<Result<Vec<_>, _>>()?;
    let next = AtomicUsize::new(0);
    let results: Vec<Mutex<Option<T>>> = (0..n).map(|_| Mutex::new(None)).collect();
    std::thread::scope(|s| {
        for pool in &pools {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                if i >= n {
                    break;
                }
                let r = pool.install(|| work(i));
                *results[i].lock().expect("each slot is written once") = Some(r);
            });
        }
    });
    Ok(results
        .into_iter()
        .map(|m| m.into_inner().expect("workers joined").expect("every index was taken by a worker"))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_come_back_in_index_order_from_pools_of_the_right_size() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(4).build().unwrap();
        let out = pool.install(|| {
            run(7, 2, |i| {
                // Uneven work, so that the workers finish out of order.
                std::thread::sleep(std::time::Duration::from_millis(((7 - i) * 5) as u64));
                (i * i, rayon::current_num_threads())
            })
            .unwrap()
        });
        assert_eq!(out.iter().map(|r| r.0).collect::<Vec<_>>(), [0, 1, 4, 9, 16, 25, 36]);
        assert!(out.iter().all(|r| r.1 == 2), "4 threads over 2 jobs: {out:?}");
        let alone = pool.install(|| run(3, 1, |_| rayon::current_num_threads()).unwrap());
        assert_eq!(alone, [4, 4, 4], "one job at a time keeps the caller's pool");
    }
}
