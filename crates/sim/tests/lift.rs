//! Lift-test and world sanity tests (issue 6).

use dexplan_geometry::robot::{HandConfig, HandModel};
use dexplan_sim::*;
use nalgebra::{DVector, Isometry3, Point3, Vector3};

fn jaw_grasp(offset: Vector3<f64>) -> (HandModel, HandConfig, LiftObject) {
    let hand = HandModel::builtin("parallel-jaw").unwrap();
    // Palm above the box, approach (palm z) pointing down; q = half the box width.
    let palm = Isometry3::from_parts(
        (Vector3::new(0.0, 0.0, 0.035) + offset).into(),
        nalgebra::UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
    );
    let config = HandConfig { palm, q: DVector::from_element(1, 0.015) };
    let object = LiftObject {
        name: "box".into(),
        shape: ObjectShape::cuboid(Vector3::new(0.015, 0.015, 0.03)).unwrap(),
        pose: Isometry3::identity(),
    };
    (hand, config, object)
}

#[test]
fn parallel_jaw_holds_a_box_and_closing_on_air_drops_it() {
    let (hand, config, object) = jaw_grasp(Vector3::zeros());
    let settings = LiftSettings::default();
    let r = lift_test(&hand, &config, &object, &settings, None).unwrap();
    eprintln!("{r:?}");
    assert_eq!(r.outcome, LiftOutcome::Held, "{r:?}");
    assert!(r.slip_distance < 0.002 && r.object_rise > 0.09, "{r:?}");
    assert_eq!(r.links_in_contact, 2);
    let (hand, config, object) = jaw_grasp(Vector3::new(0.12, 0.0, 0.0));
    let r = lift_test(&hand, &config, &object, &settings, None).unwrap();
    eprintln!("{r:?}");
    assert_eq!(r.outcome, LiftOutcome::Dropped, "{r:?}");
}
