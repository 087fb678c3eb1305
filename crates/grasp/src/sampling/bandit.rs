//! The regret bandit of Alg. 3 (thesis ch. 2) and how its samples are
//! scheduled on rayon's pool.
//!
//! Arms are the k-means centres. Sample `i` goes to the arm of least average
//! regret (ties to the lowest index), and its feedback `(error, f_col)`
//! updates that arm: `regret <- (regret trial + error) / (trial + 1)`,
//! `regret <- (1 + gamma f_col) regret`, `trial += 1`.
//!
//! Two schedules, both deterministic:
//! - **Rounds** (`batch_size > 1`): a round of `b` samples takes the arms in
//!   `(regret, index)` order, cyclically, evaluates them in parallel and
//!   applies the updates in sample order. This is not Alg. 3: the round's
//!   samples see no feedback from each other.
//! - **Alg. 3** (`batch_size = 1`): one sample at a time on one thread; on
//!   more threads, speculatively ([`pipeline`]): the threads evaluate the
//!   samples Alg. 3 would draw if every arm's feedback repeated its last one,
//!   and a sample is kept only when its arm is the one Alg. 3 picks after the
//!   samples before it. A sample depends only on its index and arm, so the
//!   kept results are exactly those of the one-sample-at-a-time loop, at any
//!   thread count; only the wall time and the discarded work depend on it.

mod pipeline;

use rayon::prelude::*;

use crate::error::Result;

/// The regret update's inputs of one sample: its error and `f_col`.
pub(crate) type Feedback = (f64, bool);

/// Regrets, trials and the results so far.
pub(crate) struct Bandit<T> {
    pub(crate) regret: Vec<f64>,
    pub(crate) trial: Vec<usize>,
    pub(crate) results: Vec<T>,
    /// The last feedback of each arm (the speculation's guess).
    last: Vec<Option<Feedback>>,
    /// The most recent feedback of any arm (the guess for an untried arm).
    latest: Option<Feedback>,
    gamma: f64,
}

/// How a [`Bandit`] evaluates its samples.
pub(crate) struct Schedule {
    /// Samples to run.
    pub(crate) limit: usize,
    /// Samples per regret round (1: Alg. 3, speculative when the pool has
    /// more than one thread).
    pub(crate) batch_size: usize,
}

impl<T: Send> Bandit<T> {
    /// A bandit over `arms` arms with collision penalty `gamma`.
    pub(crate) fn new(arms: usize, gamma: f64) -> Self {
        Self {
            regret: vec![0.0; arms],
            trial: vec![0; arms],
            results: Vec::new(),
            last: vec![None; arms],
            latest: None,
            gamma,
        }
    }

    /// A bandit whose arms start from `regret` and `trial` (an external prior, e.g. the
    /// learned explorer's scores, ch. 3) instead of zeros; lengths give the arm count.
    pub(crate) fn with_prior(regret: Vec<f64>, trial: Vec<usize>, gamma: f64) -> Self {
        let arms = regret.len();
        Self { regret, trial, results: Vec::new(), last: vec![None; arms], latest: None, gamma }
    }

    /// Runs `schedule.limit` samples. `sample(workspace, index, arm)` evaluates
    /// one (with a per-thread or per-task workspace from `init`), `feedback`
    /// reads its regret inputs; `progress(done)` is called on the calling
    /// thread as samples are kept. An error of a kept sample ends the run.
    pub(crate) fn run<W>(
        mut self,
        schedule: &Schedule,
        init: impl Fn() -> W + Sync + Send,
        sample: impl Fn(&mut W, usize, usize) -> Result<T> + Sync + Send,
        feedback: impl Fn(&T) -> Feedback + Sync,
        progress: &mut dyn FnMut(usize),
    ) -> Result<Self> {
        let threads = rayon::current_num_threads();
        self.results.reserve(schedule.limit);
        if schedule.batch_size == 1 && threads > 1 {
            return self.run_pipelined(schedule.limit, threads, init, sample, feedback, progress);
        }
        // Rounds; one sample per round is the sequential Alg. 3.
        while self.results.len() < schedule.limit {
            let next = self.results.len();
            let tasks = self.arms(next, schedule.batch_size.min(schedule.limit - next));
            let outs: Vec<Result<T>> =
                tasks.par_iter().map_init(&init, |ws, &(i, arm)| sample(ws, i, arm)).collect();
            for (&(_, arm), out) in tasks.iter().zip(outs) {
                let out = out?;
                let fb = feedback(&out);
                self.record(arm, fb);
                self.results.push(out);
            }
            progress(self.results.len());
        }
        Ok(self)
    }

    /// `(sample index, arm)` of the `n` samples of the round starting at `next`:
    /// the arms sorted by `(regret, index)`, taken cyclically.
    pub(crate) fn arms(&self, next: usize, n: usize) -> Vec<(usize, usize)> {
        let k = self.regret.len();
        let mut order: Vec<usize> = (0..k).collect();
        order.sort_by(|&a, &b| by_regret(&self.regret, a, b));
        (0..n).map(|j| (next + j, order[j % k])).collect()
    }

    /// The arm Alg. 3 gives the next sample.
    pub(crate) fn best_arm(&self) -> usize {
        least_regret(&self.regret)
    }

    /// The regret update of one sample at `arm`.
    fn record(&mut self, arm: usize, feedback: Feedback) {
        update(&mut self.regret, &mut self.trial, arm, feedback, self.gamma);
        self.last[arm] = Some(feedback);
        self.latest = Some(feedback);
    }
}

/// The arm of least regret, ties to the lowest index.
fn least_regret(regret: &[f64]) -> usize {
    (0..regret.len()).min_by(|&a, &b| by_regret(regret, a, b)).unwrap_or(0)
}

/// The order of arms in Alg. 3: by regret, ties to the lower index.
fn by_regret(regret: &[f64], a: usize, b: usize) -> std::cmp::Ordering {
    regret[a].total_cmp(&regret[b]).then(a.cmp(&b))
}

/// Alg. 3's regret update of `arm`.
fn update(regret: &mut [f64], trial: &mut [usize], arm: usize, (error, collision): Feedback, gamma: f64) {
    let t = trial[arm] as f64;
    regret[arm] = (regret[arm] * t + error) / (t + 1.0);
    if collision {
        regret[arm] *= 1.0 + gamma;
    }
    trial[arm] += 1;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic sample: its feedback depends on the index and the arm, so
    /// the order of the arms is decided by the bandit's regrets.
    fn feedback_of(i: usize, arm: usize) -> Feedback {
        let e = 0.001 * (1 + (i * 7 + arm * 13) % 11) as f64 * (1.0 + arm as f64 * 0.1);
        (e, (i + arm).is_multiple_of(5))
    }

    /// The results, regrets, trials and number of evaluated samples of a run.
    type Run = (Vec<(usize, usize)>, Vec<f64>, Vec<usize>, usize);

    fn run(threads: usize, batch_size: usize, limit: usize) -> Run {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let evaluated = std::sync::atomic::AtomicUsize::new(0);
        let mut reported = Vec::new();
        let bandit = pool
            .install(|| {
                Bandit::new(5, 0.2).run(
                    &Schedule { limit, batch_size },
                    || (),
                    |_, i, arm| {
                        evaluated.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        // Long enough for the threads to overlap.
                        let t = std::time::Instant::now();
                        while t.elapsed() < std::time::Duration::from_micros(30) {}
                        Ok((i, arm))
                    },
                    |&(i, arm)| feedback_of(i, arm),
                    &mut |done| reported.push(done),
                )
            })
            .unwrap();
        // Progress counts up to the limit.
        assert!(reported.windows(2).all(|w| w[0] < w[1]), "{reported:?}");
        assert_eq!(reported.last(), Some(&limit));
        (bandit.results, bandit.regret, bandit.trial, evaluated.into_inner())
    }

    #[test]
    fn alg3_is_exactly_the_sequential_loop_at_any_thread_count() {
        // The reference: Alg. 3 one sample at a time, written out.
        let (k, limit) = (5, 40);
        let (mut regret, mut trial) = (vec![0.0; k], vec![0; k]);
        let mut expected = Vec::new();
        for i in 0..limit {
            let arm = least_regret(&regret);
            expected.push((i, arm));
            update(&mut regret, &mut trial, arm, feedback_of(i, arm), 0.2);
        }
        for threads in [1, 2, 3, 8] {
            let (results, r, t, evaluated) = run(threads, 1, limit);
            assert_eq!(results, expected, "{threads} threads");
            assert_eq!((r, t), (regret.clone(), trial.clone()));
            // Speculation may evaluate (and discard) more.
            assert!(if threads == 1 { evaluated == limit } else { evaluated >= limit }, "{evaluated}");
        }
        // The arms are not all the same: the regrets decided.
        assert!(trial.iter().filter(|&&t| t > 0).count() >= 3, "{trial:?}");
    }

    #[test]
    fn rounds_take_the_arms_in_regret_order_and_ignore_threads() {
        let a = run(1, 4, 22);
        let b = run(3, 4, 22);
        assert_eq!((&a.0, &a.1, &a.2), (&b.0, &b.1, &b.2));
        assert_eq!(a.3, 22);
        // The first round: four distinct arms in index order (all regrets 0).
        assert_eq!(&a.0[..4], &[(0, 0), (1, 1), (2, 2), (3, 3)]);
    }

    #[test]
    fn an_error_of_an_accepted_sample_ends_the_run() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let res = pool.install(|| {
            Bandit::<(usize, usize)>::new(3, 0.2).run(
                &Schedule { limit: 10, batch_size: 1 },
                || (),
                |_, i, arm| {
                    if i == 4 {
                        Err(crate::error::GraspError::invalid("sample 4 failed"))
                    } else {
                        Ok((i, arm))
                    }
                },
                |&(i, arm)| feedback_of(i, arm),
                &mut |_| {},
            )
        });
        assert!(res.is_err());
    }
}
