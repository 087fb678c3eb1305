//! Seeded random number generation used everywhere in dexplan.
//!
//! All stochastic functions take a `u64` seed (or an `&mut impl Rng`). The
//! generator is ChaCha8, whose output stream is specified and stable across
//! platforms and crate versions, so the same seed gives the same result.

use rand::SeedableRng;
pub use rand_chacha::ChaCha8Rng as DexRng;

/// A generator for `seed`.
pub fn rng_from_seed(seed: u64) -> DexRng {
    DexRng::seed_from_u64(seed)
}

/// A generator for the `index`-th independent stream of `seed`, so that parallel
/// work over items gives the same result at any thread count.
pub fn rng_for_item(seed: u64, index: u64) -> DexRng {
    let mut rng = DexRng::seed_from_u64(seed);
    rng.set_stream(index);
    rng
}
