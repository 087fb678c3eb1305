//! The ch. 7 architecture for spatial grasps (thesis section 7.2 "general 3D manipulation",
//! ch. 8.5 four-finger cylinder task): 6-D grasp map and hand Jacobian ([`grasp`]), the MIC
//! controller tick with the `d_c = 3` force QP ([`controller`]) and the cylinder run loop with
//! settling times ([`run`]). The planar modules stay as they are.

pub mod controller;
pub mod grasp;
pub mod run;

pub use controller::{SpatialController, SpatialGains, SpatialSettings, SpatialTick};
pub use grasp::{SpatialContact, SpatialGrasp, contact_frame, rotation_error};
pub use run::{
    CylinderRunSettings, SpatialRunResult, SpatialSweepPoint, pose_error, run_cylinder, run_cylinder_sweep,
    settling_time_axes,
};
