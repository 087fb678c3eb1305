//! Guided-DDPG (Alg. 10) on the 1-D point mass: it learns, it is
//! deterministic for a seed, and a run stopped after an epoch and resumed
//! from its checkpoint ends bit for bit where the uninterrupted run ends.

use dexplan_assembly::{Budget, Checkpoint, GuidedSettings, PointMass, TrainReport, evaluate, train_guided};

fn settings() -> GuidedSettings {
    let mut s = GuidedSettings { epochs: 3, n_ddpg: 6, n_inc: 3, samples: 5, ..GuidedSettings::default() };
    s.agent.gamma = 0.95;
    s
}

const OPEN: Budget = Budget { max_rollouts: 100_000, stop_after_successes: 0 };

fn supervised(r: &TrainReport) -> usize {
    r.episodes.iter().filter(|e| e.supervised).count()
}

#[test]
fn guided_ddpg_learns_the_point_mass() {
    let s = GuidedSettings { epochs: 4, ..settings() };
    let (agent, report) =
        train_guided(&mut PointMass::default(), &s, 3, OPEN, None, None, |_, _| {}).unwrap();
    // 4 epochs of 3 + 1 supervisor batches of 5 rollouts, and 6 + 9 + 12 + 15 actor rollouts.
    assert_eq!(supervised(&report), 4 * 4 * 5);
    assert_eq!(report.episodes.len() - supervised(&report), 6 + 9 + 12 + 15);
    let eval = evaluate(&mut PointMass::default(), agent.actor(), 20, 10_000).unwrap();
    assert!(eval.mean_return > -6.0, "guided-DDPG return {}", eval.mean_return);
}

#[test]
fn guided_ddpg_is_deterministic_and_resumes_bit_for_bit() {
    let s = settings();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ck.json");
    let (a, ra) = train_guided(&mut PointMass::default(), &s, 7, OPEN, None, None, |_, _| {}).unwrap();
    let (b, rb) = train_guided(&mut PointMass::default(), &s, 7, OPEN, None, None, |_, _| {}).unwrap();
    assert_eq!(a.actor().params(), b.actor().params());
    assert_eq!(ra.episodes, rb.episodes);
    // Stop after the first epoch (20 supervisor rollouts + 6 actor rollouts), then resume.
    let first = Budget { max_rollouts: 26, stop_after_successes: 0 };
    let (_, r1) =
        train_guided(&mut PointMass::default(), &s, 7, first, None, Some(&path), |_, _| {}).unwrap();
    assert_eq!(r1.episodes.len(), 26);
    let ck = Checkpoint::load(&path).unwrap();
    assert_eq!(ck.epoch, 1);
    let mut seen = 0;
    let (c, rc) =
        train_guided(&mut PointMass::default(), &s, 7, OPEN, Some(ck), Some(&path), |_, _| seen += 1)
            .unwrap();
    assert_eq!(c.actor().params(), a.actor().params());
    assert_eq!(rc.episodes, ra.episodes);
    assert_eq!(seen, ra.episodes.len());
    assert_eq!(Checkpoint::load(&path).unwrap().epoch, 3);
    // Another seed or other settings refuse the checkpoint.
    let ck = Checkpoint::load(&path).unwrap();
    let Err(err) = train_guided(&mut PointMass::default(), &s, 8, OPEN, Some(ck), None, |_, _| {}) else {
        panic!("resumed another seed")
    };
    assert!(err.to_string().contains("seed 7"), "{err}");
}

#[test]
fn a_corrupt_checkpoint_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken.json");
    std::fs::write(&path, "{\"schema\": \"dexplan.assembly-checkpoint/1\", \"task\": 3}").unwrap();
    let err = Checkpoint::load(&path).unwrap_err().to_string();
    assert!(err.contains("broken.json") && err.contains("corrupt"), "{err}");
    std::fs::write(&path, "[]").unwrap();
    assert!(Checkpoint::load(&path).unwrap_err().to_string().contains("not a dexplan.assembly-checkpoint/1"));
}
