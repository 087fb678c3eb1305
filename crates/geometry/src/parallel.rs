//! Running a parallel algorithm on rayon's pool from any thread.
//!
//! A parallel loop started from a thread outside the pool hands its work to
//! the workers and sleeps until they finish; when they were asleep, waking
//! them costs far more than a short loop. On the 2-core development machine
//! (a virtual machine) a loop over 10,000 elements that takes 9 µs on one
//! thread took 60-100 µs started from outside the pool (also with one
//! worker), and 5-9 µs started on a worker, which begins on the work itself
//! while the others wake. An algorithm with many short loops per call (an ICP
//! iteration has two) therefore runs as a whole on a worker: one hand-off per
//! call instead of one per loop.

/// Runs `f` on a worker of rayon's current pool: directly when the calling
/// thread is one (of any pool), else on the global pool, waiting for it.
pub fn on_pool<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    if rayon::current_thread_index().is_some() { f() } else { rayon::scope(|_| f()) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_on_a_worker_and_returns_the_result() {
        assert!(rayon::current_thread_index().is_none(), "tests run outside the pool");
        let (on_worker, value) = on_pool(|| (rayon::current_thread_index().is_some(), 42));
        assert!(on_worker);
        assert_eq!(value, 42);
        // Inside a pool the closure runs on the calling worker of that pool.
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let index = pool.install(|| on_pool(rayon::current_thread_index));
        assert_eq!(index, Some(0));
    }
}
