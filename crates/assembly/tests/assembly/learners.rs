//! DDPG and TD3 learn the 1-D point mass (x'' = u, 50 steps of 0.05 s from
//! x0 ~ U(-1, 1), walls at +-2): the zero policy returns about -12 on the
//! 20 held-out starts; the trained
//! policies must beat -6 over 20 held-out starts within 120 episodes.

use dexplan_assembly::{AgentSettings, Algo, PointMass, Task, TrainSettings, evaluate, train};
use dexplan_nn::Mlp;

fn settings(algo: Algo) -> TrainSettings {
    let mut s = TrainSettings::new(AgentSettings::new(algo));
    s.episodes = 120;
    s.warmup_steps = 200;
    s.agent.gamma = 0.95;
    s.agent.hidden = vec![64, 64];
    s
}

fn zero_policy_return() -> f64 {
    let zero = Mlp::zeros(&[2, 1], &[dexplan_nn::Activation::Tanh]).unwrap();
    evaluate(&mut PointMass::default(), &zero, 20, 10_000).unwrap().mean_return
}

#[test]
fn ddpg_learns_the_point_mass() {
    let baseline = zero_policy_return();
    assert!(baseline < -10.0, "zero policy return {baseline}");
    let (agent, report) = train(&mut PointMass::default(), &settings(Algo::Ddpg), 3, |_, _| {}).unwrap();
    assert_eq!(report.env_steps, 120 * 50);
    let eval = evaluate(&mut PointMass::default(), agent.actor(), 20, 10_000).unwrap();
    assert!(eval.mean_return > -6.0, "DDPG return {} (zero policy {baseline})", eval.mean_return);
}

#[test]
fn td3_learns_the_point_mass() {
    let (agent, _) = train(&mut PointMass::default(), &settings(Algo::Td3), 3, |_, _| {}).unwrap();
    let eval = evaluate(&mut PointMass::default(), agent.actor(), 20, 10_000).unwrap();
    assert!(eval.mean_return > -6.0, "TD3 return {}", eval.mean_return);
}

#[test]
fn training_is_deterministic_for_a_seed() {
    let mut s = settings(Algo::Td3);
    s.episodes = 15;
    let (a, ra) = train(&mut PointMass::default(), &s, 11, |_, _| {}).unwrap();
    let (b, rb) = train(&mut PointMass::default(), &s, 11, |_, _| {}).unwrap();
    assert_eq!(a.actor().params(), b.actor().params());
    assert_eq!(ra.episodes, rb.episodes);
    let (c, _) = train(&mut PointMass::default(), &s, 12, |_, _| {}).unwrap();
    assert_ne!(a.actor().params(), c.actor().params());
}

#[test]
fn evaluate_rejects_a_policy_of_the_wrong_shape() {
    let wrong = Mlp::zeros(&[3, 1], &[dexplan_nn::Activation::Tanh]).unwrap();
    let err = evaluate(&mut PointMass::default(), &wrong, 1, 0).unwrap_err();
    assert!(err.to_string().contains("point-mass"), "{err}");
    assert_eq!(PointMass::default().obs_dim(), 2);
}
