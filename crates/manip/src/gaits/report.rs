//! One gait-planner step as a report (`"schema": "dexplan.gait_step/1"`): the quality analysis
//! of thesis 9.1 per finger, the free finger chosen, and the LP (9.6) / velocity-force (9.7)
//! answer for it. The same call backs `dexplan manip gait` and `dexplan.manip.gait_step`.

use dexplan_geometry::robot::HandModel;
use serde::{Deserialize, Serialize};

use super::planner::{GaitPlanner, GaitSettings, TipContact, fingertip_points};
use super::quality::{FingerState, Quality, remaining_force_closure};
use crate::error::{ManipError, Result};
use dexplan_grasp::quality::contact_polygon_quality;

/// Per-finger part of the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FingerReport {
    /// Finger name.
    pub name: String,
    /// Whether its fingertip touches the object.
    pub in_contact: bool,
    /// Finger manipulability `m_k` (<= 0).
    pub manipulability: f64,
    /// `Q_o` of the other fingertips.
    pub remaining_quality: f64,
    /// Whether the other contacts are in force closure.
    pub remaining_force_closure: bool,
}

/// The report of [`gait_step`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaitStepReport {
    /// Schema tag.
    pub schema: String,
    /// Hand name.
    pub hand: String,
    /// `Q`, `Q_o`, `Q_h` of the grasp.
    pub quality: Quality,
    /// Per finger.
    pub fingers: Vec<FingerReport>,
    /// The finger to relocate (`None`: no release keeps force closure).
    pub free_finger: Option<usize>,
    /// Planned joint velocity of the free finger's DOFs (rad/s).
    pub qdot_des: Vec<f64>,
    /// The free finger's DOF indices.
    pub free_dofs: Vec<usize>,
    /// Torque of every DOF from (9.7) (zero outside the free finger; N m).
    pub torque: Vec<f64>,
    /// `Qdot` of the LP.
    pub quality_rate: f64,
    /// Whether the tangency row was relaxed.
    pub tangency_relaxed: bool,
}

/// Quality analysis and one LP step for the hand at `q` with `contacts` (one per finger);
/// the previous planned velocity is zero (a gait that just started).
pub fn gait_step(
    model: &HandModel,
    q: &[f64],
    contacts: &[Option<TipContact>],
    settings: &GaitSettings,
) -> Result<GaitStepReport> {
    for (f, c) in contacts.iter().enumerate() {
        if let Some(c) = c {
            let ok = c.point.coords.iter().chain(c.normal.iter()).all(|v| v.is_finite())
                && c.normal.norm() > 1e-9
                && c.normal_force.is_finite();
            if !ok {
                return Err(ManipError::invalid(format!(
                    "contact of finger {f}: point, normal (non-zero) and force must be finite"
                )));
            }
        }
    }
    let contacts: Vec<Option<TipContact>> =
        contacts.iter().map(|c| c.map(|c| TipContact { normal: c.normal.normalize(), ..c })).collect();
    let s = GaitSettings { delta_q: Some(f64::INFINITY), ..*settings };
    let mut planner = GaitPlanner::new(model, &fingertip_points(model), s)?;
    let states = planner.finger_states(q, &contacts)?;
    let mut fingers = Vec::with_capacity(states.len());
    for (k, st) in states.iter().enumerate() {
        let rest: Vec<&FingerState> =
            states.iter().enumerate().filter(|(j, _)| *j != k).map(|(_, f)| f).collect();
        let pts: Vec<_> = rest.iter().map(|f| f.tip).collect();
        fingers.push(FingerReport {
            name: model.fingers()[k].name.clone(),
            in_contact: st.normal.is_some(),
            manipulability: st.manipulability()?,
            remaining_quality: contact_polygon_quality(&pts),
            remaining_force_closure: rest.iter().all(|f| f.normal.is_some())
                && remaining_force_closure(&rest, settings.quality.mu)?,
        });
    }
    let mut torque = vec![0.0; q.len()];
    let tick = planner.tick(q, &contacts, &mut torque)?;
    let free_dofs = tick.free_finger.map(|k| model.fingers()[k].dofs.clone()).unwrap_or_default();
    Ok(GaitStepReport {
        schema: "dexplan.gait_step/1".into(),
        hand: model.robot().name().into(),
        quality: tick.quality,
        fingers,
        free_finger: tick.free_finger,
        qdot_des: if tick.free_finger.is_some() { planner.planned_velocity().to_vec() } else { Vec::new() },
        free_dofs,
        torque,
        quality_rate: tick.quality_rate,
        tangency_relaxed: tick.relaxed,
    })
}
