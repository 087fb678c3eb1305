//! The overall quality of finger splitting, `Q(c, q) = w1 Q_o(c) + w2 Q_h(q)` (thesis eq. 4.2),
//! and its gradients `grad_c Q`, `grad_q Q` used by the tangent searches (4.3), (4.7).
//!
//! `Q_o` is twice the contact-triangle area (contact polygon for more than three fingers) and
//! `Q_h` the joint-centre manipulability, both from [`crate::quality::metrics`]. For three
//! contacts the gradient is analytic: with `n` the unit triangle normal,
//! `d(2A)/dc_1 = (c_2 - c_3) x n` and cyclically; other counts use central differences.

use nalgebra::{Point3, Vector3};

use crate::quality::metrics::contact_polygon_quality;

/// The objective of one hand: weights and joint limits.
#[derive(Debug, Clone)]
pub struct Objective {
    /// `w1`.
    pub w1: f64,
    /// `w2` (weight of `Q_h <= 0`).
    pub w2: f64,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl Objective {
    /// An objective over DOFs with limits `lower`, `upper`.
    pub fn new(w1: f64, w2: f64, lower: &[f64], upper: &[f64]) -> Self {
        Self { w1, w2, lower: lower.to_vec(), upper: upper.to_vec() }
    }

    /// `Q_o(c)`.
    pub fn q_o(&self, c: &[Point3<f64>]) -> f64 {
        contact_polygon_quality(c)
    }

    /// `Q_h(q) = -0.5 sum ((q - qbar) / range)^2` (0 for fixed joints).
    pub fn q_h(&self, q: &[f64]) -> f64 {
        let mut s = 0.0;
        for ((&v, &lo), &hi) in q.iter().zip(&self.lower).zip(&self.upper) {
            let range = hi - lo;
            if range > 0.0 && range.is_finite() {
                let d = (v - 0.5 * (lo + hi)) / range;
                s += d * d;
            }
        }
        -0.5 * s
    }

    /// `Q(c, q)`.
    pub fn value(&self, c: &[Point3<f64>], q: &[f64]) -> f64 {
        self.w1 * self.q_o(c) + self.w2 * self.q_h(q)
    }

    /// `grad_q Q` into `out`.
    pub fn grad_q(&self, q: &[f64], out: &mut [f64]) {
        for (d, o) in out.iter_mut().enumerate() {
            let range = self.upper[d] - self.lower[d];
            *o = if range > 0.0 && range.is_finite() {
                -self.w2 * (q[d] - 0.5 * (self.lower[d] + self.upper[d])) / (range * range)
            } else {
                0.0
            };
        }
    }

    /// `grad_c Q = w1 grad_c Q_o` into `out` (one vector per contact).
    pub fn grad_c(&self, c: &[Point3<f64>], out: &mut [Vector3<f64>]) {
        if c.len() == 3 {
            let n = (c[1] - c[0]).cross(&(c[2] - c[0]));
            let Some(n) = n.try_normalize(1e-15) else {
                out.iter_mut().for_each(|o| *o = Vector3::zeros());
                return;
            };
            for i in 0..3 {
                let (b, d) = (c[(i + 1) % 3], c[(i + 2) % 3]);
                out[i] = self.w1 * (b - d).cross(&n);
            }
            return;
        }
        let h = 1e-7;
        let mut probe = c.to_vec();
        for i in 0..c.len() {
            for a in 0..3 {
                let v = probe[i][a];
                probe[i][a] = v + h;
                let plus = contact_polygon_quality(&probe);
                probe[i][a] = v - h;
                let minus = contact_polygon_quality(&probe);
                probe[i][a] = v;
                out[i][a] = self.w1 * (plus - minus) / (2.0 * h);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd_check(c: &[Point3<f64>]) {
        let obj = Objective::new(1.0, 0.01, &[], &[]);
        let mut g = vec![Vector3::zeros(); c.len()];
        obj.grad_c(c, &mut g);
        let h = 1e-6;
        for i in 0..c.len() {
            for a in 0..3 {
                let mut p = c.to_vec();
                p[i][a] += h;
                let plus = obj.q_o(&p);
                p[i][a] -= 2.0 * h;
                let minus = obj.q_o(&p);
                let fd = (plus - minus) / (2.0 * h);
                assert!(
                    (fd - g[i][a]).abs() < 1e-6 * (1.0 + fd.abs()),
                    "contact {i} axis {a}: {fd} vs {}",
                    g[i][a]
                );
            }
        }
    }

    #[test]
    fn contact_gradient_matches_finite_differences() {
        fd_check(&[
            Point3::new(0.03, 0.01, -0.02),
            Point3::new(-0.04, 0.02, 0.01),
            Point3::new(0.01, -0.05, 0.03),
        ]);
        fd_check(&[
            Point3::new(0.05, 0.0, 0.0),
            Point3::new(0.0, 0.04, 0.001),
            Point3::new(-0.05, 0.0, -0.002),
            Point3::new(0.0, -0.06, 0.0),
        ]);
        // The triangle gradient points outward in its plane: growing the triangle raises Q_o.
        let c = [Point3::new(1.0, 0.0, 0.0), Point3::new(0.0, 1.0, 0.0), Point3::new(0.0, 0.0, 0.0)];
        let mut g = vec![Vector3::zeros(); 3];
        Objective::new(1.0, 0.0, &[], &[]).grad_c(&c, &mut g);
        assert!(g[0].x > 0.0 && g[0].z.abs() < 1e-12);
    }

    #[test]
    fn joint_gradient_matches_finite_differences_and_q_h_matches_the_metric() {
        let (lo, hi) = (vec![0.0, -1.0, 0.5], vec![2.0, 1.0, 0.5]);
        let obj = Objective::new(1.0, 0.01, &lo, &hi);
        let q = [1.7, -0.3, 0.5];
        let expect = crate::quality::joint_centre_quality(&q, &lo, &hi).unwrap();
        assert!((obj.q_h(&q) - expect).abs() < 1e-15);
        let mut g = [0.0; 3];
        obj.grad_q(&q, &mut g);
        for d in 0..3 {
            let (mut p, mut m) = (q, q);
            p[d] += 1e-6;
            m[d] -= 1e-6;
            let fd = (obj.value(&[], &p) - obj.value(&[], &m)) / 2e-6;
            assert!((fd - g[d]).abs() < 1e-9, "dof {d}: {fd} vs {}", g[d]);
        }
        assert_eq!(g[2], 0.0);
        assert!(g[0] < 0.0, "above the centre, Q rises towards it");
    }
}
