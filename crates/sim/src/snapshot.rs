//! A read-only view of a running scenario handed to observers (e.g. an MCAP
//! recorder) every few steps.

use nalgebra::Isometry3;

use crate::sensors::TactileContact;

/// The state of a scene at one instant.
#[derive(Debug, Clone, Copy)]
pub struct SimSnapshot<'a> {
    /// Simulated time (s).
    pub time: f64,
    /// Physics steps taken.
    pub step: u64,
    /// URDF link names of the hand, indexed like `link_poses`.
    pub link_names: &'a [String],
    /// `world_from_link` of every hand link.
    pub link_poses: &'a [Isometry3<f64>],
    /// Names of the free objects, indexed like `object_poses`.
    pub object_names: &'a [String],
    /// `world_from_object` of every free object.
    pub object_poses: &'a [Isometry3<f64>],
    /// Tactile contacts on the hand from the last step.
    pub contacts: &'a [TactileContact],
}

/// An observer: called with a snapshot every `every` steps.
pub type Observer<'o> = &'o mut dyn FnMut(&SimSnapshot<'_>);
