//! Independent consistency check of a full 6-D hull build (thesis ch. 6 eq. 6.13:
//! `Q_vol` sums over every facet and `Q_cond` uses every vertex, so the whole facet
//! complex must be right, not only the facet nearest the origin).
//!
//! The every-point certificate of [`super`] proves that each facet plane supports the
//! hull, but not that the facet simplices tile its boundary exactly once: a facet
//! linked to the wrong neighbour, a fold inside a flat face (two coplanar simplices on
//! the same side of their shared ridge) or a complex covering the boundary twice all
//! pass it. Three cheap checks close the gap, each `O(facets)`:
//!
//! 1. ridge pairing: the neighbour across ridge `k` is alive and links back across the
//!    same five vertices, and every facet is reachable from the first (a closed,
//!    connected pseudo-manifold);
//! 2. no folds: across every ridge the two facets must lie on opposite sides of the
//!    ridge as seen from the interior point `c`. For a strictly convex pair (each apex
//!    strictly below the other facet's plane, which the certificate gives) this holds
//!    automatically; a fold inside a flat face (coplanar pair on the same side) makes
//!    one facet's outward normal disagree with the orientation propagated from its
//!    neighbour, which breaks Minkowski's relation `sum_f area_f n_f = 0` (checked to
//!    `1e-9 sum_f area_f`; folds whose flipped areas cancel exactly would pass). A
//!    per-pair test (the hyperplane through `c` and the ridge separating the apexes)
//!    was measured at ~13% of a `Q_gsp` evaluation, this one is `O(6 facets)` flops;
//! 3. covering degree one: with (1), (2) and every facet facing away from `c`, the
//!    radial projection of the complex onto a sphere around `c` covers every regular
//!    point equally often, so it suffices that the centroid of the largest facet lies
//!    in no other facet's simplex (only facets coplanar with it can contain it).
//!
//! A failure makes the exact build fail, and [`super::Hull6`] retries on joggled input.

use nalgebra::{Matrix6, Vector6};

use super::{D, Hull6, NONE, distance, dot};

/// Relative (to the coordinate scale `S`) distance below which a facet plane counts
/// as passing through the test point of the covering check.
const COPLANAR_TOL: f64 = 1e-9;
/// Largest `|sum_f area_f n_f| / sum_f area_f` of a consistent complex (rounding is ~1e-14).
const MINKOWSKI_TOL: f64 = 1e-9;
/// Smallest radial barycentric weight that counts as strictly inside a simplex.
const INSIDE_TOL: f64 = 1e-9;

/// The vertex set of a facet as a bitmask (input indices below 64).
#[inline]
fn vertex_mask(v: &[u32; D]) -> u64 {
    v.iter().fold(0, |m, &i| m | 1 << i)
}

impl Hull6 {
    /// Checks (1)-(3) of the module docs on the final exact planes of a full build.
    pub(super) fn complex_is_consistent(&mut self, points: &[[f64; D]], scale: f64) -> bool {
        let tol = COPLANAR_TOL * scale;
        let alive = self.facets.iter().filter(|f| f.alive).count();
        let Some(first) = self.facets.iter().position(|f| f.alive) else { return false };
        let (mut moment, mut total_area) = ([0.0; D], 0.0);
        // Vertex sets as bitmasks when there are at most 64 input points.
        let small = points.len() <= 64;
        for (fi, f) in self.facets.iter().enumerate().filter(|(_, f)| f.alive) {
            for k in 0..D {
                let gi = f.nb[k];
                let Some(g) = self.facets.get(gi as usize).filter(|g| g.alive && gi as usize != fi) else {
                    return false;
                };
                // g must link back to f; the ridge test runs once per pair.
                let Some(m) = g.nb.iter().position(|&x| x as usize == fi) else { return false };
                if gi < fi as u32 {
                    continue;
                }
                // g must contain the ridge f.v \ v[k] and not f's apex.
                let same_ridge = if small {
                    let (mf, mg) = (vertex_mask(&f.v), vertex_mask(&g.v));
                    (mf & !(1 << f.v[k]) & !mg) == 0 && mf & (1 << g.v[m]) == 0
                } else {
                    f.v.iter().enumerate().all(|(kk, v)| kk == k || g.v.contains(v)) && !f.v.contains(&g.v[m])
                };
                if !same_ridge {
                    return false;
                }
            }
            for (acc, x) in moment.iter_mut().zip(&f.normal) {
                *acc += f.area * x;
            }
            total_area += f.area;
        }
        // Minkowski's relation: the area-weighted outward normals of a closed boundary sum to zero.
        let imbalance = dot(&moment, &moment).sqrt();
        if imbalance.is_nan() || imbalance > MINKOWSKI_TOL * total_area {
            return false;
        }
        // Connectivity: breadth-first search over neighbours (visit marks in `rank`).
        self.rank.clear();
        self.rank.resize(self.facets.len(), 0);
        self.stack.clear();
        self.stack.push(first as u32);
        self.rank[first] = 1;
        let mut reached = 0;
        while let Some(fi) = self.stack.pop() {
            reached += 1;
            for &g in &self.facets[fi as usize].nb {
                if self.rank[g as usize] == 0 {
                    self.rank[g as usize] = 1;
                    self.stack.push(g);
                }
            }
        }
        reached == alive && self.covers_once(points, tol)
    }

    /// Check (3): the centroid of the largest facet is in no other facet's simplex.
    fn covers_once(&self, points: &[[f64; D]], tol: f64) -> bool {
        let c = self.interior;
        let mut best = (NONE, -1.0);
        for (fi, f) in self.facets.iter().enumerate() {
            if f.alive && f.area > best.1 {
                best = (fi as u32, f.area);
            }
        }
        let Some(f0) = self.facets.get(best.0 as usize) else { return false };
        let mut x0 = [0.0; D];
        for &v in &f0.v {
            for (x, p) in x0.iter_mut().zip(&points[v as usize]) {
                *x += p / D as f64;
            }
        }
        let target = Vector6::from_fn(|r, _| x0[r] - c[r]);
        for (gi, g) in self.facets.iter().enumerate() {
            if !g.alive || gi as u32 == best.0 || distance(g, &x0).abs() > tol {
                continue;
            }
            let mut a = Matrix6::zeros();
            for (j, &v) in g.v.iter().enumerate() {
                let p = &points[v as usize];
                a.set_column(j, &Vector6::from_fn(|r, _| p[r] - c[r]));
            }
            if let Some(mu) = a.lu().solve(&target)
                && mu.iter().all(|&w| w > INSIDE_TOL)
            {
                return false;
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::super::Hull6Status;
    use super::*;

    fn hypercube() -> Vec<[f64; D]> {
        (0..64u32).map(|b| std::array::from_fn(|k| if b >> k & 1 == 1 { 1.0 } else { -1.0 })).collect()
    }

    #[test]
    fn correct_hulls_pass_and_corrupted_complexes_fail() {
        let mut pts = crate::quality::signed_axes(6, 1.0);
        let mut h = Hull6::new();
        assert_eq!(h.build(&pts), Hull6Status::Full);
        assert!(h.complex_is_consistent(&pts, 1.0));
        // A facet linked to the wrong neighbour.
        let mut bad = h.clone();
        let (a, b) = {
            let mut alive = bad.facets.iter().enumerate().filter(|(_, f)| f.alive).map(|(i, _)| i);
            (alive.next().unwrap(), alive.nth(20).unwrap())
        };
        bad.facets[a].nb[0] = b as u32;
        assert!(!bad.complex_is_consistent(&pts, 1.0));
        // Two disjoint copies of the complex (a double cover passes pairing, not connectivity).
        let mut double = h.clone();
        let n = double.facets.len() as u32;
        let copies: Vec<_> = double
            .facets
            .iter()
            .map(|f| {
                let mut g = *f;
                g.nb.iter_mut().for_each(|x| *x += n);
                g
            })
            .collect();
        double.facets.extend(copies);
        assert!(!double.complex_is_consistent(&pts, 1.0));
        // Coplanar facets (the hypercube's triangulated faces) pass; a coplanar pair
        // folded onto the same side of its ridge fails.
        pts = hypercube();
        assert_eq!(h.build(&pts), Hull6Status::Full);
        assert!(h.complex_is_consistent(&pts, 6.0));
        // A fold counts one coplanar simplex with the wrong orientation: the area-weighted
        // normals then miss 2 area n. Model it on one facet of a flat face.
        let mut folded = h.clone();
        let fi = folded.facets.iter().position(|f| f.alive).unwrap();
        folded.facets[fi].area *= 3.0;
        assert!(!folded.complex_is_consistent(&pts, 6.0));
    }
}

#[cfg(test)]
mod soft_tests {
    use super::super::Hull6Status;
    use super::*;
    use crate::quality::{Contact, ContactModel, WrenchSettings, primitive_wrenches};
    use nalgebra::{Point3, Vector3};

    /// Regression: the three-soft-finger bench grasp (flat faces from the torsion pairs)
    /// must pass the complex check exactly, without a joggled retry.
    #[test]
    fn soft_finger_hulls_pass_the_check() {
        let model = ContactModel::SoftFinger { mu: 0.5, torsional_mu: 0.005 };
        let contacts: Vec<_> = [[1.0, 0.0, 0.1], [-0.5, 0.87, -0.1], [-0.5, -0.87, 0.05]]
            .iter()
            .map(|d| {
                let p = Vector3::new(d[0], d[1], d[2]).normalize() * 0.05;
                Contact::new(Point3::from(p), -p, model).unwrap()
            })
            .collect();
        for edges in [4, 8] {
            let s = WrenchSettings { cone_edges: edges, torque_scale: 0.05, ..Default::default() };
            let mut w = Vec::new();
            primitive_wrenches(&contacts, &s, &mut w).unwrap();
            let mut h = Hull6::new();
            assert_eq!(h.build(&w), Hull6Status::Full, "{edges} edges");
            assert_eq!(h.joggle(), 0.0, "{edges} edges");
            assert!(h.num_facets() > 100);
        }
    }
}
