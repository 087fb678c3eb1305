//! MDISF from one start (thesis ch. 6, Alg. 9): a coarse-to-fine pyramid over `L` levels
//! (`l = L-1, ..., 0`). Level `l` runs at most `I_l = I_0 / 2^l` iterations and stops once
//! `eta = e / e_prev` lies in `[1 - eps_l, 1 + eps_l]`, `eps_l = 2^l eps_0`. Each iteration matches
//! every `2^l`-th front-surface point to the object (line 6: nearest neighbours with outlier,
//! duplicate and opposed-normal filtering, [`KdTree::correspondences_oriented`]), finds the
//! collision pairs (line 7, [`CollisionScene::collision_terms`], plus the link-box corners below the ground) and runs IPFO (line 8,
//! [`super::ipfo`]). The collision penalty weight `w` grows by `w_growth` per iteration (the
//! penalty method; ch. 5's schedule, ch. 6 gives none) for at most [`W_GROWTH_STEPS`] iterations,
//! and `eta` compares the errors at unit penalty weight (`E_fit + E_col`), which a growing weight
//! would otherwise keep from settling. After the pyramid, a repair (an extension, as ISF's
//! [`crate::isf::repair`]) runs up to [`REPAIR_ITERATIONS`] more IPFO calls with the fitting rows
//! scaled by [`REPAIR_FIT_SCALE`] while the hand penetrates beyond the tolerance. Every iteration's mean fitting distance
//! `E_fit / |I|` and unweighted collision cost `E_col` are recorded (Fig. 6.7).

use dexplan_geometry::KdTree;
use dexplan_geometry::kdtree::{CorrespondenceFilter, Correspondences, NormalAgreement};
use dexplan_geometry::robot::{HandConfig, PosedSurface};
use nalgebra::{DVector, Point3};

use crate::error::Result;
use crate::mdisf::hand::MdisfHand;
use crate::mdisf::ipfo::{IpfoParams, IpfoScratch, ipfo};
use crate::mdisf::rows::{FitPair, System};
use crate::mdisf::settings::MdisfSettings;
use crate::precision::penalty::{CollisionScene, PenaltyScratch};
use crate::precision::terms::{Term, TermKind};

/// The penalty weight grows for at most this many iterations (ch. 5's `T_max`): beyond it the
/// collision rows swamp the fitting and freeze the hand.
pub const W_GROWTH_STEPS: i32 = 40;

/// Most repair iterations after the pyramid.
pub const REPAIR_ITERATIONS: usize = 10;
/// Scale of the fitting rows' weights during repair.
pub const REPAIR_FIT_SCALE: f64 = 0.1;

/// One MDISF iteration of the error profile (Fig. 6.7).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ProfilePoint {
    /// Pyramid level.
    pub level: usize,
    /// Mean point-to-plane distance `E_fit / |I|` of the iteration's correspondences after IPFO (m).
    pub fitting: f64,
    /// `E_col` without the penalty weight after IPFO (m^2).
    pub collision: f64,
    /// Correspondences `|I|`.
    pub pairs: usize,
    /// `E_fit` as optimised (weighted, m^2).
    pub fit_error: f64,
}

/// Result of MDISF from one start.
#[derive(Debug, Clone, PartialEq)]
pub struct MdisfRun {
    /// Final configuration.
    pub config: HandConfig,
    /// Per-iteration profile.
    pub profile: Vec<ProfilePoint>,
    /// MDISF iterations (IPFO calls).
    pub ipfo_calls: usize,
    /// Palm-finger iterations over all IPFO calls.
    pub pfo_iterations: usize,
    /// Fitting distance and collision cost at the start (before the first IPFO).
    pub before: ProfilePoint,
}

/// Buffers of one planning thread.
#[derive(Debug, Clone)]
pub struct FitWorkspace {
    /// Posed hand surface of the last iteration.
    pub posed: PosedSurface,
    /// IPFO buffers.
    pub ipfo: IpfoScratch,
    system: System,
    corr: Correspondences,
    source: Vec<Point3<f64>>,
    source_normals: Vec<nalgebra::Vector3<f64>>,
    penalty: PenaltyScratch,
    r: DVector<f64>,
}

impl FitWorkspace {
    /// Buffers for `hand`.
    pub fn new(hand: &MdisfHand) -> Self {
        Self {
            posed: hand.points().buffers(),
            ipfo: IpfoScratch::new(hand),
            system: System::default(),
            corr: Correspondences::new(),
            source: Vec::new(),
            source_normals: Vec::new(),
            penalty: PenaltyScratch::default(),
            r: DVector::zeros(0),
        }
    }

    /// The system of the last linearisation.
    pub fn system(&self) -> &System {
        &self.system
    }
}

/// What the fit is matched against and how.
#[derive(Debug, Clone, Copy)]
pub struct FitContext<'a> {
    /// The hand.
    pub hand: &'a MdisfHand,
    /// Object, obstacles and ground.
    pub scene: &'a CollisionScene,
    /// Pivot of the palm rotation (object centre).
    pub pivot: Point3<f64>,
    /// Settings.
    pub settings: &'a MdisfSettings,
}

impl FitContext<'_> {
    /// The outlier distance: `outlier_fraction` of the hand's reach.
    pub fn outlier_distance(&self) -> f64 {
        self.settings.outlier_fraction * self.hand.reach()
    }

    fn params(&self) -> IpfoParams {
        let s = self.settings;
        IpfoParams {
            t_max: s.t_max,
            delta: s.delta,
            finger_iterations: s.finger_iterations,
            damping: s.damping,
            max_rotation: s.max_rotation_step,
            max_translation: s.max_translation_fraction * self.hand.reach(),
        }
    }

    /// Lines 6-7 of Alg. 9 at `config`: the level's correspondences and the collision pairs with
    /// penalty weight `w`, into `ws.system`.
    pub fn linearise(&self, config: &HandConfig, level: usize, w: f64, ws: &mut FitWorkspace) -> Result<()> {
        let hand = self.hand;
        let points = hand.points();
        points.pose(config, &mut ws.posed)?;
        let idx = hand.level(level);
        ws.source.clear();
        ws.source_normals.clear();
        for &i in idx {
            ws.source.push(ws.posed.points[i]);
            ws.source_normals.push(ws.posed.normals[i]);
        }
        let filter = CorrespondenceFilter {
            max_distance: self.outlier_distance(),
            max_normal_angle: Some(std::f64::consts::FRAC_PI_2),
            normal_agreement: NormalAgreement::Opposed,
            remove_duplicates: true,
        };
        let tree: &KdTree = &self.scene.object;
        tree.correspondences_oriented(&ws.source, &ws.source_normals, &filter, &mut ws.corr)?;
        let surface = points.surface();
        let normals = tree.normals().unwrap_or_default();
        let sys = &mut ws.system;
        sys.fit.clear();
        for c in ws.corr.pairs() {
            let i = idx[c.source];
            sys.fit.push(FitPair {
                link: surface.links()[i],
                point: surface.points_in_link()[i],
                normal: surface.normals_in_link()[i],
                target: tree.points()[c.target],
                target_normal: normals.get(c.target).copied().unwrap_or_default(),
                sqrt_weight: hand.weights()[i].sqrt(),
            });
        }
        sys.alpha = self.settings.alpha;
        let scale = self.settings.alpha * (sys.fit.len().max(1) as f64).sqrt();
        sys.palm_weight = self.settings.palm_regulation * scale;
        sys.volume_weight = self.settings.volume_regulation * scale;
        sys.collision.list.clear();
        sys.collision.w = w;
        sys.collision.beta = 0.0;
        sys.collision.pivot = self.pivot;
        self.scene.collision_terms(points, &ws.posed, &mut sys.collision, &mut ws.penalty);
        // Box corners below the ground: the final check counts them (a palm cylinder's box sticks
        // out beyond its sampled surface), so the penalty does too.
        if let Some(g) = &self.scene.ground {
            for (lb, b) in surface.boxes().iter().zip(&ws.posed.boxes) {
                for (corner, in_link) in b.corners().iter().zip(lb.in_link.corners()) {
                    if (corner - g.point).dot(&g.normal) < 0.0 {
                        sys.collision.list.push(Term {
                            link: lb.link,
                            point: in_link,
                            normal: nalgebra::Vector3::zeros(),
                            kind: TermKind::Ground { o_g: g.point, n_g: g.normal.into_inner() },
                        });
                    }
                }
            }
        }
        Ok(())
    }

    fn profile_point(
        &self,
        config: &HandConfig,
        level: usize,
        ws: &mut FitWorkspace,
    ) -> Result<ProfilePoint> {
        self.hand.hand().link_poses(config, &mut ws.ipfo.poses)?;
        let parts = ws.system.parts(self.hand, &ws.ipfo.poses, config.q.as_slice(), &mut ws.r);
        Ok(ProfilePoint {
            level,
            fitting: parts.mean_distance,
            collision: parts.collision,
            pairs: ws.system.fit.len(),
            fit_error: parts.fit,
        })
    }

    /// Runs Alg. 9 from `start`.
    pub fn run(&self, start: &HandConfig, ws: &mut FitWorkspace) -> Result<MdisfRun> {
        let s = self.settings;
        let params = self.params();
        let mut config = start.clone();
        let mut w = s.w0;
        let w_max = s.w0 * s.w_growth.powi(W_GROWTH_STEPS);
        let (mut calls, mut pfo) = (0, 0);
        let mut profile = Vec::new();
        let top = s.levels - 1;
        self.linearise(&config, top, w, ws)?;
        let before = self.profile_point(&config, top, ws)?;
        for level in (0..s.levels).rev() {
            let max_it = (s.i0 >> level).max(1);
            let eps = s.eps0 * (1u64 << level) as f64;
            let mut e_prev = f64::INFINITY;
            for _ in 0..max_it {
                self.linearise(&config, level, w, ws)?;
                if ws.system.fit.is_empty() && ws.system.collision.list.is_empty() {
                    break;
                }
                let out = ipfo(self.hand, &ws.system, &mut config, &params, &mut ws.ipfo)?;
                calls += 1;
                pfo += out.iterations;
                let point = self.profile_point(&config, level, ws)?;
                profile.push(point);
                w = (w * s.w_growth).min(w_max);
                // eta on the error at unit penalty weight: with the weight growing, the weighted
                // error grows by w_growth^2 per iteration and eta would never settle.
                let e = point.fit_error + point.collision;
                let eta = e / e_prev;
                e_prev = e;
                if (1.0 - eps..=1.0 + eps).contains(&eta) {
                    break;
                }
            }
        }
        // Repair (an extension, as ISF's): while the hand penetrates beyond the tolerance, IPFO with
        // the fitting rows scaled down so the collision pairs dominate.
        for _ in 0..REPAIR_ITERATIONS {
            self.linearise(&config, 0, w, ws)?;
            if self.scene.penetration(&ws.posed) <= s.collision_tolerance {
                break;
            }
            for f in &mut ws.system.fit {
                f.sqrt_weight *= REPAIR_FIT_SCALE;
            }
            let out = ipfo(self.hand, &ws.system, &mut config, &params, &mut ws.ipfo)?;
            calls += 1;
            pfo += out.iterations;
            profile.push(self.profile_point(&config, 0, ws)?);
            w = (w * s.w_growth).min(w_max);
        }
        Ok(MdisfRun { config, profile, ipfo_calls: calls, pfo_iterations: pfo, before })
    }
}
