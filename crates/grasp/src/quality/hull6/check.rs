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
//! 2. no folds: across every ridge the two facets lie on opposite sides of the ridge
//!    as seen from the interior point `c`. For a strictly convex pair (each apex
//!    strictly below the other facet's plane, which the certificate gives) this holds
//!    automatically; for (near-)coplanar pairs the hyperplane through `c` and the
//!    ridge must separate the two apexes;
//! 3. covering degree one: with (1), (2) and every facet facing away from `c`, the
//!    radial projection of the complex onto a sphere around `c` covers every regular
//!    point equally often, so it suffices that the centroid of the largest facet lies
//!    in no other facet's simplex (only facets coplanar with it can contain it).
//!
//! A failure makes the build report [`super::Hull6Status::Failed`], and the caller
//! falls back to Qhull.

use nalgebra::{Matrix6, Vector6};

use super::{D, Hull6, NONE, distance, dot, plane};

/// Relative (to the coordinate scale `S`) distance below which a neighbour's apex
/// counts as coplanar with a facet and the fold test runs.
const COPLANAR_TOL: f64 = 1e-9;
/// Smallest radial barycentric weight that counts as strictly inside a simplex.
const INSIDE_TOL: f64 = 1e-9;

impl Hull6 {
    /// Checks (1)-(3) of the module docs on the final exact planes of a full build.
    pub(super) fn complex_is_consistent(&mut self, points: &[[f64; D]], scale: f64) -> bool {
        let tol = COPLANAR_TOL * scale;
        let c = self.interior;
        let alive = self.facets.iter().filter(|f| f.alive).count();
        let Some(first) = self.facets.iter().position(|f| f.alive) else { return false };
        for (fi, f) in self.facets.iter().enumerate().filter(|(_, f)| f.alive) {
            for k in 0..D {
                let gi = f.nb[k];
                let Some(g) = self.facets.get(gi as usize).filter(|g| g.alive && gi as usize != fi) else {
                    return false;
                };
                // g must link back to f; the ridge and fold tests run once per pair.
                let Some(m) = g.nb.iter().position(|&x| x as usize == fi) else { return false };
                if gi < fi as u32 {
                    continue;
                }
                // g must contain the ridge f.v \ v[k] and not f's apex.
                let shared = f.v.iter().enumerate().all(|(kk, v)| kk == k || g.v.contains(v));
                if !shared || f.v.contains(&g.v[m]) {
                    return false;
                }
                // Fold test for coplanar pairs: the hyperplane through c and the ridge
                // must separate the two apexes.
                let (af, ag) = (&points[f.v[k] as usize], &points[g.v[m] as usize]);
                if distance(f, ag).abs() <= tol {
                    let mut cone = [c; D];
                    let mut j = 1;
                    for (kk, &v) in f.v.iter().enumerate() {
                        if kk != k {
                            cone[j] = points[v as usize];
                            j += 1;
                        }
                    }
                    let Some((n, offset, _)) = plane(&cone, &[0, 1, 2, 3, 4, 5], af) else { return false };
                    if !(dot(&n, ag) + offset > 0.0) {
                        return false;
                    }
                }
            }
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
        // Coplanar facets (the hypercube's triangulated faces) pass the fold test; a
        // coplanar pair with swapped apex sides fails it.
        pts = hypercube();
        assert_eq!(h.build(&pts), Hull6Status::Full);
        assert!(h.complex_is_consistent(&pts, 6.0));
        let mut folded = h.clone();
        let (fi, k) = folded
            .facets
            .iter()
            .enumerate()
            .filter(|(_, f)| f.alive)
            .find_map(|(fi, f)| {
                (0..D).find(|&k| {
                    let g = &folded.facets[f.nb[k] as usize];
                    let m = g.nb.iter().position(|&x| x as usize == fi).unwrap();
                    distance(f, &pts[g.v[m] as usize]).abs() < 1e-12
                })
                .map(|k| (fi, k))
            })
            .unwrap();
        // Move f's apex to the neighbour's apex side by mirroring it through the ridge centroid.
        let g = folded.facets[fi].nb[k] as usize;
        let m = folded.facets[g].nb.iter().position(|&x| x as usize == fi).unwrap();
        let apex_g = folded.facets[g].v[m];
        let mut moved = pts.clone();
        let apex_f = folded.facets[fi].v[k] as usize;
        moved[apex_f] = pts[apex_g as usize];
        assert!(!folded.complex_is_consistent(&moved, 6.0));
    }
}

#[cfg(test)]
mod soft_tests {
    use super::super::Hull6Status;
    use super::*;
    use crate::quality::{Contact, ContactModel, WrenchSettings, primitive_wrenches};
    use nalgebra::{Point3, Vector3};

    /// Regression: the three-soft-finger bench grasp (flat faces from the torsion pairs)
    /// must pass the complex check, not fall back to qhull.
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
            assert!(h.num_facets() > 100);
        }
    }
}
