//! Joggled retry of the 6-D hull (thesis ch. 4 Fig. 4.9(d), ch. 6 eq. 6.13), as
//! Qhull's `QJ` option (Barber, Dobkin & Huhdanpaa 1996): when a precision check of
//! the exact build fails (many exactly coplanar wrenches, e.g. contacts on the flat
//! faces of a box), the build is repeated on a copy of the points moved by a
//! deterministic pseudo-random amount of at most `delta = J S` per coordinate, for
//! `J` in [`JOGGLES`] (`S` the largest coordinate sum). Joggled points are in
//! general position, so every facet is a proper simplex and the checks pass.
//!
//! Each facet plane of the joggled hull is then moved to support the original
//! points (offset `-max_i n . x_i`), so the planes are certified on the input
//! itself; the origin depth is exact for the facet normals found and within
//! `sqrt(6) delta` of the true one (each support value moves by at most
//! `|n|_1 delta`), the volume within a relative `O(delta)`. Hull vertices are the
//! points whose incident facet normals span six dimensions (as in exact builds):
//! a point moved off a flat face by the joggle meets only nearly parallel normals
//! and is not counted.

use super::{D, Hull6, Hull6Status, dot};

/// Joggle sizes relative to the coordinate scale `S`, tried in order. The smallest
/// is ~140 times the build tolerance `32 u S`, so coplanarity decisions are no longer
/// ambiguous; every case collected from the random-grasp tests succeeds at the first.
pub(super) const JOGGLES: [f64; 4] = [1e-12, 1e-11, 1e-10, 1e-9];

/// Deterministic noise in `[-1, 1)` for coordinate `c` of point `i` at attempt `a`
/// (SplitMix64 of the three indices): same input, same hull, at any thread count.
fn noise(a: usize, i: usize, c: usize) -> f64 {
    let mut z = ((a as u64) << 56 ^ (i as u64) << 3 ^ c as u64).wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

impl Hull6 {
    /// The exact build, then (if it failed) the joggled retries of the module docs.
    pub(super) fn build_robust(&mut self, points: &[[f64; D]], full: bool) -> Hull6Status {
        self.joggle = 0.0;
        let status = self.build_exact(points, full);
        if status != Hull6Status::Failed {
            return status;
        }
        let scale = points.iter().map(|p| p.iter().map(|x| x.abs()).sum::<f64>()).fold(0.0, f64::max);
        let mut jog = std::mem::take(&mut self.jog);
        let mut status = Hull6Status::Failed;
        for (a, rel) in JOGGLES.iter().enumerate() {
            let delta = rel * scale;
            jog.clear();
            jog.extend(
                points
                    .iter()
                    .enumerate()
                    .map(|(i, p)| std::array::from_fn(|c| p[c] + delta * noise(a, i, c))),
            );
            if self.build_exact(&jog, full) == Hull6Status::Full {
                self.support_on(points);
                self.joggle = delta;
                status = Hull6Status::Full;
                break;
            }
        }
        self.jog = jog;
        status
    }

    /// Moves every live facet plane to support `points` (offset `-max_i n . x_i`).
    fn support_on(&mut self, points: &[[f64; D]]) {
        for f in self.facets.iter_mut().filter(|f| f.alive) {
            let top = points.iter().map(|p| dot(&f.normal, p)).fold(f64::NEG_INFINITY, f64::max);
            f.offset = -top;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_deterministic_bounded_and_centred() {
        let v: Vec<f64> = (0..6000).map(|k| noise(1, k / 6, k % 6)).collect();
        assert!(v.iter().all(|x| (-1.0..1.0).contains(x)));
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        assert!(mean.abs() < 0.05, "mean {mean}");
        assert_eq!(noise(2, 7, 3), noise(2, 7, 3));
        assert_ne!(noise(2, 7, 3), noise(3, 7, 3));
    }
}
