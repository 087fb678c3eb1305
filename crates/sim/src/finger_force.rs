//! The grip-force limit of a simulated hand: each DOF's servo may push its
//! fingertips with at most a stated force.
//!
//! A DOF's effort limit (torque for a revolute joint, force for a prismatic
//! one) becomes a fingertip force through the DOF's lever: by virtual work,
//! `tau q_dot = sum_i F v_i`, so a force `F` at every fingertip the DOF moves
//! needs `tau = F sum_i |dp_i/dq|`. The fingertip speeds `dp_i/dq` come from
//! central differences of the forward kinematics at the built configuration,
//! so mimic chains (four-bar linkages written as mimic joints) are included.
//!
//! Why a limit: vendor URDFs often carry placeholder efforts (the Robotiq
//! 2F-85 descriptions say 1000, meant as nothing in particular), and a servo
//! that squeezes a 50 g object with kilonewtons makes the rigid-contact solver
//! eject it instead of holding it. Real grippers push tens to a few hundred
//! newtons per finger (SMC LEHF20 ~40 N, Franka Hand 70 N continuous,
//! Robotiq 2F-85 20-235 N).

use dexplan_geometry::robot::HandModel;
use nalgebra::{Isometry3, Point3};

use crate::error::Result;

/// Central-difference step of the lever (rad or m).
const STEP: f64 = 1e-4;

/// The lever of every actuated DOF at `q_act`: the sum over the fingers the
/// DOF moves of the speed of the fingertip (the centre of its collision
/// geometry, or its origin) per unit DOF rate (m/rad, or 1 per finger for a
/// prismatic DOF).
pub(crate) fn dof_levers(model: &HandModel, q_act: &[f64]) -> Result<Vec<f64>> {
    let robot = model.robot();
    let tips: Vec<(usize, Point3<f64>, Vec<usize>)> = model
        .fingers()
        .iter()
        .map(|f| {
            let link = &robot.links()[f.tip];
            let centre = if link.collisions.is_empty() {
                Point3::origin()
            } else {
                let sum = link
                    .collisions
                    .iter()
                    .fold(Point3::origin().coords, |a, g| a + g.centre_in_link().coords);
                Point3::from(sum / link.collisions.len() as f64)
            };
            (f.tip, centre, f.dofs.clone())
        })
        .collect();
    let mut plus = vec![Isometry3::identity(); robot.num_links()];
    let mut minus = plus.clone();
    let mut q = q_act.to_vec();
    let mut levers = vec![0.0; q_act.len()];
    for (d, lever) in levers.iter_mut().enumerate() {
        q[d] = q_act[d] + STEP;
        robot.link_poses(&Isometry3::identity(), &q, &mut plus)?;
        q[d] = q_act[d] - STEP;
        robot.link_poses(&Isometry3::identity(), &q, &mut minus)?;
        q[d] = q_act[d];
        *lever = tips
            .iter()
            .filter(|(_, _, dofs)| dofs.contains(&d))
            .map(|(tip, c, _)| (plus[*tip] * c - minus[*tip] * c).norm() / (2.0 * STEP))
            .sum();
    }
    Ok(levers)
}

/// Sum over the fingertips of the force the DOFs push them with: a DOF with
/// effort `tau` and lever `L` (the sum of its `n` fingertip speeds) pushes
/// each of its fingers with `tau / L`, `n tau / L` in all.
pub(crate) fn grip_force(model: &HandModel, levers: &[f64], efforts: &[f64]) -> f64 {
    levers
        .iter()
        .zip(efforts)
        .enumerate()
        .filter(|(_, (lever, _))| **lever > 0.0)
        .map(|(d, (lever, effort))| {
            let fingers = model.fingers().iter().filter(|f| f.dofs.contains(&d)).count();
            fingers as f64 * effort / lever
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn a_prismatic_two_jaw_gripper_has_lever_one_per_jaw() {
        let h = HandModel::load("parallel-curved").unwrap();
        let levers = dof_levers(&h, h.initial_q().as_slice()).unwrap();
        assert_eq!(levers.len(), 1);
        assert!((levers[0] - 2.0).abs() < 1e-6, "{levers:?}");
        // Two jaws on one 40 N DOF: each jaw pushes with 20 N.
        assert!((grip_force(&h, &levers, &[40.0]) - 40.0).abs() < 1e-6);
    }

    #[test]
    fn a_revolute_finger_lever_is_the_distance_to_its_tip() {
        // The four-bar 2F-85-class gripper: the pads move on arcs of the knuckle length.
        let h = HandModel::load("zoo/flat-2f85").unwrap();
        let levers = dof_levers(&h, h.initial_q().as_slice()).unwrap();
        assert_eq!(levers.len(), 1);
        // Two fingers, knuckle-to-pad distances of a few centimetres each.
        assert!(levers[0] > 0.04 && levers[0] < 0.3, "{levers:?}");
    }
}
