//! What CPO and PPO share: the hand, the object (k-d tree with normals, supervoxels), the
//! splitting state `{c, q, R, t}` of Alg. 6, the termination tests of Alg. 4/5 line 7 and the
//! Table 4.2 time breakdown.

use std::time::Instant;

use dexplan_geometry::KdTree;
use dexplan_geometry::robot::HandConfig;
use nalgebra::{Point3, Vector3};

use crate::error::Result;
use crate::splitting::SplitSettings;
use crate::splitting::fingers::{SplitHand, Tips};
use crate::splitting::supervoxel::Supervoxels;

/// The hand, the object and the settings of one splitting run.
#[derive(Debug, Clone, Copy)]
pub struct Context<'a> {
    /// The hand.
    pub hand: &'a SplitHand,
    /// The object cloud's tree (with normals).
    pub tree: &'a KdTree,
    /// The object's supervoxels.
    pub voxels: &'a Supervoxels,
    /// Settings.
    pub settings: &'a SplitSettings,
    /// Reference point of the object motion in PPO (the object centre).
    pub centre: Point3<f64>,
}

/// The state `{c, q, R, t}`: hand configuration, contacts on the object and their normals.
#[derive(Debug, Clone, PartialEq)]
pub struct SplitState {
    /// Palm pose and DOFs.
    pub config: HandConfig,
    /// Contacts `c_i` on the object (world).
    pub c: Vec<Point3<f64>>,
    /// Outward unit surface normals at `c_i`.
    pub n: Vec<Vector3<f64>>,
    /// Every finger's fingertip point in its tip link's frame (see [`crate::splitting::fingers`]).
    pub tip_points: Vec<Point3<f64>>,
    /// `Q(c, q)`.
    pub quality: f64,
}

/// Seconds spent per part of one stage (Table 4.2 columns).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StageTimes {
    /// Tangent space search ((4.4) / (4.8)).
    pub tangent: f64,
    /// Projection (nearest neighbours, tracking, forward kinematics) and termination tests.
    pub projection: f64,
    /// Supervoxel collision detection.
    pub collision: f64,
}

impl StageTimes {
    /// Sum of the parts.
    pub fn total(&self) -> f64 {
        self.tangent + self.projection + self.collision
    }

    /// Adds `other`.
    pub fn add(&mut self, other: &StageTimes) {
        self.tangent += other.tangent;
        self.projection += other.projection;
        self.collision += other.collision;
    }
}

/// A stopwatch adding laps to a field.
pub(crate) struct Lap(Instant);

impl Lap {
    pub(crate) fn start() -> Self {
        Self(Instant::now())
    }

    /// Seconds since the last lap; restarts.
    pub(crate) fn lap(&mut self) -> f64 {
        let now = Instant::now();
        let dt = now.duration_since(self.0).as_secs_f64();
        self.0 = now;
        dt
    }
}

impl Context<'_> {
    /// Nearest object point of `p` and its outward unit normal.
    pub fn nearest(&self, p: &Point3<f64>) -> (Point3<f64>, Vector3<f64>) {
        let (j, _) = self.tree.nearest(p);
        let n = self.tree.normals().map_or_else(Vector3::z, |ns| ns[j]);
        (self.tree.points()[j], n)
    }

    /// `Q` of contacts and joints.
    pub fn quality(&self, c: &[Point3<f64>], q: &[f64]) -> f64 {
        self.hand.objective().value(c, q)
    }

    /// The alignment `-n_f . n` of every finger: the cosine of the angle between the fingertip
    /// normal and the inward surface normal.
    pub fn alignment(n_f: &[Vector3<f64>], n: &[Vector3<f64>]) -> impl Iterator<Item = f64> {
        n_f.iter().zip(n).map(|(a, b)| -a.dot(b))
    }

    /// The `gamma` test of Alg. 4/5 line 7: whether some finger's alignment fell below its bound
    /// (`gamma`, or the start's alignment when the hand cannot align that well there).
    pub fn misaligned(&self, bounds: &[f64], n_f: &[Vector3<f64>], n: &[Vector3<f64>]) -> bool {
        Self::alignment(n_f, n).zip(bounds).any(|(a, b)| a < *b)
    }

    /// The alignment bounds of a run starting at fingertip normals `n_f` and contact normals `n`.
    pub fn alignment_bounds(&self, n_f: &[Vector3<f64>], n: &[Vector3<f64>]) -> Vec<f64> {
        Self::alignment(n_f, n).map(|a| a.min(self.settings.gamma) - 1e-9).collect()
    }

    /// Whether `config` collides: its supervoxel depth exceeds `bound` (the tolerance, or the
    /// start's depth when the start already touched deeper). Returns the depth too.
    pub fn collides(&self, bound: f64, config: &HandConfig, tips: &mut Tips) -> Result<(bool, f64)> {
        self.hand.hand().link_poses(config, &mut tips.poses)?;
        let d = self.voxels.depth(self.hand, &tips.poses);
        Ok((d > bound, d))
    }
}
