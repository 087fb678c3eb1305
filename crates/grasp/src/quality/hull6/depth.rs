//! Depth-only finish of the 6-D hull (thesis ch. 4 Fig. 4.9(d): the
//! Ferrari-Canny epsilon needs only the facet nearest the origin): the
//! expanding-polytope insertion order and the candidate-facet certificate
//! described in the [`super`] module docs.

use super::{CERTIFICATE_TOL, D, Hull6, NONE, distance, plane};

/// Depth-only builds recompute exact planes only for facets whose build-time
/// offset is within this margin (relative to `S`) of the largest one; build-time
/// planes are accurate to about `1e-14 S` (checked on the candidates).
const DEPTH_MARGIN: f64 = 1e-8;

impl Hull6 {
    /// Adds, while any exists, the point farthest above a candidate facet (build-time
    /// offset within `DEPTH_MARGIN S` of the largest). False on a failed check.
    pub(super) fn expand_near_origin(&mut self, points: &[[f64; D]], scale: f64) -> bool {
        let margin = DEPTH_MARGIN * scale;
        loop {
            let lo = self.max_offset() - margin;
            let mut best = (NONE, NONE, self.eps);
            for (fi, f) in self.facets.iter().enumerate() {
                if !f.alive || f.offset < lo {
                    continue;
                }
                for (q, &o) in self.owner.iter().enumerate() {
                    if o != NONE {
                        let d = distance(f, &points[q]);
                        if d > best.2 {
                            best = (q as u32, fi as u32, d);
                        }
                    }
                }
            }
            if best.0 == NONE {
                break;
            }
            if !self.add_point(points, best.0, best.1) {
                return false;
            }
        }
        self.pending.clear();
        true
    }

    /// Depth-only finish: exact planes only for the candidate facets, whose
    /// build-time offset is within `DEPTH_MARGIN S` of the largest one, and the
    /// certificate for those facets only (every input point below each). The
    /// build-time planes of the other facets stay. False (the caller retries on
    /// joggled input) if a candidate plane is degenerate, a point lies above one, or a
    /// candidate's build-time plane was off by more than a quarter of the margin
    /// (the margin might then not cover the other facets' errors).
    pub(super) fn finish_depth(&mut self, points: &[[f64; D]], scale: f64) -> bool {
        let top = self.max_offset();
        let margin = DEPTH_MARGIN * scale;
        let mut drift = 0.0f64;
        let mut worst = f64::NEG_INFINITY;
        for fi in 0..self.facets.len() {
            let f = &self.facets[fi];
            if !f.alive || f.offset < top - margin {
                continue;
            }
            let Some((normal, offset, area)) = plane(points, &f.v, &self.interior) else { return false };
            let dn = f.normal.iter().zip(&normal).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            drift = drift.max((f.offset - offset).abs() + dn * scale);
            let f = &mut self.facets[fi];
            f.normal = normal;
            f.offset = offset;
            f.area = area;
            for p in points {
                worst = worst.max(distance(f, p));
            }
        }
        drift <= 0.25 * margin && worst <= CERTIFICATE_TOL * scale
    }
}
