//! The peg-in-hole scenario (thesis ch. 10.4): a scripted servo inserts the
//! 2x2 brick at 0.1 mm clearance, a zero-clearance peg blocks at the mouth,
//! random actions never produce NaN, and resets are deterministic.

use dexplan_sim::env::Env;
use dexplan_sim::scenarios::insertion::{
    InsertionEnv, InsertionObservation, InsertionScenario, scripted_servo,
};
use rand::{RngExt, SeedableRng};

fn run_servo(env: &mut InsertionEnv, seed: u64) -> InsertionObservation {
    let mut o = env.reset(seed).unwrap();
    loop {
        let s = env.step(&scripted_servo(&o)).unwrap();
        o = s.observation;
        if s.done {
            return o;
        }
    }
}

#[test]
fn scripted_servo_inserts_the_brick_at_0_1_mm_clearance() {
    let mut env = InsertionScenario::default().build().unwrap();
    for seed in 0..3 {
        let o = run_servo(&mut env, seed);
        assert!(o.inserted, "seed {seed}: tip at {:?}, {} from the target", o.tip_from_nominal, o.distance);
        assert!(o.steps < env.scenario().horizon, "seed {seed}: {} steps", o.steps);
    }
}

#[test]
fn zero_clearance_blocks_at_the_mouth() {
    let s = InsertionScenario::default().with_variant("clearance-0").unwrap();
    let mut env = s.build().unwrap();
    let o = run_servo(&mut env, 1);
    assert!(!o.inserted);
    assert!(
        o.tip_from_nominal.z > s.hole_depth - 1e-3,
        "the peg went {} m deep",
        s.hole_depth - o.tip_from_nominal.z
    );
    // Pushing on the rim: the F/T sensor reads an upward force.
    assert!(o.wrench.force.z > 1.0, "F/T force {:?}", o.wrench.force);
}

#[test]
fn random_actions_stay_finite_and_resets_repeat() {
    let mut env = InsertionScenario::default().build().unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let a = env.reset(7).unwrap();
    let b = env.reset(7).unwrap();
    assert_eq!(a, b);
    let steps = 100_000;
    let mut episodes = 0;
    for _ in 0..steps {
        let action = [0; 3].map(|_: i32| rng.random_range(-1.0..1.0));
        let s = env.step(&action).unwrap();
        assert!(s.reward.is_finite() && s.observation.features().iter().all(|v| v.is_finite()));
        assert!(s.observation.wrench.force.iter().all(|v| v.is_finite()));
        if s.done {
            episodes += 1;
            env.reset(episodes).unwrap();
        }
    }
    assert!(episodes > 0);
}
