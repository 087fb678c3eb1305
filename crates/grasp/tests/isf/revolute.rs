//! ISF with a revolute-jaw gripper loaded from URDF: the finger motion per
//! unit DOF comes from the kinematics, not from a fixed opening vector.

use dexplan_geometry::robot::sidecar::Sidecar;
use dexplan_geometry::robot::{HandModel, RobotModel};
use dexplan_geometry::shapes::{BoxParams, ShapeSpec};
use dexplan_grasp::isf::{IsfHand, IsfObject, IsfSettings, IsfWorkspace, isf};
use nalgebra::{Isometry3, Vector3};

/// Two fingers hinged at y = +-2 cm (axes along x); the DOF is the opening
/// angle (positive opens); the inner pad faces are at y = +-1.5 cm when
/// upright (q = 0), flush with a 3 cm box. ISF starts open at q = 0.2 rad.
const URDF: &str = r#"<robot name="hinge">
  <link name="palm"><collision><origin xyz="0 0 -0.01"/><geometry><box size="0.03 0.06 0.02"/></geometry></collision></link>
  <link name="left"><collision><origin xyz="0 -0.002 0.03"/><geometry><box size="0.02 0.006 0.04"/></geometry></collision></link>
  <link name="right"><collision><origin xyz="0 0.002 0.03"/><geometry><box size="0.02 0.006 0.04"/></geometry></collision></link>
  <joint name="jl" type="revolute"><parent link="palm"/><child link="left"/><origin xyz="0 0.02 0"/>
    <axis xyz="-1 0 0"/><limit lower="-0.5" upper="0.3" effort="1" velocity="1"/></joint>
  <joint name="jr" type="revolute"><parent link="palm"/><child link="right"/><origin xyz="0 -0.02 0"/>
    <axis xyz="1 0 0"/><limit lower="-0.5" upper="0.3" effort="1" velocity="1"/><mimic joint="jl"/></joint>
</robot>"#;

const TOML: &str = r#"
palm = "palm"
approach = [0.0, 0.0, 1.0]
[[finger]]
tip = "left"
[[finger]]
tip = "right"
[[contact_surface]]
link = "left"
normal = [0.0, -1.0, 0.0]
max_angle_deg = 10.0
[[contact_surface]]
link = "right"
normal = [0.0, 1.0, 0.0]
max_angle_deg = 10.0
[initial]
jl = 0.2
"#;

#[test]
fn revolute_jaws_close_on_a_box() {
    let robot = RobotModel::from_urdf_str(URDF, None, "hinge.urdf").unwrap();
    let hand = HandModel::new(robot, Some(&Sidecar::parse(TOML, "hinge.toml").unwrap())).unwrap();
    let settings = IsfSettings { max_correspondence_distance: 0.02, ..Default::default() };
    let ih = IsfHand::new(&hand, &settings).unwrap();
    // A 3 cm wide box: the open pads must close to upright.
    let cloud = ShapeSpec::Box(BoxParams { x: 0.05, y: 0.03, z: 0.08 })
        .mesh()
        .unwrap()
        .sample_surface(4000, 2)
        .unwrap();
    let obj = IsfObject::new(&cloud).unwrap();
    let mut ws = IsfWorkspace::new(&ih);
    let start = Isometry3::new(Vector3::new(0.001, 0.001, -0.045), Vector3::zeros());
    let fit = isf(&ih, &obj, &start, &settings, &mut ws).unwrap();
    let q = fit.config.q[0];
    assert!(q.abs() < 0.02, "q {q}");
    assert!(fit.error < 1e-3, "error {}", fit.error);
    assert!(fit.contacts.iter().any(|c| c.finger == 0) && fit.contacts.iter().any(|c| c.finger == 1));
}
