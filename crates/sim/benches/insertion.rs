//! Insertion-environment throughput (issue 20 target: at least 5,000 env
//! steps per second on one core, so that learning is bound by learning).
//! One env step = one 5 ms control period = 5 physics steps at 1 ms plus the
//! arm's inverse kinematics. Two action streams: a scripted servo that
//! inserts the brick (contact-heavy in its second half) and uniform random
//! actions (episodes reset at the horizon, resets included).

use criterion::{Criterion, criterion_group, criterion_main};
use dexplan_sim::env::Env;
use dexplan_sim::scenarios::insertion::{
    InsertionEnv, InsertionObservation, InsertionScenario, scripted_servo,
};
use rand::{RngExt, SeedableRng};
use std::hint::black_box;

/// Runs `steps` env steps with `policy`; returns the number of successes.
fn run(
    env: &mut InsertionEnv,
    steps: usize,
    mut policy: impl FnMut(&InsertionObservation) -> [f64; 3],
) -> usize {
    let mut o = env.reset(0).expect("reset");
    let (mut episodes, mut successes) = (0, 0);
    for _ in 0..steps {
        let s = env.step(&policy(&o)).expect("step");
        o = s.observation;
        if s.done {
            successes += usize::from(o.inserted);
            episodes += 1;
            o = env.reset(episodes).expect("reset");
        }
    }
    successes
}

fn bench(c: &mut Criterion) {
    let mut env = InsertionScenario::default().build().expect("lego-2x2 builds");
    let n = 20_000;
    let t = std::time::Instant::now();
    let ok = run(&mut env, n, scripted_servo);
    let servo_rate = n as f64 / t.elapsed().as_secs_f64();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let t = std::time::Instant::now();
    run(&mut env, n, |_| [0; 3].map(|_: u8| rng.random_range(-1.0..1.0)));
    let random_rate = n as f64 / t.elapsed().as_secs_f64();
    println!(
        "lego-2x2 env: scripted servo {servo_rate:.0} steps/s ({ok} insertions), random actions {random_rate:.0} steps/s"
    );
    let mut g = c.benchmark_group("insertion_env");
    g.sample_size(10);
    g.bench_function("servo_1000_steps", |b| b.iter(|| black_box(run(&mut env, 1000, scripted_servo))));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
