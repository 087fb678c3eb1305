//! Palm pose optimisation, PPO (thesis ch. 4, Alg. 5): with the contacts fixed on the object,
//! the object moves relative to the palm. The tangent step (4.7) under the grasping constraint
//! `G^T V = J_h qdot` (4.6) is solved in closed form (4.8):
//! `d_c = G (G^T G + J_h J_h^T)^-1 J_h grad_q Q^T`, `d_q = grad_q Q^T - J_h^T (..)^-1 J_h grad_q Q^T`,
//! `V_des = sigma_ppo d_c / ||d_q||`; the object pose follows the SE(3) exponential (4.9) and the
//! fingertips track the moved contacts and their velocities (4.10),
//! `qdot = J^-1 (v_c + K_ppo (c_des - f))`.
//!
//! The object is kept fixed in the world and the palm moves by the inverse motion (the thesis's
//! "relativity of motion"); `G` uses the object centre as reference point and point contacts
//! (three force rows per finger).

use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, Point3, Translation3, UnitQuaternion, Vector3, Vector6,
};

use crate::error::Result;
use crate::splitting::context::{Context, Lap, SplitState, StageTimes};
use crate::splitting::cpo::{StageResult, StopReason, Workspace};
use crate::splitting::fingers::{damped_solve, damped_spd_solve};

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The SE(3) exponential of the twist `xi = (v, w)` about `pivot` (axes of the world): the motion
/// `x -> pivot + R (x - pivot) + t`, with `R = exp(w^)` and `t = V(w) v` (eq. 4.9).
pub fn twist_motion(xi: &Vector6<f64>, pivot: &Point3<f64>) -> Isometry3<f64> {
    let v = Vector3::new(xi[0], xi[1], xi[2]);
    let w = Vector3::new(xi[3], xi[4], xi[5]);
    let theta = w.norm();
    let wx = skew(&w);
    let vm = if theta < 1e-9 {
        Matrix3::identity() + wx * 0.5
    } else {
        Matrix3::identity()
            + wx * ((1.0 - theta.cos()) / (theta * theta))
            + wx * wx * ((theta - theta.sin()) / (theta * theta * theta))
    };
    let rot = UnitQuaternion::from_scaled_axis(w);
    Translation3::from(pivot.coords + vm * v) * rot * Translation3::from(-pivot.coords)
}

/// The PPO tangent step (4.8): `(V_des, qdot_des)` for contacts `c`, point Jacobian `jac` and
/// joint gradient `grad_q`; `None` when `d_q` vanishes (converged).
pub fn tangent_step(
    ctx: &Context,
    c: &[Point3<f64>],
    jac: &DMatrix<f64>,
    grad_q: &DVector<f64>,
) -> Option<(Vector6<f64>, DVector<f64>)> {
    let nf = c.len();
    // G^T: contact velocity v_i = v + w x (c_i - p) = [I, -(c_i - p)^] V.
    let mut gt = DMatrix::zeros(3 * nf, 6);
    for (i, ci) in c.iter().enumerate() {
        gt.view_mut((3 * i, 0), (3, 3)).copy_from(&Matrix3::identity());
        gt.view_mut((3 * i, 3), (3, 3)).copy_from(&(-skew(&(ci - ctx.centre))));
    }
    let m = &gt * gt.transpose() + jac * jac.transpose();
    let jg = jac * grad_q;
    let y = damped_spd_solve(m, &jg, ctx.settings.damping);
    let d_c = gt.transpose() * &y;
    let d_q = grad_q - jac.transpose() * y;
    let nq = d_q.norm();
    if nq.is_nan() || nq <= 1e-12 * (1.0 + grad_q.norm()) {
        return None;
    }
    let scale = ctx.settings.sigma_ppo / nq;
    Some((Vector6::from_iterator(d_c.iter().map(|v| v * scale)), d_q * scale))
}

/// Runs Alg. 5 from `state` (contacts fixed on the object); appends accepted qualities to `profile`.
pub fn ppo(
    ctx: &Context,
    state: &mut SplitState,
    ws: &mut Workspace,
    profile: &mut Vec<f64>,
) -> Result<StageResult> {
    let s = ctx.settings;
    let nf = state.c.len();
    let nd = state.config.q.len();
    let mut times = StageTimes::default();
    let mut lap = Lap::start();
    let mut out = StageResult { iterations: 0, searches: 0, times, stop: StopReason::MaxIterations };
    let mut grad = DVector::zeros(nd);
    while out.iterations < s.max_inner {
        out.searches += 1;
        ctx.hand.tips(&state.config, &state.tip_points, &mut ws.cur)?;
        ctx.hand.objective().grad_q(state.config.q.as_slice(), grad.as_mut_slice());
        let step = tangent_step(ctx, &state.c, &ws.cur.jac, &grad);
        times.tangent += lap.lap();
        let Some((v_des, _)) = step else {
            out.stop = StopReason::Converged;
            break;
        };
        // (4.9): the object moves by exp(V T_s); the contacts move with it.
        let xi = v_des * s.t_s;
        let motion = twist_motion(&xi, &ctx.centre);
        let v = Vector3::new(v_des[0], v_des[1], v_des[2]);
        let w = Vector3::new(v_des[3], v_des[4], v_des[5]);
        let pivot = motion * ctx.centre;
        let mut e = DVector::zeros(3 * nf);
        for i in 0..nf {
            let c_des = motion * state.c[i];
            let v_c = v + w.cross(&(c_des - pivot));
            e.fixed_rows_mut::<3>(3 * i).copy_from(&(v_c + (c_des - ws.cur.f[i]) * s.k_ppo));
        }
        let qdot = damped_solve(&ws.cur.jac, &e, s.damping);
        let mut q = &state.config.q + qdot * s.t_s;
        ctx.hand.clamp(&mut q);
        // Keep the object in place: the palm moves by the inverse motion.
        let palm = motion.inverse() * state.config.palm;
        let trial = dexplan_geometry::robot::HandConfig { palm, q };
        ctx.hand.fingertips(&trial, &state.tip_points, &mut ws.trial)?;
        let quality = ctx.quality(&state.c, trial.q.as_slice());
        let gain = quality - state.quality;
        let misaligned = ctx.misaligned(&ws.mis_bounds, &ws.trial.n_f, &state.n);
        times.projection += lap.lap();
        let (collide, _) = ctx.collides(ws.depth_bound, &trial, &mut ws.trial)?;
        times.collision += lap.lap();
        if gain <= s.delta_p || misaligned || collide {
            out.stop = StopReason::rejected(collide, misaligned);
            break;
        }
        state.config = trial;
        state.quality = quality;
        ctx.hand.select_tip_points(&ws.trial.poses, &state.c, &state.n, &mut state.tip_points);
        profile.push(quality);
        out.iterations += 1;
    }
    out.times = times;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn twist_motion_is_the_se3_exponential() {
        // A pure rotation about z through the pivot keeps the pivot and rotates the rest.
        let p = Point3::new(0.1, -0.2, 0.3);
        let m = twist_motion(&Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2), &p);
        assert!((m * p - p).norm() < 1e-12);
        let x = m * Point3::new(1.1, -0.2, 0.3);
        assert!((x - Point3::new(0.1, 0.8, 0.3)).norm() < 1e-12, "{x}");
        // A screw: rotation w and velocity v along w translate by v along the axis.
        let m = twist_motion(&Vector6::new(0.0, 0.0, 0.5, 0.0, 0.0, 1.0), &Point3::origin());
        assert!((m.translation.vector - Vector3::new(0.0, 0.0, 0.5)).norm() < 1e-12);
        // Small twists: the point velocity is v + w x (x - p) (first order).
        let xi = Vector6::new(1e-7, -2e-7, 3e-7, 2e-7, 1e-7, -1e-7);
        let x = Point3::new(0.3, 0.1, -0.2);
        let moved = twist_motion(&xi, &p) * x;
        let v = Vector3::new(xi[0], xi[1], xi[2]);
        let w = Vector3::new(xi[3], xi[4], xi[5]);
        assert!(((moved - x) - (v + w.cross(&(x - p)))).norm() < 1e-13);
    }
}
