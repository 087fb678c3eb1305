//! Grasp quality: contacts, wrench spaces and the metrics every planner ranks by.
//!
//! - [`contact`]: contact models (frictionless, point with friction, soft finger)
//!   and their linearised friction cones / primitive wrenches;
//! - [`grasp_map`]: grasp map `G`, hand Jacobian `J_h`, `Q_vol = sqrt(det G G^T)`
//!   and isotropy (thesis ch. 4 Fig. 4.9, ch. 7 eq. 7.2);
//! - [`hull6`], [`hull`], [`epsilon`]: the 6-D grasp wrench space (a dedicated
//!   6-D Quickhull, joggled on degenerate input) and the
//!   Ferrari-Canny epsilon (ref. [30]); [`linf`]: its L-infinity variant;
//! - [`force_closure`]: force closure by the hull and, independently, by an LP;
//! - [`exact_cone`]: force closure with the exact (Coulomb; soft fingers add the torsion bound)
//!   cones as a second-order cone program;
//! - [`metrics`]: contact-polygon quality `Q_o` and joint-centre quality `Q_h`
//!   (ch. 4 eq. 4.4, ch. 9 eq. 9.1);
//! - [`gsp`], [`extraction`]: the fast ranking metric
//!   `Q_gsp = Q_vol + 3/Q_cond + 11 Q_in` (ch. 6 eq. 6.13) and its contact
//!   extraction from a posed hand surface (k-means from
//!   [`dexplan_geometry::cluster`]);
//! - [`robust`]: robust quality averaged over perturbed configurations (ch. 6);
//! - [`report`]: every metric of one grasp, from contacts or from a hand
//!   configuration on an object cloud (extraction + robust quality).
//!
//! Degenerate grasps never fail: a wrench set without 6-D interior has
//! epsilon 0, volume 0 and is not in force closure.

pub mod contact;
pub mod epsilon;
pub mod exact_cone;
pub mod extraction;
mod facet_plane;
pub mod force_closure;
pub mod grasp_map;
pub mod gsp;
pub mod hull;
pub mod hull6;
pub mod linf;
pub mod metrics;
pub mod report;
pub mod robust;

pub use contact::{Contact, ContactModel, WrenchSettings, characteristic_length, primitive_wrenches};
pub use epsilon::{
    QualityScratch, WrenchSpace, contact_centroid, ferrari_canny_epsilon, ferrari_canny_epsilon_with,
};
pub use exact_cone::{ExactForceClosure, force_closure_exact, is_force_closure_exact};
pub use extraction::{ContactExtractor, ExtractionSettings};
pub use force_closure::{LpForceClosure, force_closure_lp, is_force_closure, is_force_closure_lp, ray_depth};
pub use grasp_map::{GraspMap, hand_jacobian};
pub use gsp::{GspQuality, GspSettings, gsp_quality, gsp_quality_with};
pub use hull::WrenchHull;
pub use hull6::{Hull6, Hull6Status};
pub use linf::{ferrari_canny_epsilon_inf, ferrari_canny_epsilon_inf_with};
pub use metrics::{contact_polygon_quality, convex_hull_2d, cross_2d, joint_centre_quality};
pub use report::{EvaluatorSettings, GraspEvaluator, GraspMetrics, RobustMetrics};
pub use robust::{RobustSettings, robust_quality, robust_quality_per_dof};

/// `+-scale e_k` for the first `axes` of the six wrench axes: the cross-polytope (all six) and its flat
/// slices, the analytic cases of the hull and force-closure tests.
#[cfg(test)]
pub(crate) fn signed_axes(axes: usize, scale: f64) -> Vec<[f64; 6]> {
    let mut pts = Vec::with_capacity(2 * axes);
    for k in 0..axes {
        for s in [-1.0, 1.0] {
            let mut p = [0.0; 6];
            p[k] = s * scale;
            pts.push(p);
        }
    }
    pts
}
