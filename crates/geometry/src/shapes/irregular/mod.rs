//! Seeded irregular objects for grasp benchmarks nobody tuned for: random
//! smooth blobs, hard unions and smooth blends of random primitives, thin
//! plates, flat slabs, long bent rods and hollow cups, tubes and rings,
//! 2-15 cm across.
//!
//! The thesis evaluates ISF on household objects (ch. 2 Figs. 2.6-2.7); a
//! benchmark whose objects were also used to choose the planner's parameters
//! measures the choice, not the planner. Object `seed` is drawn from its own
//! ChaCha8 stream ([`crate::random`]): its family is `seed mod 7` (so any run
//! of consecutive seeds covers the families evenly), its shape and size
//! from the stream. The solid is an expression tree of signed distance
//! functions ([`sdf`]) meshed by marching tetrahedra ([`mesher`]): closed,
//! outward-wound, one connected piece. The mesh is scaled so that its
//! longest bounding-box side is the drawn size (log-uniform in 2-15 cm) or
//! the given one, and centred at its bounding-box centre.

mod mesher;
mod recipes;
mod sdf;

use super::params::RandomParams;
use super::primitives::centered;
use crate::error::Result;
use crate::mesh::Mesh;
use crate::random::rng_from_seed;

pub use recipes::{FAMILIES, MAX_SIZE, MIN_SIZE};

/// Cells of the coarse pass along the longest side of the tree's bounds.
const COARSE_CELLS: f64 = 16.0;

/// The family of random object `seed` (one of [`FAMILIES`]).
pub fn random_family(seed: usize) -> &'static str {
    FAMILIES[seed % FAMILIES.len()]
}

/// The seeds of the `count` objects of benchmark set `set`: `10000 set + k`,
/// so `dexplan object gen random --seed <s>` rebuilds any of them.
pub fn random_set(set: usize, count: usize) -> Vec<usize> {
    (0..count).map(|k| set * 10_000 + k).collect()
}

/// The random object of `p.seed` (see the module docs).
///
/// ```
/// use dexplan_geometry::shapes::{random_object, RandomParams};
/// let a = random_object(&RandomParams { seed: 7, ..Default::default() }).unwrap();
/// let b = random_object(&RandomParams { seed: 7, ..Default::default() }).unwrap();
/// assert_eq!(a.vertices(), b.vertices());
/// assert!(a.signed_volume() > 0.0);
/// let size = a.aabb().unwrap().extent().max();
/// assert!((0.02..=0.15 + 1e-9).contains(&size));
/// ```
pub fn random_object(p: &RandomParams) -> Result<Mesh> {
    p.validate()?;
    let mut rng = rng_from_seed(p.seed as u64);
    let (node, drawn) = recipes::draw(random_family(p.seed), &mut rng);
    let size = if p.size > 0.0 { p.size } else { drawn };
    // A coarse pass finds the solid's extent inside the tree's loose bounds; the fine grid then
    // spends its `resolution` cells on that extent.
    let (lo, hi) = node.bounds();
    let coarse = (hi - lo).max() / COARSE_CELLS;
    let (lo, hi) = mesher::tight_bounds(|x| node.sdf(x), lo, hi, coarse);
    let cell = (hi - lo).max() / p.resolution as f64;
    let mesh = mesher::mesh_zero_set(|x| node.sdf(x), lo, hi, cell)?;
    let extent = mesh.aabb().map_or(1.0, |b| b.extent().max());
    centered(mesh).scaled(nalgebra::Vector3::repeat(size / extent))
}
