//! Iterative palm-finger optimisation (IPFO, thesis ch. 2, Alg. 1).
//!
//! For fixed correspondences `(p_i, q_i)` with finger normals `n^p_i` and
//! object normals `n^q_i`, IPFO minimises
//! `E(R, t, dq) = sum_i ((R (p_i + u_i dq - c) + c + t - q_i)^T n^q_i)^2
//!              + alpha^2 sum_i ((R n^p_i)^T n^q_i + 1)^2` (eqs. 2.7-2.9)
//! subject to `q + dq` in the joint range, alternating
//!
//! * the **palm step** (eq. 2.10): the small-angle linearisation `R ~ I + r^`
//!   about the current estimate gives one least-squares row per pair,
//!   `a_i = [((x_i - c') x n^q_i)^T, n^q_i^T]`, `b_i = (q_i - x_i)^T n^q_i`
//!   (eq. 2.5 with the displaced point `x_i`), plus the normal-alignment rows
//!   `a = [alpha (m_i x n^q_i)^T, 0]`, `b = -alpha (m_i^T n^q_i + 1)` with
//!   `m_i = R n^p_i`. The 6 x 6 normal equations are solved with a small
//!   unit-consistent Levenberg damping (degenerate pairs never give NaN, and
//!   unconstrained directions do not take noise-driven steps), and the rotation is
//!   re-orthonormalised by composing the exact `exp(r)`;
//! * the **finger step** (eqs. 2.11-2.13): with `(R, t)` fixed, the optimal
//!   DOF change is the clamped 1-D least-squares solution
//!   `dq = clamp(-sum a_i b_i / sum a_i^2)`, `a_i = (R u_i)^T n^q_i`.
//!
//! Generalisation of eq. 2.6: the thesis moves finger `j` by `(-1)^j v dd / 2`;
//! here every point carries its own displacement per unit DOF `u_i = dp_i/dq`
//! (from the kinematics), which equals `+-v` for a symmetric prismatic gripper
//! whose DOF is half the width, and handles revolute or asymmetric jaws too.
//!
//! Iteration stops when the error reduction is at most `Delta_e` (Alg. 1,
//! line 3), or at most `relative_delta` times the error before the iteration,
//! or after a safety cap. The relative test is an addition to Alg. 1: `E` is a
//! sum over pairs dominated (on curved pads) by `alpha^2` times the normal
//! misalignment, so the absolute `Delta_e` = 1e-5 m^2 means a different
//! convergence level for every pair count and misalignment; the Levenberg
//! damped palm steps then lower `E` by 1-3 % per iteration for tens of
//! iterations (the cap) without moving the fingers measurably. Stopping when an
//! iteration gains less than a fixed fraction is scale-free and hands over to
//! the next ISF iteration, which re-matches the correspondences anyway
//! (`IsfSettings::ipfo_relative_tolerance`, off by default).
//! [`Ipfo::solve`] does not allocate.

use nalgebra::{Matrix6, Point3, Rotation3, UnitQuaternion, Vector3, Vector6};

/// One correspondence fed to IPFO (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitPair {
    /// Finger (source) point at the current configuration.
    pub p: Point3<f64>,
    /// Displacement of `p` per unit DOF change (`dp/dq`); zero for pure registration.
    pub u: Vector3<f64>,
    /// Outward unit normal of the finger surface at `p`.
    pub np: Vector3<f64>,
    /// Object (target) point.
    pub q: Point3<f64>,
    /// Outward unit normal of the object at `q`.
    pub nq: Vector3<f64>,
}

/// Parameters of one IPFO call.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IpfoParams {
    /// Normal-alignment weight `alpha` (eq. 2.9).
    pub alpha: f64,
    /// Stop when the error reduction is at most this (`Delta_e`, m^2).
    pub delta_e: f64,
    /// Also stop when the error reduction is at most this fraction of the
    /// error before the iteration (0: the absolute test of Alg. 1 only).
    pub relative_delta: f64,
    /// Safety cap on iterations.
    pub max_iterations: usize,
    /// Allowed DOF change `[dq_min, dq_max]` (contains 0).
    pub dq_range: [f64; 2],
    /// Largest translation of one palm step (m; trust region, `INFINITY` for none).
    pub max_translation: f64,
    /// Levenberg damping of the palm step relative to the per-pair stiffness
    /// ([`DEFAULT_DAMPING`] for ISF; near 0 for plain ICP, whose well-posed
    /// rigid problems converge fastest undamped).
    pub damping: f64,
    /// Largest total rotation of one call (rad; trust region over all its
    /// iterations, `INFINITY` for none).
    pub max_rotation: f64,
}

impl IpfoParams {
    /// Exactly one undamped point-to-plane palm step with the DOF frozen and no trust region: the
    /// reference that rigid registration's fast palm step must reproduce.
    pub fn single_rigid_step() -> Self {
        Self {
            alpha: 0.0,
            delta_e: 0.0,
            relative_delta: 0.0,
            max_iterations: 1,
            dq_range: [0.0, 0.0],
            max_translation: f64::INFINITY,
            damping: 1e-9,
            max_rotation: f64::INFINITY,
        }
    }
}

/// The optimised incremental motion: `x -> rotation (x - centre) + centre + translation`
/// applied to points displaced by `u dq`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IpfoResult {
    /// Rotation `R*`.
    pub rotation: UnitQuaternion<f64>,
    /// Rotation centre `c` (centroid of the finger points).
    pub centre: Point3<f64>,
    /// Translation `t*`.
    pub translation: Vector3<f64>,
    /// DOF change `dq*`.
    pub dq: f64,
    /// Final error `E` (m^2).
    pub error: f64,
    /// Error before the first step (m^2).
    pub initial_error: f64,
    /// Palm-finger iterations run.
    pub iterations: usize,
}

impl IpfoResult {
    /// The palm motion as an isometry (world frame).
    pub fn motion(&self) -> nalgebra::Isometry3<f64> {
        let c = self.centre.coords;
        nalgebra::Isometry3::from_parts((c + self.translation).into(), self.rotation)
            * nalgebra::Translation3::from(-c)
    }
}

/// IPFO solver (holds no per-call heap data; reusable).
#[derive(Debug, Clone, Default)]
pub struct Ipfo;

/// Default Levenberg damping factor of ISF (relative to the per-pair stiffness scale).
/// Measured on the Table 2.1 objects (`examples/isf_profile.rs`): 0.01 let
/// the palm swing by up to 170 degrees per ISF iteration about directions
/// the point-to-plane rows leave free (sliding along a cylinder), so ISF needed
/// ~60 finest-level iterations per sample; 1.0 keeps the collision-free rate
/// and needs ~4x fewer iterations (4x faster plans); 3.0 and more raised the
/// final fitting error. The price: on a flat box face the damped steps stop
/// ~0.4 mm short of the exact fit (0.01: exact).
pub const DEFAULT_DAMPING: f64 = 1.0;
/// Largest rotation (rad) of one palm step (trust region for the small-angle model).
pub(crate) const MAX_STEP_ANGLE: f64 = 0.3;

impl Ipfo {
    /// A solver.
    pub fn new() -> Self {
        Self
    }

    /// Runs Alg. 1 on `pairs`. Empty input gives the identity motion.
    pub fn solve(&mut self, pairs: &[FitPair], params: &IpfoParams) -> IpfoResult {
        let centre = centroid(pairs);
        let mut res = IpfoResult {
            rotation: UnitQuaternion::identity(),
            centre,
            translation: Vector3::zeros(),
            dq: 0.0,
            error: 0.0,
            initial_error: 0.0,
            iterations: 0,
        };
        if pairs.is_empty() {
            return res;
        }
        let alpha = if params.alpha.is_finite() { params.alpha } else { 0.0 };
        let (lo, hi) = (params.dq_range[0].min(0.0), params.dq_range[1].max(0.0));
        let radius2 = pairs.iter().map(|p| (p.p - centre).norm_squared()).sum::<f64>() / pairs.len() as f64;
        let mut rot = Rotation3::identity();
        let mut err = energy(pairs, &rot, &centre, &res.translation, 0.0, alpha);
        res.initial_error = err;
        let mut prev = f64::INFINITY;
        let mut capped = false;
        let rel = if params.relative_delta.is_finite() { params.relative_delta.max(0.0) } else { 0.0 };
        let tolerance =
            |prev: f64| if prev.is_finite() { params.delta_e.max(rel * prev) } else { params.delta_e };
        while !capped && prev - err > tolerance(prev) && res.iterations < params.max_iterations.max(1) {
            prev = err;
            res.iterations += 1;
            // Palm step (eq. 2.10), linearised about the current estimate.
            let cp = centre + res.translation;
            let mut up: Upper = [0.0; 21];
            let mut atb = Vector6::<f64>::zeros();
            for pr in pairs {
                let x = rot * (pr.p + pr.u * res.dq - centre) + cp.coords;
                let a = row((x - cp.coords).cross(&pr.nq), pr.nq);
                let b = (pr.q - Point3::from(x)).dot(&pr.nq);
                add_outer(&mut up, &a);
                atb += a * b;
                if alpha > 0.0 {
                    let m = rot * pr.np;
                    let an = row(m.cross(&pr.nq) * alpha, Vector3::zeros());
                    // The row's translation part is zero: only the rotation block changes.
                    add_outer_rotation(&mut up, &an);
                    let bn = -alpha * (m.dot(&pr.nq) + 1.0);
                    for k in 0..3 {
                        atb[k] += an[k] * bn;
                    }
                }
            }
            let mut ata = full_matrix(&up);
            // Unit-consistent Levenberg damping: translations against the
            // pair count, rotations against the pair count times the squared
            // RMS radius of the points about the centre, so directions the
            // correspondences do not constrain (e.g. rotation about a
            // cylinder's axis) cannot take huge noise-driven steps.
            let m = pairs.len() as f64;
            let damping = if params.damping.is_finite() { params.damping.max(0.0) } else { DEFAULT_DAMPING };
            let lt = damping * m + 1e-300;
            let lr = damping * m * radius2 + 1e-300;
            for k in 0..3 {
                ata[(k, k)] += lr;
                ata[(k + 3, k + 3)] += lt;
            }
            if let Some(ch) = ata.cholesky() {
                let x = ch.solve(&atb);
                let r = Vector3::new(x[0], x[1], x[2]);
                let dt = Vector3::new(x[3], x[4], x[5]);
                let len = dt.norm();
                let dt = if len > params.max_translation { dt * (params.max_translation / len) } else { dt };
                let angle = r.norm();
                let r = if angle > MAX_STEP_ANGLE { r * (MAX_STEP_ANGLE / angle) } else { r };
                if r.iter().chain(dt.iter()).all(|v| v.is_finite()) {
                    rot = UnitQuaternion::from_scaled_axis(r).to_rotation_matrix() * rot;
                    res.translation += dt;
                    let total = rot.angle();
                    if total > params.max_rotation {
                        rot = Rotation3::from_scaled_axis(rot.scaled_axis() * (params.max_rotation / total));
                        capped = true;
                    }
                }
            }
            // Finger step (eqs. 2.11-2.13); skipped when the DOF may not move (registration).
            if hi > lo {
                let (mut saa, mut sab) = (0.0, 0.0);
                for pr in pairs {
                    let x0 = rot * (pr.p - centre) + centre.coords + res.translation;
                    let a = (rot * pr.u).dot(&pr.nq);
                    let b = (Point3::from(x0) - pr.q).dot(&pr.nq);
                    saa += a * a;
                    sab += a * b;
                }
                if saa > 1e-18 {
                    let dq = -sab / saa;
                    if dq.is_finite() {
                        res.dq = dq.clamp(lo, hi);
                    }
                }
            }
            err = energy(pairs, &rot, &centre, &res.translation, res.dq, alpha);
            if !err.is_finite() {
                break;
            }
        }
        res.rotation = UnitQuaternion::from_rotation_matrix(&rot);
        res.error = err;
        res
    }
}

/// Upper triangle of the 6 x 6 normal matrix, packed by columns: entry `(i, j)`, `i <= j`, at
/// `j (j + 1) / 2 + i`.
type Upper = [f64; 21];

/// Adds the upper triangle of `a a^T` to `up`. With [`full_matrix`] after the sum this gives exactly
/// (bit for bit) the full `ata += a a^T`: each entry sees the same products `a_i a_j = a_j a_i` in the
/// same order. Half the multiply-adds of the normal equations (eq. 2.10).
#[inline]
fn add_outer(up: &mut Upper, a: &Vector6<f64>) {
    up[0] += a[0] * a[0];
    up[1] += a[0] * a[1];
    up[2] += a[1] * a[1];
    up[3] += a[0] * a[2];
    up[4] += a[1] * a[2];
    up[5] += a[2] * a[2];
    up[6] += a[0] * a[3];
    up[7] += a[1] * a[3];
    up[8] += a[2] * a[3];
    up[9] += a[3] * a[3];
    up[10] += a[0] * a[4];
    up[11] += a[1] * a[4];
    up[12] += a[2] * a[4];
    up[13] += a[3] * a[4];
    up[14] += a[4] * a[4];
    up[15] += a[0] * a[5];
    up[16] += a[1] * a[5];
    up[17] += a[2] * a[5];
    up[18] += a[3] * a[5];
    up[19] += a[4] * a[5];
    up[20] += a[5] * a[5];
}

/// [`add_outer`] for a row whose translation part (entries 3..6) is zero: only the rotation block
/// changes (the full product would add `+-0` elsewhere, which leaves the sums unchanged: they start
/// at `+0` and never become `-0`).
#[inline]
fn add_outer_rotation(up: &mut Upper, a: &Vector6<f64>) {
    up[0] += a[0] * a[0];
    up[1] += a[0] * a[1];
    up[2] += a[1] * a[1];
    up[3] += a[0] * a[2];
    up[4] += a[1] * a[2];
    up[5] += a[2] * a[2];
}

/// The symmetric matrix of a packed upper triangle.
#[inline]
fn full_matrix(up: &Upper) -> Matrix6<f64> {
    Matrix6::from_column_slice(&[
        up[0], up[1], up[3], up[6], up[10], up[15], up[1], up[2], up[4], up[7], up[11], up[16], up[3], up[4],
        up[5], up[8], up[12], up[17], up[6], up[7], up[8], up[9], up[13], up[18], up[10], up[11], up[12],
        up[13], up[14], up[19], up[15], up[16], up[17], up[18], up[19], up[20],
    ])
}

fn row(a: Vector3<f64>, b: Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

fn centroid(pairs: &[FitPair]) -> Point3<f64> {
    if pairs.is_empty() {
        return Point3::origin();
    }
    let s = pairs.iter().fold(Vector3::zeros(), |acc, p| acc + p.p.coords);
    Point3::from(s / pairs.len() as f64)
}

/// `E(R, t, dq)` of eq. 2.9a.
fn energy(
    pairs: &[FitPair],
    rot: &Rotation3<f64>,
    centre: &Point3<f64>,
    t: &Vector3<f64>,
    dq: f64,
    alpha: f64,
) -> f64 {
    let mut e = 0.0;
    for pr in pairs {
        let x = rot * (pr.p + pr.u * dq - centre) + centre.coords + t;
        let d = (Point3::from(x) - pr.q).dot(&pr.nq);
        let n = (rot * pr.np).dot(&pr.nq) + 1.0;
        e += d * d + alpha * alpha * n * n;
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Isometry3;

    fn params() -> IpfoParams {
        IpfoParams {
            alpha: 0.01,
            delta_e: 1e-14,
            relative_delta: 0.0,
            max_iterations: 100,
            dq_range: [-0.01, 0.01],
            max_translation: f64::INFINITY,
            damping: 1e-6,
            max_rotation: f64::INFINITY,
        }
    }

    /// Two parallel planes x = -w and x = +w; finger points on x = +-(w0),
    /// moving apart along +-x per unit q.
    fn slab_pairs(w_obj: f64, w_finger: f64, offset: Vector3<f64>) -> Vec<FitPair> {
        let mut out = Vec::new();
        for s in [-1.0, 1.0] {
            for i in 0..5 {
                for j in 0..5 {
                    let (y, z) = (i as f64 * 0.002, j as f64 * 0.002);
                    let p = Point3::new(s * w_finger, y, z) + offset;
                    let q = Point3::new(s * w_obj, y + offset.y, z + offset.z);
                    out.push(FitPair {
                        p,
                        u: Vector3::new(s, 0.0, 0.0),
                        np: Vector3::new(-s, 0.0, 0.0),
                        q,
                        nq: Vector3::new(s, 0.0, 0.0),
                    });
                }
            }
        }
        out
    }

    /// The packed symmetric accumulation equals the full outer-product sums bit for bit.
    #[test]
    fn packed_normal_equations_match_the_full_outer_products() {
        let mut full = Matrix6::<f64>::zeros();
        let mut up: Upper = [0.0; 21];
        for k in 0..40 {
            let v = |i: usize| ((k * 7 + i * 13) as f64 * 0.37).sin() * 10f64.powi((k % 5) as i32 - 2);
            let a = Vector6::from_fn(|i, _| v(i));
            full += a * a.transpose();
            add_outer(&mut up, &a);
            let an = row(Vector3::new(v(6), v(7), v(8)), Vector3::zeros());
            full += an * an.transpose();
            add_outer_rotation(&mut up, &an);
        }
        assert_eq!(full_matrix(&up), full);
    }

    #[test]
    fn finger_and_palm_recover_a_slab() {
        // Object faces at +-8 mm; fingers at +-10 mm shifted 1.5 mm along x.
        let pairs = slab_pairs(0.008, 0.010, Vector3::new(0.0015, 0.0, 0.0));
        let r = Ipfo::new().solve(&pairs, &params());
        assert!(r.error < 1e-12, "error {}", r.error);
        assert!((r.dq + 0.002).abs() < 1e-9, "dq {}", r.dq);
        let m = r.motion();
        let moved = m * (pairs[0].p + pairs[0].u * r.dq);
        assert!((moved.x + 0.008).abs() < 1e-9);
    }

    #[test]
    fn the_relative_test_stops_slow_damped_descents_and_keeps_fast_ones() {
        // Heavy damping: each palm step covers ~2 % of the way to the optimum, so the
        // error falls ~4 % per iteration and the absolute test runs to the cap.
        let pairs = slab_pairs(0.008, 0.008, Vector3::new(0.0015, 0.0, 0.0));
        let slow = IpfoParams { damping: 50.0, dq_range: [0.0, 0.0], max_iterations: 60, ..params() };
        let absolute = Ipfo::new().solve(&pairs, &slow);
        let relative = Ipfo::new().solve(&pairs, &IpfoParams { relative_delta: 0.05, ..slow });
        assert_eq!(absolute.iterations, 60);
        assert!(relative.iterations < 5, "{}", relative.iterations);
        assert!(relative.error < relative.initial_error && absolute.error < relative.error);
        // A well-conditioned fit converges in one step either way, to the same optimum.
        let fast = slab_pairs(0.008, 0.010, Vector3::new(0.0015, 0.0, 0.0));
        let a = Ipfo::new().solve(&fast, &params());
        let r = Ipfo::new().solve(&fast, &IpfoParams { relative_delta: 0.05, ..params() });
        assert!(r.error < 1e-12 && (r.dq - a.dq).abs() < 1e-12, "{} {}", r.error, r.dq);
    }

    #[test]
    fn dq_is_clamped_to_the_range() {
        let pairs = slab_pairs(0.002, 0.010, Vector3::zeros());
        let mut p = params();
        p.dq_range = [-0.003, 0.003];
        let r = Ipfo::new().solve(&pairs, &p);
        assert!((r.dq + 0.003).abs() < 1e-12);
        assert!(r.error > 0.0);
    }

    #[test]
    fn rigid_point_to_plane_registration_recovers_a_small_motion() {
        // Points on three orthogonal planes (well-posed), moved by a small motion.
        let mut pairs = Vec::new();
        let truth = Isometry3::new(Vector3::new(0.002, -0.001, 0.0015), Vector3::new(0.02, -0.03, 0.01));
        for k in 0..3 {
            for i in 0..6 {
                for j in 0..6 {
                    let mut c = [0.0; 3];
                    c[(k + 1) % 3] = i as f64 * 0.01;
                    c[(k + 2) % 3] = j as f64 * 0.01;
                    let q = Point3::new(c[0], c[1], c[2]);
                    let mut n = Vector3::zeros();
                    n[k] = -1.0;
                    let p = truth.inverse() * q;
                    pairs.push(FitPair { p, u: Vector3::zeros(), np: -n, q, nq: n });
                }
            }
        }
        let mut prm = params();
        prm.alpha = 0.0;
        let r = Ipfo::new().solve(&pairs, &prm);
        let m = r.motion();
        for pr in &pairs {
            assert!((m * pr.p - pr.q).dot(&pr.nq).abs() < 1e-7);
        }
        assert_eq!(r.dq, 0.0);
    }

    #[test]
    fn degenerate_input_is_finite() {
        let p = Point3::new(0.0, 0.0, 0.0);
        let pairs =
            vec![FitPair { p, u: Vector3::zeros(), np: Vector3::zeros(), q: p, nq: Vector3::zeros() }; 3];
        let r = Ipfo::new().solve(&pairs, &params());
        assert!(r.error.is_finite() && r.translation.iter().all(|v| v.is_finite()));
        let r = Ipfo::new().solve(&[], &params());
        assert_eq!(r.iterations, 0);
    }
}
