//! Every metric of one grasp, from its contacts or from a hand configuration on
//! an object cloud: the rows of `dexplan quality` and of Python's
//! `grasp_quality` / `evaluate_grasps`.
//!
//! [`GraspMetrics::of_contacts`] evaluates the metrics of this module's siblings
//! on one wrench space (the hull is built once for epsilon, volume and `Q_gsp`).
//! [`GraspEvaluator`] adds the thesis's contact extraction (ch. 6: nearest
//! neighbours of the posed hand surface, alignment filter, k-means centres, soft
//! fingers by default) and the robust quality of ch. 6 (means over perturbed
//! configurations).

use dexplan_geometry::robot::{HandConfig, HandModel, HandSurface, PosedSurface, SurfaceOptions};
use nalgebra::{Point3, Vector3};
use rayon::prelude::*;

use super::contact::{Contact, ContactModel, WrenchSettings, characteristic_length};
use super::epsilon::WrenchSpace;
use super::exact_cone::{DEFAULT_SOCP_DELTA, force_closure_exact};
use super::extraction::{ContactExtractor, ExtractionSettings};
use super::force_closure::{DEFAULT_LP_DELTA, force_closure_lp};
use super::grasp_map::GraspMap;
use super::gsp::GspQuality;
use super::linf::ferrari_canny_epsilon_inf;
use super::metrics::contact_polygon_quality;
use super::robust::{RobustSettings, robust_quality_per_dof};
use crate::error::{GraspError, Result};
use crate::grasp::{Grasp, QualitySummary};

/// The metrics of one grasp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspMetrics {
    /// Number of contacts.
    pub contacts: usize,
    /// Ferrari-Canny epsilon (L1 wrench space).
    pub epsilon: f64,
    /// L-infinity epsilon; `None` when its hull fails on a grasp too large for the explicit fallback.
    pub epsilon_inf: Option<f64>,
    /// 6-D volume of the L1 wrench space.
    pub volume: f64,
    /// Force closure by the hull (`epsilon > 0`).
    pub force_closure: bool,
    /// Force closure by the clarabel LP (cross-check); `None` when the solver gives no verdict.
    pub force_closure_lp: Option<bool>,
    /// Force closure with the exact cones (SOCP); `None` when the solver gives no verdict.
    pub force_closure_exact: Option<bool>,
    /// The exact-cone margin `s*`; `None` without a verdict or when no balancing force exists.
    pub exact_cone_margin: Option<f64>,
    /// `Q_vol = sqrt(det G G^T)`.
    pub q_vol: f64,
    /// Isotropy `sigma_min(G) / sigma_max(G)`.
    pub isotropy: f64,
    /// Contact-polygon quality `Q_o`.
    pub q_o: f64,
    /// `Q_gsp` of eq. 6.13 and its features.
    pub gsp: GspQuality,
}

impl GraspMetrics {
    /// All metrics of `contacts`. Errors only on invalid contacts or settings.
    ///
    /// ```
    /// use dexplan_grasp::quality::{Contact, ContactModel, GraspMetrics, WrenchSettings};
    /// use nalgebra::{Point3, Vector3};
    /// let soft = ContactModel::SoftFinger { mu: 0.5, torsional_mu: 0.01 };
    /// let c = [Contact::new(Point3::new(0.05, 0.0, 0.0), -Vector3::x(), soft).unwrap(),
    ///          Contact::new(Point3::new(-0.05, 0.0, 0.0), Vector3::x(), soft).unwrap()];
    /// let m = GraspMetrics::of_contacts(&c, &WrenchSettings { torque_scale: 0.05, ..Default::default() }).unwrap();
    /// assert!(m.force_closure && m.force_closure_exact == Some(true) && m.gsp.q_in);
    /// ```
    pub fn of_contacts(contacts: &[Contact], wrench: &WrenchSettings) -> Result<GraspMetrics> {
        let space = WrenchSpace::new(contacts, wrench)?;
        let map = GraspMap::new(contacts, wrench)?;
        let lp = force_closure_lp(space.wrenches(), DEFAULT_LP_DELTA).ok();
        let exact = force_closure_exact(contacts, wrench, DEFAULT_SOCP_DELTA).ok();
        let positions: Vec<Point3<f64>> = contacts.iter().map(|c| c.position).collect();
        Ok(GraspMetrics {
            contacts: contacts.len(),
            epsilon: space.epsilon(),
            epsilon_inf: ferrari_canny_epsilon_inf(contacts, wrench).ok(),
            volume: space.volume(),
            force_closure: space.epsilon() > 0.0,
            force_closure_lp: lp.map(|l| l.force_closure),
            force_closure_exact: exact.map(|e| e.force_closure),
            exact_cone_margin: exact.map(|e| e.margin).filter(|m| m.is_finite()),
            q_vol: map.q_vol(),
            isotropy: map.isotropy(),
            q_o: contact_polygon_quality(&positions),
            gsp: GspQuality::of_space(&space, contacts.len()),
        })
    }
}

/// Robust quality of ch. 6: means over perturbed configurations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustMetrics {
    /// Mean Ferrari-Canny epsilon.
    pub epsilon: f64,
    /// Mean `Q_gsp`.
    pub q_gsp: f64,
}

/// How [`GraspEvaluator`] models the contacts it extracts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvaluatorSettings {
    /// Contact model of the extracted contacts (default: the thesis's soft finger, `mu` 0.5,
    /// torsional 0.005 m).
    pub model: ContactModel,
    /// Friction-cone edges of the linearisation (default 8).
    pub cone_edges: usize,
    /// Largest hand-to-object distance of a contact, metres (default 0.005).
    pub contact_distance: f64,
}

impl Default for EvaluatorSettings {
    fn default() -> Self {
        let extraction = ExtractionSettings::default();
        EvaluatorSettings {
            model: extraction.model,
            cone_edges: WrenchSettings::default().cone_edges,
            contact_distance: extraction.max_distance,
        }
    }
}

/// A hand and an object cloud prepared for evaluating many grasps: the hand
/// surface is sampled and the object's k-d tree built once. Torques are taken
/// about the cloud's centroid and scaled by its characteristic length
/// ([`characteristic_length`]).
#[derive(Debug)]
pub struct GraspEvaluator {
    hand: HandModel,
    surface: HandSurface,
    extractor: ContactExtractor,
    extraction: ExtractionSettings,
    wrench: WrenchSettings,
}

impl GraspEvaluator {
    /// Prepares `hand` on the object cloud (points with outward unit normals).
    /// Errors on an empty cloud, mismatched normals or invalid settings.
    pub fn new(
        hand: &HandModel,
        points: &[Point3<f64>],
        normals: &[Vector3<f64>],
        settings: &EvaluatorSettings,
    ) -> Result<GraspEvaluator> {
        settings.model.validate()?;
        if !(settings.contact_distance.is_finite() && settings.contact_distance > 0.0) {
            return Err(GraspError::invalid(format!(
                "contact distance {} must be finite and > 0",
                settings.contact_distance
            )));
        }
        if points.is_empty() {
            return Err(GraspError::invalid("grasp evaluation: the object cloud is empty"));
        }
        let extractor = ContactExtractor::new(points, normals)?;
        let n = points.len() as f64;
        let center = Point3::from(points.iter().map(|p| p.coords).sum::<Vector3<f64>>() / n);
        let wrench = WrenchSettings {
            cone_edges: settings.cone_edges,
            torque_scale: characteristic_length(points, &center).max(1e-6),
            center,
        };
        wrench.validate()?;
        let extraction = ExtractionSettings {
            max_distance: settings.contact_distance,
            model: settings.model,
            ..ExtractionSettings::default()
        };
        Ok(GraspEvaluator {
            hand: hand.clone(),
            surface: HandSurface::sample(hand, &SurfaceOptions::default())?,
            extractor,
            extraction,
            wrench,
        })
    }

    /// The wrench-space frame (centre, torque scale, cone edges).
    pub fn wrench(&self) -> &WrenchSettings {
        &self.wrench
    }

    /// Buffers for [`Self::contacts`], [`Self::evaluate`] and [`Self::robust`] (one per thread).
    pub fn posed_buffers(&self) -> PosedSurface {
        self.surface.posed_buffers(&self.hand)
    }

    /// Errors unless `config` has one value per actuated DOF of the hand.
    fn check_config(&self, config: &HandConfig) -> Result<()> {
        if config.q.len() != self.hand.num_dofs() {
            return Err(GraspError::invalid(format!(
                "grasp has {} joint values but hand {} has {} DOFs",
                config.q.len(),
                self.hand.name(),
                self.hand.num_dofs()
            )));
        }
        Ok(())
    }

    /// The contacts the thesis's extraction finds for `config`.
    pub fn contacts(&self, config: &HandConfig, posed: &mut PosedSurface) -> Result<Vec<Contact>> {
        self.check_config(config)?;
        self.surface.transform_into(&self.hand, config, posed)?;
        self.extractor.extract(&posed.points, &posed.normals, self.surface.links(), &self.extraction)
    }

    /// Every metric of the grasp `config`.
    pub fn evaluate(&self, config: &HandConfig, posed: &mut PosedSurface) -> Result<GraspMetrics> {
        GraspMetrics::of_contacts(&self.contacts(config, posed)?, &self.wrench)
    }

    /// Stores the [`QualitySummary`] of every valid grasp (collision-free,
    /// every finger touching) in `grasp.quality`, evaluated in parallel on
    /// rayon's pool; invalid grasps are left as they are.
    pub fn attach_quality(&self, grasps: &mut [Grasp]) -> Result<()> {
        grasps.par_iter_mut().filter(|g| g.is_valid()).try_for_each_init(
            || self.posed_buffers(),
            |posed, g| {
                g.quality = Some(QualitySummary::from(&self.evaluate(&g.config, posed)?));
                Ok(())
            },
        )
    }

    /// Mean epsilon and `Q_gsp` over `settings.samples` configurations perturbed around
    /// `config` (same perturbations for both; prismatic DOFs use
    /// [`RobustSettings::dof_variances`]); deterministic for `settings.seed`.
    pub fn robust(
        &self,
        config: &HandConfig,
        settings: &RobustSettings,
        posed: &mut PosedSurface,
    ) -> Result<RobustMetrics> {
        self.check_config(config)?;
        let variances = settings.dof_variances(&self.hand);
        let mut gsp_sum = 0.0;
        let epsilon = robust_quality_per_dof(&config.palm, &config.q, &variances, settings, |palm, q| {
            let perturbed = HandConfig { palm: *palm, q: q.clone() };
            // Cannot fail for a checked configuration (perturbing keeps its length); a failure would
            // count as 0.
            let Ok((q_gsp, epsilon)) = self.contacts(&perturbed, posed).and_then(|c| {
                let space = WrenchSpace::new(&c, &self.wrench)?;
                Ok((GspQuality::of_space(&space, c.len()).q_gsp, space.epsilon()))
            }) else {
                return f64::NAN;
            };
            gsp_sum += if q_gsp.is_finite() { q_gsp } else { 0.0 };
            epsilon
        })?;
        Ok(RobustMetrics { epsilon, q_gsp: gsp_sum / settings.samples as f64 })
    }
}
