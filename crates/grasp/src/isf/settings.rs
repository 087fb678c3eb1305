//! Parameters of ISF and the guided sampling, with the thesis defaults
//! (ch. 2, Sec. 2.4 "Parameter Lists").

use serde::{Deserialize, Serialize};

use crate::error::{GraspError, Result};

/// Settings of [`crate::isf`] and [`crate::sampling`]. Every field is
/// overridable. `Default` gives the planner's defaults: the thesis values
/// where the thesis gives one, plus the departures each field documents;
/// [`IsfSettings::thesis_exact`] switches every departure off (Alg. 3 as printed).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct IsfSettings {
    /// Initial DOF value (`d0`, Alg. 3). `None`: the hand's initial value
    /// (the built-in parallel grippers store half the jaw width, so
    /// `parallel-curved` starts at q = 1 cm, i.e. the thesis `d0 = 2 cm`).
    pub initial_q: Option<f64>,
    /// DOF range `[q_min, q_max]` (eq. 2.9b). `None`: the hand's joint limits
    /// (`parallel-curved`: q in [0.5, 1.5] cm, width `[d_min, d_max] = [1, 3]` cm).
    pub q_range: Option<[f64; 2]>,
    /// Normal-alignment weight `alpha` (eq. 2.9a; thesis 0.01, errors in m).
    pub alpha: f64,
    /// IPFO convergence threshold `Delta_e` on the error reduction (Alg. 1; thesis 1e-5, m^2).
    pub delta_e: f64,
    /// Levenberg damping of the IPFO palm step, relative to the per-pair
    /// stiffness (not in the thesis; see [`crate::isf::ipfo::DEFAULT_DAMPING`]).
    pub damping: f64,
    /// Safety cap on IPFO iterations per call (not in the thesis). Measured on
    /// soup_can (60 samples, 2538 IPFO calls): 96 % of the calls end within 7
    /// iterations, 0.9 % reach the cap; those are monotone, not oscillating:
    /// the normal-alignment term (85-90 % of their remaining energy, ~80-90
    /// pairs of a curved pad that cannot face the object with all its normals)
    /// falls by 1-3 % per damped palm step, i.e. 1.3-4.5e-5 m^2, just above the
    /// absolute `delta_e` = 1e-5 m^2 on the sum over pairs. tennis_ball and
    /// dumbbell: no call reaches the cap.
    pub ipfo_max_iterations: usize,
    /// IPFO also stops when one iteration lowers the error by at most this
    /// fraction of it (not in the thesis; 0 = the absolute `delta_e` test of
    /// Alg. 1 only; see [`crate::isf::ipfo`]). Measured with `dexplan bench isf`
    /// (10 objects, seeds 1-4): 0 gave IPFO mean 1.83 / max 50 (the cap)
    /// iterations per call, 0.05 gives 1.16 / max 24, with 36.53 instead of
    /// 35.78 valid grasps of 60 and a mean fitting error of 1.84 instead of
    /// 1.82 mm; 0.1: max 15, 36.58 valid, 1.84 mm. Both cost ~20 % more ISF
    /// iterations (correspondence queries), which the fewer IPFO iterations
    /// (59 instead of 78 per sample) pay back only in part. Default 0 (off):
    /// with 0.05 the extra valid grasps held less often in `dexplan bench lift`
    /// (287 of 350 = 82.0 % vs 290 of 342 = 84.8 %).
    pub ipfo_relative_tolerance: f64,
    /// Pyramid levels `L` (Alg. 2; thesis 4).
    pub levels: usize,
    /// Maximum ISF iterations at the finest level `I_0` (Alg. 2; thesis 200); level `l` uses `I_0 / 2^l`.
    pub max_iterations: usize,
    /// Convergence tolerance `epsilon_0` of the ratio test (Alg. 2; thesis 0.008); level `l` uses `2^l epsilon_0`.
    pub epsilon: f64,
    /// Also stop a level when one iteration moves the fitted points by less
    /// than this (RMS, m; not in the thesis, see [`crate::isf::fit`]). 0.1 mm
    /// would be 1.6x faster at the same collision-free rate, but stops the
    /// damped steps short of the optimum on flat faces (0.5-1 mm error).
    pub step_tolerance: f64,
    /// Correspondences farther apart than this are outliers (m; filter of Alg. 2 line 9, value not given in the thesis).
    pub max_correspondence_distance: f64,
    /// A finger point counts as touching the object when its point-to-plane
    /// distance is at most this (m; not in the thesis). Only touching pairs
    /// form the contact patches, and a valid grasp needs
    /// [`crate::grasp::MIN_FINGER_CONTACTS`] of them on every finger.
    pub contact_distance: f64,
    /// Number of points sampled on the desired contact surfaces of all fingers (`partial F`; not given in the thesis).
    pub contact_points: usize,
    /// k-means centres `K` (Alg. 3; thesis 6).
    pub clusters: usize,
    /// Samples `K_s` (Alg. 3; thesis 60).
    pub samples: usize,
    /// Collision penalty `gamma` of the regret update (Alg. 3; thesis 0.2).
    pub gamma: f64,
    /// Initial orientations from the local surface ([`crate::isf::pregrasp`]:
    /// the opening axis on an antipodal axis of the k-means centre, random
    /// roll) instead of the thesis' uniformly random rotation (`false`).
    pub surface_orientation: bool,
    /// With [`Self::surface_orientation`], start a sample whose `d0` is wider
    /// than its antipodal axis' width `w` plus the correspondence distance
    /// `d_c` at the width `w + d_c` instead (not in the thesis): each pad then
    /// starts `d_c / 2` off the surface, within the correspondence distance.
    /// Derived from the hand and the object, never changes the thesis
    /// gripper (its `d0` = 2 cm is within `w + 1 cm` of every axis its 1-3 cm
    /// opening accepts), and lets a wide gripper start near a small object
    /// (an 8.5 cm jaw opened fully starts 2.25 cm from a 4 cm object, beyond
    /// the 1 cm correspondence distance: no correspondence, no fit).
    pub object_opening: bool,
    /// Random rolls tried per sample with [`Self::surface_orientation`]; the
    /// start pose with the fewest penetrating points is kept (1: no choice).
    pub roll_candidates: usize,
    /// Samples evaluated per regret round (1 = the sequential Alg. 3 exactly;
    /// larger batches run in parallel, see [`crate::sampling`]). Default 1:
    /// a round of `b` samples gives `b` arms one sample each before any
    /// feedback, so with `b = K` (the former default 6) every arm got the
    /// same share and the regrets of Alg. 3 chose nothing. Measured with
    /// `dexplan bench isf` (10 objects, 1 thread): valid grasps of 60, seed 1
    /// 34.7 (b = 6) -> 41.0 (b = 1), seeds 1-4 36.78 -> 43.20 (b = 2: 38.8
    /// and b = 3: 37.5 on seed 1); `dexplan bench lift` seed 1: 301 of 347
    /// held (86.7 %) -> 382 of 410 (93.2 %). With `b = 1` and more than one
    /// thread every thread evaluates speculated samples, with exactly the
    /// sequential result (see [`crate::sampling`]). The measurements quoted
    /// for the other fields were taken with `b = 6` unless they say otherwise.
    pub batch_size: usize,
    /// Object points deeper than this inside a collision element count as collision (m).
    pub collision_tolerance: f64,
    /// Test primitive collision elements (cylindrical pads, boxes, spheres,
    /// capsules) by their exact shape; `false` (default): every element by its
    /// bounding box, the more conservative model (see [`crate::isf::collision`]).
    /// The exact model finds more valid grasps (bench isf 40.6 vs 34.2 of 60)
    /// but the extra ones mostly fail the simulated lift test (`dexplan bench
    /// lift`: 73% of exact-model grasps hold, 85% of box-model grasps), so the
    /// default keeps the boxes' safety margin.
    pub exact_collision: bool,
    /// After ISF, open the jaws until no finger point lies behind its object
    /// plane (not in the thesis: least squares lets convex pads sink into the
    /// object by their mean gap; this restores touching contact).
    pub close_to_contact: bool,
    /// Largest correction (m) that [`crate::isf::repair`] may apply to a
    /// colliding ISF result: the palm's retreat along the approach axis and,
    /// with [`Self::repair_fingers`], each finger's outward motion (not in the
    /// thesis; 0: no repair, Alg. 3 exactly). Measured with `dexplan bench
    /// isf` (10 objects, seeds 1-4, palm only, 10 mm): 35.78 -> 36.78 valid
    /// grasps of 60 (bottle_scan 21.0 -> 25.0, bottle 39.25 -> 41.75,
    /// dumbbell_scan 27.0 -> 28.75, screwdriver, star, dumbbell +0.25-1);
    /// seed 1: 34.2 -> 34.7, only bottle_scan changes (15 -> 20), and
    /// `dexplan bench lift` holds 4 of the 5 added grasps (291 of 347 =
    /// 83.9 % vs 287 of 342)..
    pub repair_distance: f64,
    /// Also repair collisions of elements on a finger by moving that finger
    /// out along its opening motion (not in the thesis; default off).
    /// Measured with 3 mm (seed 1): 34.2 -> 41.5 valid grasps of 60, but the
    /// extra grasps mostly fail `dexplan bench lift` (294 of 415 held = 70.8 %
    /// vs 287 of 342 = 83.9 %; star: 19 extra, none held); limiting the
    /// finger motion to 0.5 mm still gave 292 of 369 (79.1 %). A pad whose
    /// bounding box reaches into the object sits across a curving surface or
    /// rolled on a face, and moving it out does not make that a good grasp.
    pub repair_fingers: bool,
    /// What a sample feeds back to the regret update of Alg. 3
    /// ([`RegretFeedback::Valid`] by default; [`RegretFeedback::Thesis`] is Alg. 3).
    pub regret_feedback: RegretFeedback,
    /// Adapt the correspondence distance and finger repair to flat pads
    /// ([`Self::for_hand`], not in the thesis; `false`: the values as given).
    pub hand_scaling: bool,
    /// Random seed (orientations, k-means, surface sampling).
    pub seed: u64,
}

/// The error a sample feeds back to the regret update of Alg. 3
/// (`regret_k <- (regret_k trial_k + e) / (trial_k + 1)`, then `(1 + gamma f_col)`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RegretFeedback {
    /// Alg. 3 as printed: `e` is the ISF fitting error of every sample.
    Thesis,
    /// Ours (default): `e` is the fitting error only when the sample gives a
    /// valid grasp (collision-free after any repair, every finger touching),
    /// else the outlier distance [`IsfSettings::max_correspondence_distance`].
    /// With the printed update a colliding fit with a small error keeps its
    /// arm's regret low and the search returns to it (see [`crate::sampling`]).
    Valid,
}

impl Default for IsfSettings {
    fn default() -> Self {
        Self {
            initial_q: None,
            q_range: None,
            alpha: 0.01,
            delta_e: 1e-5,
            damping: super::ipfo::DEFAULT_DAMPING,
            ipfo_max_iterations: 50,
            ipfo_relative_tolerance: 0.0,
            levels: 4,
            max_iterations: 200,
            epsilon: 0.008,
            step_tolerance: 5e-5,
            max_correspondence_distance: 0.01,
            contact_distance: 0.002,
            contact_points: 128,
            clusters: 6,
            samples: 60,
            gamma: 0.2,
            surface_orientation: true,
            roll_candidates: 4,
            object_opening: true,
            batch_size: 1,
            collision_tolerance: 0.001,
            exact_collision: false,
            close_to_contact: true,
            repair_distance: 0.01,
            repair_fingers: false,
            regret_feedback: RegretFeedback::Valid,
            hand_scaling: true,
            seed: 1,
        }
    }
}

/// Correspondence distance for flat pads (m), see [`IsfSettings::for_hand`].
pub const FLAT_PAD_CORRESPONDENCE: f64 = 0.005;

impl IsfSettings {
    /// ISF and Alg. 3 exactly as the thesis prints them: uniformly random
    /// start orientations, no repair of colliding results, the printed regret
    /// update, and only the thesis' stopping tests (no step tolerance).
    ///
    /// Kept: the Levenberg damping of the IPFO palm step (a degenerate pair
    /// set would otherwise be singular) and the cap on IPFO iterations per
    /// call, numerical safeguards; and [`Self::close_to_contact`], which is
    /// how `f_col` ("the two surfaces intersect", Alg. 3) is read here: the
    /// least-squares fit leaves a curved pad sunk into the object by its mean
    /// gap, and without opening the jaws back to touching contact the
    /// point-in-element collision test rejects almost every fit (0.1 of 60
    /// valid in `dexplan bench isf`, seed 1).
    pub fn thesis_exact() -> Self {
        Self::default().without_departures()
    }

    /// These settings with every departure from the thesis switched off (see
    /// [`Self::thesis_exact`]); the numeric parameters and the seed are kept.
    pub fn without_departures(self) -> Self {
        Self {
            surface_orientation: false,
            roll_candidates: 1,
            repair_distance: 0.0,
            repair_fingers: false,
            step_tolerance: 0.0,
            ipfo_relative_tolerance: 0.0,
            batch_size: 1,
            regret_feedback: RegretFeedback::Thesis,
            hand_scaling: false,
            ..self
        }
    }

    /// Whether every departure from the thesis is off (see [`Self::thesis_exact`]);
    /// the numeric parameters may differ.
    pub fn is_thesis_exact(&self) -> bool {
        !self.surface_orientation
            && self.repair_distance == 0.0
            && self.step_tolerance == 0.0
            && self.ipfo_relative_tolerance == 0.0
            && self.batch_size == 1
            && self.regret_feedback == RegretFeedback::Thesis
            && !self.hand_scaling
    }

    /// The settings for a gripper, when [`Self::hand_scaling`] is set (else
    /// `self` unchanged); `flat_pads`: every finger's contact surface is flat
    /// ([`crate::isf::IsfHand::flat_pads`]).
    ///
    /// Curved pads (the thesis gripper) keep the given values: the thesis
    /// settings, Table 2.1 (`dexplan bench isf`). Flat pads get
    ///
    /// * a correspondence distance of at most [`FLAT_PAD_CORRESPONDENCE`]:
    ///   a flat pad touches a convex object in a point or along a line, and
    ///   the rest of the pad lies off the surface by the sag `a^2 / 2R` at a
    ///   distance `a` from the touching point (1.6-6 mm at `a` = 8-11 mm, `R` =
    ///   1-2 cm); with a 1 cm outlier bound those off-surface points pull the
    ///   pad plane into the object in the least-squares fit, and the grasp
    ///   collides. Scaling the thesis' 1 cm with the jaw width instead (2.8 cm
    ///   for an 8.5 cm jaw) made it worse;
    /// * finger repair ([`Self::repair_fingers`]): moving a flat pad out along
    ///   its opening motion until its box clears the object is what a closing
    ///   parallel gripper does; for curved pads it rolls the pad off a face,
    ///   whose grasps do not hold (see that field).
    ///
    /// The contact distance (2 mm) is a physical tolerance (pad compliance and
    /// sensing), not scaled: a flat pad touching a convex surface of radius
    /// `R` has every point within `sqrt(2 R delta)` of the touching point
    /// within `delta`, 6-9 mm for `R` = 1-2 cm, which holds
    /// [`crate::grasp::MIN_FINGER_CONTACTS`] pad samples at the pads' sampling
    /// density; the start opening follows the object ([`Self::object_opening`]).
    /// The 5 mm were chosen between 1 cm and 5 mm on `dexplan bench grasp`
    /// object set 1 and validated on set 2 (CHANGELOG).
    pub fn for_hand(&self, flat_pads: bool) -> IsfSettings {
        if !self.hand_scaling || !flat_pads {
            return *self;
        }
        IsfSettings {
            max_correspondence_distance: self.max_correspondence_distance.min(FLAT_PAD_CORRESPONDENCE),
            repair_fingers: true,
            ..*self
        }
    }

    /// Checks every field; the message names the offending one.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: &str| Err(GraspError::invalid(format!("ISF settings: {m}")));
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !(self.alpha.is_finite() && self.alpha >= 0.0) {
            return bad("alpha must be finite and >= 0");
        }
        if !(self.delta_e.is_finite() && self.delta_e >= 0.0) {
            return bad("delta_e must be finite and >= 0");
        }
        if !(self.ipfo_relative_tolerance.is_finite() && (0.0..1.0).contains(&self.ipfo_relative_tolerance)) {
            return bad("ipfo_relative_tolerance must be in [0, 1)");
        }
        if !(self.damping.is_finite() && self.damping >= 0.0) {
            return bad("damping must be finite and >= 0");
        }
        if self.levels == 0 || self.levels > 12 {
            return bad("levels must be in 1..=12");
        }
        if self.max_iterations == 0 {
            return bad("max_iterations must be >= 1");
        }
        if !(self.epsilon.is_finite() && self.epsilon >= 0.0) {
            return bad("epsilon must be finite and >= 0");
        }
        if !(self.step_tolerance.is_finite() && self.step_tolerance >= 0.0) {
            return bad("step_tolerance must be finite and >= 0");
        }
        if !pos(self.max_correspondence_distance) {
            return bad("max_correspondence_distance must be > 0");
        }
        if !pos(self.contact_distance) {
            return bad("contact_distance must be > 0");
        }
        if self.contact_points < 3 {
            return bad("contact_points must be >= 3");
        }
        if self.clusters == 0 || self.samples == 0 || self.batch_size == 0 || self.roll_candidates == 0 {
            return bad("clusters, samples, batch_size and roll_candidates must be >= 1");
        }
        if !(self.gamma.is_finite() && self.gamma >= 0.0) {
            return bad("gamma must be finite and >= 0");
        }
        if !(self.collision_tolerance.is_finite() && self.collision_tolerance >= 0.0) {
            return bad("collision_tolerance must be finite and >= 0");
        }
        if !(self.repair_distance.is_finite() && self.repair_distance >= 0.0) {
            return bad("repair_distance must be finite and >= 0");
        }
        if let Some([lo, hi]) = self.q_range
            && !(lo.is_finite() && hi.is_finite() && lo <= hi)
        {
            return bad("q_range must be finite with q_min <= q_max");
        }
        if self.initial_q.is_some_and(|q| !q.is_finite()) {
            return bad("initial_q must be finite");
        }
        Ok(())
    }
}
