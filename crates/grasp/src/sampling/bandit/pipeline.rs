//! The speculative schedule of Alg. 3 as a pipeline: every thread evaluates
//! samples back to back, so none waits for a step's slowest sample.
//!
//! The samples from the next uncommitted index form a queue. A free thread
//! takes the first entry nobody runs (an arm to redo, below), else appends
//! the next index at the arm Alg. 3 would pick if the queued samples had
//! their known feedback (finished ones) or repeated their arm's last one
//! (running ones), as in the stepped schedule. Finished samples are committed
//! from the front while the front's arm is the one Alg. 3 picks after the
//! commits before it; when it is not, the front is redone at the right arm
//! and the entries behind it are dropped (their guesses assumed the wrong
//! sample; results of dropped samples still running are ignored when they
//! arrive). A sample depends only on its index and arm, so the committed
//! results are exactly those of the one-sample-at-a-time loop, whatever the
//! timing; the threads only change the wall time and the discarded work.

use std::collections::VecDeque;
use std::sync::{Condvar, Mutex};

use super::{Bandit, Feedback, update};
use crate::error::{GraspError, Result};

/// Speculative samples queued per thread (running or finished, not yet kept).
const AHEAD_PER_THREAD: usize = 2;
/// The most speculative samples queued.
const MAX_AHEAD: usize = 8;

/// One queued sample: its arm and, once evaluated, its result.
struct Entry<T> {
    arm: usize,
    state: State<T>,
}

enum State<T> {
    /// To be evaluated (a redone front).
    Waiting,
    Running,
    Done(Result<T>),
}

/// The committed bandit and the queue of samples after it.
struct Pipe<T> {
    bandit: Bandit<T>,
    queue: VecDeque<Entry<T>>,
    /// Bumped when queued entries are dropped, so their results are ignored.
    generation: u64,
    /// The error of a committed sample (ends the run).
    error: Option<GraspError>,
    /// A sample panicked: the run stops and the panic is resumed.
    panic: Option<Box<dyn std::any::Any + Send>>,
}

impl<T: Send> Pipe<T> {
    fn finished(&self, limit: usize) -> bool {
        self.error.is_some() || self.panic.is_some() || self.bandit.results.len() >= limit
    }

    /// The arm of a new entry behind the queue: Alg. 3's pick after the
    /// queued samples, with their known feedback or the guessed one.
    fn next_arm(&self, feedback: &impl Fn(&T) -> Feedback) -> usize {
        let b = &self.bandit;
        let (mut regret, mut trial) = (b.regret.clone(), b.trial.clone());
        for e in &self.queue {
            let fb = match &e.state {
                State::Done(Ok(t)) => feedback(t),
                _ => b.last[e.arm].or(b.latest).unwrap_or((1.0, false)),
            };
            update(&mut regret, &mut trial, e.arm, fb, b.gamma);
        }
        super::least_regret(&regret)
    }

    /// Commits finished samples from the front (see the module doc).
    fn commit(&mut self, feedback: &impl Fn(&T) -> Feedback) {
        while let Some(front) = self.queue.front() {
            if !matches!(front.state, State::Done(_)) {
                return;
            }
            let best = self.bandit.best_arm();
            if front.arm != best {
                self.queue.clear();
                self.queue.push_back(Entry { arm: best, state: State::Waiting });
                self.generation += 1;
                return;
            }
            let Some(Entry { arm, state: State::Done(out) }) = self.queue.pop_front() else { unreachable!() };
            match out {
                Ok(t) => {
                    self.bandit.record(arm, feedback(&t));
                    self.bandit.results.push(t);
                }
                Err(e) => {
                    self.error = Some(e);
                    self.queue.clear();
                    self.generation += 1;
                    return;
                }
            }
        }
    }
}

impl<T: Send> Bandit<T> {
    /// Alg. 3 for `limit` samples on `threads` threads (at least 2);
    /// `progress(done)` is called on the calling thread as results are
    /// committed.
    pub(super) fn run_pipelined<W>(
        self,
        limit: usize,
        threads: usize,
        init: impl Fn() -> W + Sync + Send,
        sample: impl Fn(&mut W, usize, usize) -> Result<T> + Sync + Send,
        feedback: impl Fn(&T) -> Feedback + Sync,
        progress: &mut dyn FnMut(usize),
    ) -> Result<Self> {
        let ahead = (threads * AHEAD_PER_THREAD).min(MAX_AHEAD);
        let pipe = Mutex::new(Pipe {
            bandit: self,
            queue: VecDeque::new(),
            generation: 0,
            error: None,
            panic: None,
        });
        let changed = Condvar::new();
        let work = |mut report: Option<&mut dyn FnMut(usize)>| {
            let mut ws = init();
            let mut reported = 0;
            let mut p = pipe.lock().expect("the pipeline state is poisoned");
            while !p.finished(limit) {
                let done = p.bandit.results.len();
                if let Some(report) = report.as_mut().filter(|_| done > reported) {
                    reported = done;
                    drop(p);
                    report(done);
                    p = pipe.lock().expect("the pipeline state is poisoned");
                    continue;
                }
                // The first entry nobody runs, else a new one behind the queue.
                let k = match p.queue.iter().position(|e| matches!(e.state, State::Waiting)) {
                    Some(k) => k,
                    None if p.queue.len() < ahead && done + p.queue.len() < limit => {
                        let arm = p.next_arm(&feedback);
                        p.queue.push_back(Entry { arm, state: State::Waiting });
                        p.queue.len() - 1
                    }
                    None => {
                        p = changed.wait(p).expect("the pipeline state is poisoned");
                        continue;
                    }
                };
                let (index, arm, generation) = (done + k, p.queue[k].arm, p.generation);
                p.queue[k].state = State::Running;
                drop(p);
                // A panic stops the other threads (instead of leaving them
                // waiting for this sample) and is resumed after the run.
                let out =
                    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| sample(&mut ws, index, arm)));
                p = pipe.lock().expect("the pipeline state is poisoned");
                let out = match out {
                    Ok(out) => out,
                    Err(panic) => {
                        p.panic.get_or_insert(panic);
                        break;
                    }
                };
                if p.generation == generation {
                    let k = index - p.bandit.results.len();
                    p.queue[k].state = State::Done(out);
                    p.commit(&feedback);
                    changed.notify_all();
                }
            }
            changed.notify_all();
            if let Some(report) = report {
                let done = p.bandit.results.len();
                drop(p);
                if done > reported {
                    report(done);
                }
            }
        };
        rayon::in_place_scope(|s| {
            for _ in 1..threads {
                s.spawn(|_| work(None));
            }
            work(Some(progress));
        });
        let p = pipe.into_inner().expect("the pipeline state is poisoned");
        if let Some(panic) = p.panic {
            std::panic::resume_unwind(panic);
        }
        match p.error {
            Some(e) => Err(e),
            None => Ok(p.bandit),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pipe(queue: Vec<(usize, State<f64>)>) -> Pipe<f64> {
        let queue = queue.into_iter().map(|(arm, state)| Entry { arm, state }).collect();
        Pipe { bandit: Bandit::new(3, 0.2), queue, generation: 0, error: None, panic: None }
    }

    /// A sample's result is its error; it never collides.
    fn feedback(e: &f64) -> Feedback {
        (*e, false)
    }

    #[test]
    fn commit_keeps_the_front_while_its_arm_is_alg3s_and_redoes_a_wrong_one() {
        // All regrets 0: Alg. 3 picks arm 0, then (arm 0 has regret 5 mm)
        // arm 1, then arm 2; the third entry guessed arm 1 again.
        let done = |e: f64| State::Done(Ok(e));
        let mut p = pipe(vec![(0, done(0.005)), (1, done(0.003)), (1, done(0.001)), (2, State::Running)]);
        p.commit(&feedback);
        assert_eq!(p.bandit.results, vec![0.005, 0.003]);
        assert_eq!(p.bandit.trial, vec![1, 1, 0]);
        // The wrong front is redone at arm 2, the entries behind it dropped.
        assert_eq!(p.queue.len(), 1);
        assert!(p.queue[0].arm == 2 && matches!(p.queue[0].state, State::Waiting));
        assert_eq!(p.generation, 1);
        // A running front stops the commits.
        let mut p = pipe(vec![(0, State::Running), (1, done(0.002))]);
        p.commit(&feedback);
        assert!(p.bandit.results.is_empty() && p.queue.len() == 2);
    }

    #[test]
    fn a_committed_error_ends_the_run_and_a_dropped_one_does_not() {
        let failed = || State::Done(Err(GraspError::invalid("sample failed")));
        let mut p = pipe(vec![(0, failed())]);
        p.commit(&feedback);
        assert!(p.error.is_some() && p.finished(10) && p.queue.is_empty());
        // At the wrong arm the failure is redone, not reported.
        let mut p = pipe(vec![(2, failed())]);
        p.commit(&feedback);
        assert!(p.error.is_none() && p.queue[0].arm == 0);
    }

    #[test]
    fn a_panicking_sample_stops_the_run_and_the_panic_propagates() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap();
        let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pool.install(|| {
                Bandit::<f64>::new(3, 0.2).run_pipelined(
                    50,
                    3,
                    || (),
                    |_, i, _| if i == 7 { panic!("sample 7") } else { Ok(0.001 * i as f64) },
                    |e| (*e, false),
                    &mut |_| {},
                )
            })
        }));
        let message = run.err().and_then(|p| p.downcast_ref::<&str>().map(|s| s.to_string()));
        assert_eq!(message.as_deref(), Some("sample 7"));
    }

    #[test]
    fn new_entries_use_known_feedback_and_guess_the_running_ones() {
        let mut p = pipe(vec![]);
        p.bandit.record(0, (0.004, false));
        p.bandit.record(1, (0.002, false));
        p.bandit.record(2, (0.003, false));
        // Arm 1 is best; finished at 10 mm it is worst, so arm 2 is next.
        p.queue.push_back(Entry { arm: 1, state: State::Done(Ok(0.010)) });
        assert_eq!(p.next_arm(&feedback), 2);
        // Running, arm 1 is guessed to repeat its last 2 mm and stays best.
        p.queue[0].state = State::Running;
        assert_eq!(p.next_arm(&feedback), 1);
    }
}
