//! Depth of the origin in a convex set given by its support mapping: the
//! expanding-polytope algorithm (EPA, as in collision detection) on the 6-D
//! hull, for the L-infinity grasp wrench space (see [`crate::quality::linf`]),
//! whose explicit vertex set (one point per choice of a wrench or zero at every
//! contact, up to `(m+1)^k`) is far too large to hull.
//!
//! The inner polytope `I` starts as the hull of seed points of the set `P`.
//! While the support point of `P` in the normal of a candidate facet of `I`
//! (build-time offset within the depth margin of the largest) lies above that
//! facet, it is added to `I`. When none does, the candidates' exact planes are
//! recomputed (as in [`super::depth`]) and their support values checked again:
//! a certified candidate plane supports `P`, and `I` lies inside `P`, so the
//! largest candidate offset is `P`'s exact (negated) depth.

use super::{CERTIFICATE_TOL, D, Hull6, Hull6Status, NONE, distance, dot};

/// Cap on EPA insertions (each adds a vertex of `P`, so the loop is finite; a
/// failed build long before this is the realistic outcome of bad input).
const MAX_INSERTIONS: usize = 20_000;
/// Relative margin of the candidate facets (as [`super::depth`]).
const EPA_MARGIN: f64 = 1e-8;

impl Hull6 {
    /// Largest facet offset of the convex set `P` with support mapping
    /// `support(u) = argmax_{x in P} u . x`, starting from `seeds` (points of
    /// `P` spanning six dimensions; they are extended in place with the points
    /// added). `scale` bounds `sum_c |x_c|` over `P`. Returns the negated depth of
    /// the origin (negative when it is inside), `Flat` when the seeds span less
    /// than six dimensions and `Failed` when a precision check fails.
    pub fn support_depth(
        &mut self,
        seeds: &mut Vec<[f64; D]>,
        scale: f64,
        mut support: impl FnMut(&[f64; D]) -> [f64; D],
    ) -> std::result::Result<f64, Hull6Status> {
        self.joggle = 0.0;
        match self.build_exact(seeds, false) {
            Hull6Status::Full => {}
            other => return Err(other),
        }
        let margin = EPA_MARGIN * scale;
        let certificate = CERTIFICATE_TOL * scale;
        for _ in 0..MAX_INSERTIONS {
            let best = match self.farthest_support(margin, self.eps, &mut support) {
                Some(best) => best,
                None => {
                    // Exact planes of the candidates, then their support values.
                    if !self.finish_depth(seeds, scale) {
                        return Err(Hull6Status::Failed);
                    }
                    match self.farthest_support(margin, certificate, &mut support) {
                        Some(worst) => worst,
                        None => return Ok(self.max_offset()),
                    }
                }
            };
            if !best.1.iter().all(|x| x.is_finite()) || dot(&best.1, &best.1) > scale * scale * 1e6 {
                return Err(Hull6Status::Failed);
            }
            seeds.push(best.1);
            self.next.push(NONE);
            self.owner.push(NONE);
            self.is_vertex.push(false);
            let p = (seeds.len() - 1) as u32;
            if !self.add_point(seeds, p, best.0) {
                return Err(Hull6Status::Failed);
            }
            self.pending.clear();
        }
        Err(Hull6Status::Failed)
    }

    /// The candidate facet (offset within `margin` of the largest) whose support
    /// point lies farthest above it, by more than `threshold`, with that point.
    fn farthest_support(
        &self,
        margin: f64,
        threshold: f64,
        support: &mut impl FnMut(&[f64; D]) -> [f64; D],
    ) -> Option<(u32, [f64; D])> {
        let top = self.max_offset();
        let mut best = (NONE, [0.0; D], threshold);
        for (fi, f) in self.facets.iter().enumerate() {
            if f.alive && f.offset >= top - margin {
                let s = support(&f.normal);
                let d = distance(f, &s);
                if d > best.2 {
                    best = (fi as u32, s, d);
                }
            }
        }
        (best.0 != NONE).then_some((best.0, best.1))
    }
}
