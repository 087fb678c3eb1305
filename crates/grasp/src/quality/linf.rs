//! The L-infinity Ferrari-Canny epsilon (Ferrari & Canny 1992, thesis ref. [30]).
//!
//! The L-infinity grasp wrench space bounds every contact's normal force by one
//! instead of their sum: it is the Minkowski sum over contacts of
//! `conv({0} u W_i)`, `W_i` the primitive wrenches of contact `i` (see
//! [`super::contact`]). Epsilon is the origin's distance to its boundary, 0
//! without force closure (the origin is always in the set, and inside it
//! exactly when it is inside the L1 space, so `epsilon_inf >= epsilon_L1`).
//!
//! The sum has up to `prod_i (|W_i| + 1)` vertex candidates (6561 for four
//! contacts x 8 edges), but its support mapping is cheap: in direction `u` the
//! sum of each contact's best wrench, or zero when all its wrenches point
//! away. The depth is found by the expanding-polytope algorithm on the 6-D
//! hull ([`super::hull6::Hull6::support_depth`]) from the support points along
//! the six axes; only the region near the origin's nearest facet is refined
//! (4 contacts x 8 edges: about 40 insertions, 1 ms, vs 6 ms for the hull of
//! the explicit sum). If a precision check fails, small grasps fall
//! back to the hull of the explicit Minkowski sum.

use super::contact::{Contact, WrenchSettings, primitive_counts, primitive_wrenches};
use super::epsilon::QualityScratch;
use super::hull::summarize_depth;
use super::hull6::Hull6Status;
use crate::error::{GraspError, Result};

/// Largest explicit Minkowski sum of the fallback.
const MAX_EXPLICIT_POINTS: usize = 200_000;

/// L-infinity Ferrari-Canny epsilon of `contacts` (0 without force closure).
///
/// ```
/// use dexplan_grasp::quality::{Contact, WrenchSettings, ferrari_canny_epsilon, ferrari_canny_epsilon_inf};
/// use nalgebra::{Point3, Vector3};
/// let s = 1.0 / 3f64.sqrt();
/// let contacts: Vec<Contact> = [[s, s, s], [s, -s, -s], [-s, s, -s], [-s, -s, s]].iter()
///     .map(|p| { let p = Point3::new(p[0], p[1], p[2]);
///                Contact::with_friction(p, -p.coords, 0.5).unwrap() }).collect();
/// let l1 = ferrari_canny_epsilon(&contacts, &WrenchSettings::default()).unwrap();
/// let linf = ferrari_canny_epsilon_inf(&contacts, &WrenchSettings::default()).unwrap();
/// assert!(linf >= l1 && l1 > 0.0);
/// ```
pub fn ferrari_canny_epsilon_inf(contacts: &[Contact], settings: &WrenchSettings) -> Result<f64> {
    ferrari_canny_epsilon_inf_with(contacts, settings, &mut QualityScratch::new())
}

/// [`ferrari_canny_epsilon_inf`] with caller-owned buffers.
pub fn ferrari_canny_epsilon_inf_with(
    contacts: &[Contact],
    settings: &WrenchSettings,
    scratch: &mut QualityScratch,
) -> Result<f64> {
    primitive_wrenches(contacts, settings, &mut scratch.wrenches)?;
    // Without force closure (origin not inside the L1 space) epsilon is 0.
    let l1 =
        summarize_depth(&scratch.wrenches, &mut scratch.hull).map_or(0.0, |h| (-h.max_offset()).max(0.0));
    if l1 <= 0.0 {
        return Ok(0.0);
    }
    let groups = groups(&primitive_counts(contacts, settings));
    let wrenches = std::mem::take(&mut scratch.wrenches);
    let depth = match epa_depth(&wrenches, &groups, scratch) {
        Ok(depth) => Ok(depth),
        Err(_) => explicit_depth(&wrenches, &groups, scratch),
    };
    scratch.wrenches = wrenches;
    depth
}

/// Depth of the origin in the L-infinity space by EPA from the support points
/// along the six axes (vertices of the space; the L1 wrenches lie deep inside
/// it and only add facets that the first insertions cut away).
fn epa_depth(
    wrenches: &[[f64; 6]],
    groups: &[std::ops::Range<usize>],
    scratch: &mut QualityScratch,
) -> std::result::Result<f64, Hull6Status> {
    let support = |u: &[f64; 6]| {
        let mut s = [0.0; 6];
        for g in groups {
            let (mut best, mut arg) = (0.0, None);
            for (j, w) in wrenches[g.clone()].iter().enumerate() {
                let d = dot(u, w);
                if d > best {
                    (best, arg) = (d, Some(j));
                }
            }
            if let Some(j) = arg {
                let w = &wrenches[g.start + j];
                s.iter_mut().zip(w).for_each(|(a, b)| *a += b);
            }
        }
        s
    };
    let scale: f64 = groups
        .iter()
        .map(|g| {
            wrenches[g.clone()].iter().map(|w| w.iter().map(|x| x.abs()).sum::<f64>()).fold(0.0, f64::max)
        })
        .sum();
    let mut seeds = Vec::with_capacity(64);
    for k in 0..6 {
        for sign in [-1.0, 1.0] {
            let mut u = [0.0; 6];
            u[k] = sign;
            seeds.push(support(&u));
        }
    }
    let offset = scratch.hull.support_depth(&mut seeds, scale, support)?;
    Ok((-offset).max(0.0))
}

/// Index ranges of the contacts' wrenches.
fn groups(counts: &[usize]) -> Vec<std::ops::Range<usize>> {
    let mut start = 0;
    counts
        .iter()
        .map(|&n| {
            start += n;
            start - n..start
        })
        .collect()
}

/// Depth of the hull of the explicit Minkowski sum (the fallback).
fn explicit_depth(
    wrenches: &[[f64; 6]],
    groups: &[std::ops::Range<usize>],
    scratch: &mut QualityScratch,
) -> Result<f64> {
    let total = groups.iter().try_fold(1usize, |acc, g| acc.checked_mul(g.len() + 1));
    if total.is_none_or(|t| t > MAX_EXPLICIT_POINTS) {
        return Err(GraspError::Solver {
            solver: "L-infinity wrench space",
            message: "the 6-D hull failed a precision check and the grasp is too large for the explicit sum"
                .into(),
        });
    }
    let mut sums = vec![[0.0; 6]];
    for g in groups {
        let mut next = Vec::with_capacity(sums.len() * (g.len() + 1));
        for s in &sums {
            next.push(*s);
            for w in &wrenches[g.clone()] {
                next.push(std::array::from_fn(|c| s[c] + w[c]));
            }
        }
        sums = next;
    }
    Ok(summarize_depth(&sums, &mut scratch.hull).map_or(0.0, |h| (-h.max_offset()).max(0.0)))
}

fn dot(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quality::{ContactModel, ferrari_canny_epsilon};
    use dexplan_geometry::random::{DexRng, rng_from_seed};
    use nalgebra::{Point3, Vector3};
    use rand::RngExt;

    fn random_grasp(rng: &mut DexRng, k: usize, model: ContactModel) -> Vec<Contact> {
        (0..k)
            .map(|_| {
                let d: Vector3<f64> = Vector3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                );
                let p = Point3::from(d.normalize() * 0.05);
                let tilt: Vector3<f64> =
                    Vector3::new(rng.random_range(-1.0..1.0), 0.0, rng.random_range(-1.0..1.0));
                let n = -(p.coords + 0.01 * tilt);
                Contact::new(p, n, model).unwrap()
            })
            .collect()
    }

    /// The explicit Minkowski sum's hull, the reference.
    fn reference(contacts: &[Contact], s: &WrenchSettings) -> f64 {
        let mut w = Vec::new();
        primitive_wrenches(contacts, s, &mut w).unwrap();
        let groups = groups(&primitive_counts(contacts, s));
        explicit_depth(&w, &groups, &mut QualityScratch::new()).unwrap()
    }

    #[test]
    fn epa_matches_the_explicit_minkowski_sum_and_bounds_l1() {
        let mut rng = rng_from_seed(5);
        let mut closed = 0;
        for trial in 0..40 {
            let (k, edges, model) = match trial % 3 {
                0 => (3, 4, ContactModel::PointWithFriction { mu: 0.6 }),
                1 => (4, 3, ContactModel::PointWithFriction { mu: 0.4 }),
                _ => (3, 3, ContactModel::SoftFinger { mu: 0.5, torsional_mu: 0.01 }),
            };
            let contacts = random_grasp(&mut rng, k, model);
            let s = WrenchSettings { cone_edges: edges, torque_scale: 0.05, ..Default::default() };
            let linf = ferrari_canny_epsilon_inf(&contacts, &s).unwrap();
            let l1 = ferrari_canny_epsilon(&contacts, &s).unwrap();
            let want = reference(&contacts, &s);
            if l1 > 0.0 {
                // The EPA itself succeeded (not its explicit fallback).
                let mut w = Vec::new();
                primitive_wrenches(&contacts, &s, &mut w).unwrap();
                let epa =
                    epa_depth(&w, &groups(&primitive_counts(&contacts, &s)), &mut QualityScratch::new());
                assert_eq!(epa, Ok(linf), "trial {trial}");
            }
            assert!(
                (linf - want).abs() <= 1e-9 * want.max(1e-12),
                "trial {trial}: EPA {linf} vs explicit {want}"
            );
            assert!(linf >= l1 - 1e-12, "trial {trial}: L-inf {linf} < L1 {l1}");
            assert_eq!(linf > 0.0, l1 > 0.0, "trial {trial}: force closure is norm-independent");
            closed += usize::from(l1 > 0.0);
        }
        assert!(
            closed >= 10,
            "only {closed} of 40 random grasps in force closure: the test would be vacuous"
        );
    }

    #[test]
    fn antipodal_soft_pair_and_degenerate_grasps() {
        // Two opposite soft contacts: the L-inf space (the sum of two prisms
        // and the origin) is at least as deep as the L1 space (their hull).
        let soft = ContactModel::SoftFinger { mu: 0.5, torsional_mu: 0.01 };
        let a = Contact::new(Point3::new(0.05, 0.0, 0.0), -Vector3::x(), soft).unwrap();
        let b = Contact::new(Point3::new(-0.05, 0.0, 0.0), Vector3::x(), soft).unwrap();
        let s = WrenchSettings { torque_scale: 0.05, ..Default::default() };
        let linf = ferrari_canny_epsilon_inf(&[a, b], &s).unwrap();
        let l1 = ferrari_canny_epsilon(&[a, b], &s).unwrap();
        assert!(l1 > 0.0 && linf >= l1, "{l1} {linf}");
        assert!((linf - reference(&[a, b], &s)).abs() < 1e-9 * linf);
        // One contact, or point contacts without torsion on a line: 0, no panic.
        assert_eq!(ferrari_canny_epsilon_inf(&[a], &s).unwrap(), 0.0);
        let pa = Contact::with_friction(Point3::new(0.05, 0.0, 0.0), -Vector3::x(), 0.5).unwrap();
        let pb = Contact::with_friction(Point3::new(-0.05, 0.0, 0.0), Vector3::x(), 0.5).unwrap();
        assert_eq!(ferrari_canny_epsilon_inf(&[pa, pb], &s).unwrap(), 0.0);
        assert_eq!(ferrari_canny_epsilon_inf(&[], &s).unwrap(), 0.0);
    }
}
