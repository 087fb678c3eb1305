//! Writing a hand's semantics as a sidecar TOML (`dexplan hand check
//! --write-sidecar`): every guess made explicit, so that the URDF plus this
//! sidecar loads to the same hand and a user can edit what was guessed wrong.

use std::fmt::Write as _;

use super::HandModel;

impl HandModel {
    /// The hand's semantics (palm, approach, opening, fingers, pads, initial
    /// DOFs, couplings) as a sidecar TOML that re-loads to the same hand.
    ///
    /// ```
    /// use dexplan_geometry::robot::{HandModel, RobotModel, sidecar::Sidecar};
    /// let hand = HandModel::builtin("zoo/franka-hand").unwrap();
    /// let text = hand.sidecar_toml();
    /// let again = HandModel::new(RobotModel::builtin("zoo/franka-hand").unwrap(),
    ///     Some(&Sidecar::parse(&text, "franka.toml").unwrap())).unwrap();
    /// assert_eq!(again.fingertip_links(), hand.fingertip_links());
    /// let links = |h: &HandModel| h.contact_surfaces().iter().map(|c| (c.link, c.geometry)).collect::<Vec<_>>();
    /// assert_eq!(links(&again), links(&hand));
    /// assert!((again.approach_axis().into_inner() - hand.approach_axis().into_inner()).norm() < 1e-12);
    /// ```
    pub fn sidecar_toml(&self) -> String {
        let hand = self;
        let robot = hand.robot();
        let links = robot.links();
        let f = |v: &nalgebra::Vector3<f64>| format!("[{:?}, {:?}, {:?}]", v.x, v.y, v.z);
        let q = |s: &str| format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""));
        let mut t = String::new();
        let _ = writeln!(t, "# Grasp semantics of {} written by `dexplan hand check`.", robot.source());
        let _ = writeln!(t, "# Schema: dexplan_geometry::robot::sidecar. Edit freely; load it with");
        let _ = writeln!(t, "# `--sidecar FILE`, or save it as <stem>.toml next to the URDF.");
        let _ = writeln!(t, "palm = {}", q(&links[hand.palm_link()].name));
        let _ = writeln!(t, "approach = {}          # palm frame", f(&hand.approach_axis()));
        if let Some(o) = hand.opening_direction() {
            let _ = writeln!(t, "opening = {}           # palm frame, from finger 2 towards finger 1", f(&o));
        }
        for finger in hand.fingers() {
            let _ =
                writeln!(t, "\n[[finger]]\nname = {}\ntip = {}", q(&finger.name), q(&links[finger.tip].name));
        }
        for c in hand.contact_surfaces() {
            let _ = writeln!(t, "\n[[contact_surface]]\nlink = {}", q(&links[c.link].name));
            if let Some(g) = c.geometry {
                let _ = writeln!(t, "geometry = {g}                  # index of the link's <collision>");
            }
            if let Some(n) = c.normal {
                let _ = writeln!(t, "normal = {}   # outward pad normal, link frame", f(&n));
            }
            let _ = writeln!(t, "max_angle_deg = {:?}", c.max_angle.to_degrees());
        }
        let _ =
            writeln!(t, "\n[initial]                          # actuated joint -> initial value (rad or m)");
        for (d, v) in robot.dofs().iter().zip(hand.initial_q().iter()) {
            let _ = writeln!(t, "{} = {v:?}", q(&d.name));
        }
        for c in &hand.guesses().couplings {
            let names: Vec<String> = c.joints.iter().map(|j| q(j)).collect();
            let _ = writeln!(t, "\n[[coupling]]\njoints = [{}]", names.join(", "));
            if let Some(m) = &c.multipliers {
                let _ = writeln!(t, "multipliers = {m:?}");
            }
            if let Some(o) = &c.offsets {
                let _ = writeln!(t, "offsets = {o:?}");
            }
        }
        t
    }
}
