//! Physical ranking of planned grasps: will the grasp hold the object
//! against gravity, and how much disturbance can it take?
//!
//! ISF (thesis ch. 2) orders its samples by fitting error, which says how
//! well the pads match the surface, not whether the object stays in the hand:
//! a pinch of a small protrusion at the rim fits as well as a grasp across
//! the centre of mass, and slips. This module scores each grasp by the grasp
//! wrench space of its contact patches (thesis ch. 4 and 6; Ferrari & Canny
//! 1992, ref. [30]) with torques about the object's centre of mass:
//!
//! * the centre of mass is estimated from the cloud ([`centre_of_mass`]):
//!   for a closed surface sample with outward normals, the solid's volume
//!   centroid by the divergence theorem (`V = 1/3 sum x.n dA`,
//!   `V c_i = 1/2 sum x_i^2 n_i dA`; the area per point cancels), else the
//!   points' centroid;
//! * `gravity`: the largest multiple `t` of the object's weight (with unit
//!   total normal force, L1 model) that the contacts can balance, i.e. the
//!   distance along the ray of the wrench opposing gravity, `[-g; 0]`, to the
//!   wrench-space boundary (an LP, [`crate::quality::ray_depth`]); `1/t` is the grip force needed per newton of
//!   weight. A grasp whose contacts cannot make a pure force through the
//!   centre of mass (a pinch far from it, on point contacts) gets 0;
//! * `epsilon`: Ferrari-Canny epsilon about the centre of mass with torques
//!   divided by the object's radius (the largest disturbance of any
//!   direction resisted per unit grip force, [`crate::quality::epsilon`]).
//!
//! Each finger's patch is reduced to at most [`RankingSettings::points_per_finger`]
//! contacts by farthest-point sampling, which keeps the patch's extent (and
//! with it the torque a pad resists) at a bounded hull size.

use dexplan_geometry::cluster::dbscan;
use dexplan_geometry::{KdTree, PointCloud};
use nalgebra::{Point3, Vector3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::grasp::Grasp;
use crate::quality::{
    Contact, QualityScratch, WrenchSettings, characteristic_length, ferrari_canny_epsilon_with, ray_depth,
};

/// Settings of [`rank_grasps`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RankingSettings {
    /// Coulomb friction coefficient of the pads (default 0.5, a conservative
    /// rubber-on-plastic value below the simulator's 0.9).
    pub mu: f64,
    /// Friction-cone edges of the linearisation (default 8).
    pub cone_edges: usize,
    /// Contacts kept per finger patch (default 4).
    pub points_per_finger: usize,
    /// Gravity in the cloud's frame (m/s^2; default `-9.81 z`, world z up).
    pub gravity: [f64; 3],
}

impl Default for RankingSettings {
    fn default() -> Self {
        Self { mu: 0.5, cone_edges: 8, points_per_finger: 4, gravity: [0.0, 0.0, -9.81] }
    }
}

/// The physical quality of one grasp.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PhysicalQuality {
    /// Weight balanced per unit total normal force (see the module docs; 0: cannot hold).
    pub gravity: f64,
    /// Ferrari-Canny epsilon about the centre of mass, torques divided by the object radius.
    pub epsilon: f64,
    /// Distance of the contacts' centroid from the centre of mass (m).
    pub com_offset: f64,
    /// The ranking score, `gravity + epsilon` (higher is better).
    pub score: f64,
}

/// The object's centre of mass estimated from its cloud (module docs).
pub fn centre_of_mass(cloud: &PointCloud) -> Point3<f64> {
    let pts = cloud.points();
    if pts.is_empty() {
        return Point3::origin();
    }
    let mean = pts.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / pts.len() as f64;
    let Some(normals) = cloud.normals() else { return Point3::from(mean) };
    // Closed surface: the normals of a uniform sample sum to about zero.
    let normal_sum = normals.iter().fold(Vector3::zeros(), |a, n| a + n);
    if normal_sum.norm() > 0.1 * pts.len() as f64 {
        return Point3::from(mean);
    }
    let (mut volume, mut moment) = (0.0, Vector3::zeros());
    for (p, n) in pts.iter().zip(normals) {
        let x = p.coords - mean;
        volume += x.dot(n) / 3.0;
        moment += x.component_mul(&x).component_mul(n) / 2.0;
    }
    if !(volume.is_finite() && volume > 0.0) {
        return Point3::from(mean);
    }
    let c = mean + moment / volume;
    let (lo, hi) = pts
        .iter()
        .fold((Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY)), |(lo, hi), p| {
            (lo.inf(&p.coords), hi.sup(&p.coords))
        });
    let inside = (0..3).all(|i| c[i] >= lo[i] && c[i] <= hi[i]);
    Point3::from(if inside { c } else { mean })
}

/// Up to `k` of `points` by farthest-point sampling, starting from the one
/// farthest from their centroid (indices).
fn spread(points: &[[f64; 3]], k: usize) -> Vec<usize> {
    if points.len() <= k {
        return (0..points.len()).collect();
    }
    let p = |i: usize| Vector3::from(points[i]);
    let centroid = (0..points.len()).fold(Vector3::zeros(), |a, i| a + p(i)) / points.len() as f64;
    let first =
        (0..points.len()).max_by(|&a, &b| (p(a) - centroid).norm().total_cmp(&(p(b) - centroid).norm()));
    let mut chosen = vec![first.unwrap_or(0)];
    let mut dist: Vec<f64> = (0..points.len()).map(|i| (p(i) - p(chosen[0])).norm()).collect();
    while chosen.len() < k {
        let next = (0..points.len()).max_by(|&a, &b| dist[a].total_cmp(&dist[b])).unwrap_or(0);
        chosen.push(next);
        for (i, d) in dist.iter_mut().enumerate() {
            *d = d.min((p(i) - p(next)).norm());
        }
    }
    chosen
}

/// The physical quality of `grasp` on an object with centre of mass `com`
/// and radius `radius` (torque scale).
pub fn physical_quality(
    grasp: &Grasp,
    com: &Point3<f64>,
    radius: f64,
    settings: &RankingSettings,
) -> Result<PhysicalQuality> {
    let mut contacts = Vec::new();
    for patch in &grasp.contacts {
        for i in spread(&patch.points, settings.points_per_finger.max(1)) {
            let n = Vector3::from(patch.normals[i]);
            if n.norm() > 1e-12 {
                contacts.push(Contact::with_friction(Point3::from(patch.points[i]), -n, settings.mu)?);
            }
        }
    }
    let offset = if contacts.is_empty() {
        0.0
    } else {
        let c = contacts.iter().fold(Vector3::zeros(), |a, c| a + c.position.coords) / contacts.len() as f64;
        (c - com.coords).norm()
    };
    let wrench =
        WrenchSettings { cone_edges: settings.cone_edges, torque_scale: radius.max(1e-6), center: *com };
    let mut scratch = QualityScratch::new();
    let epsilon = ferrari_canny_epsilon_with(&contacts, &wrench, &mut scratch)?;
    // The ray opposing gravity only counts when the contacts can hold the object at all.
    let gravity = if epsilon > 0.0 {
        let g = Vector3::from(settings.gravity);
        let up = if g.norm() > 0.0 { -g / g.norm() } else { Vector3::z() };
        ray_depth(&scratch.wrenches, &[up.x, up.y, up.z, 0.0, 0.0, 0.0])?.min(1e9)
    } else {
        0.0
    };
    Ok(PhysicalQuality { gravity, epsilon, com_offset: offset, score: gravity + epsilon })
}

/// Scores every valid grasp of `grasps` on `cloud` (in parallel; the result
/// does not depend on the thread count), stores each score in
/// [`Grasp::ranking`] and orders them: valid grasps first by descending score
/// (ties by fitting error), then the invalid ones in their previous order.
/// Returns the scores in the new order (`None` for invalid grasps).
pub fn rank_grasps(
    grasps: &mut Vec<Grasp>,
    cloud: &PointCloud,
    settings: &RankingSettings,
) -> Result<Vec<Option<PhysicalQuality>>> {
    let scores = physical_scores(grasps, cloud, settings)?;
    let mut scored: Vec<(Grasp, Option<PhysicalQuality>)> = grasps.drain(..).zip(scores).collect();
    // Stable: invalid grasps keep their order behind the valid ones.
    scored.sort_by(|(a, qa), (b, qb)| match (qa, qb) {
        (Some(x), Some(y)) => y.score.total_cmp(&x.score).then(a.fitting_error.total_cmp(&b.fitting_error)),
        (Some(_), None) => std::cmp::Ordering::Less,
        (None, Some(_)) => std::cmp::Ordering::Greater,
        (None, None) => std::cmp::Ordering::Equal,
    });
    let mut out = Vec::with_capacity(scored.len());
    for (mut g, q) in scored {
        g.ranking = q;
        grasps.push(g);
        out.push(q);
    }
    Ok(out)
}

/// The physical quality of every valid grasp of `grasps` on `cloud`, each about the object its
/// contacts lie on (`None` for invalid grasps), in the grasps' order; parallel, the result does
/// not depend on the thread count.
pub fn physical_scores(
    grasps: &[Grasp],
    cloud: &PointCloud,
    settings: &RankingSettings,
) -> Result<Vec<Option<PhysicalQuality>>> {
    let objects = Objects::of(cloud)?;
    grasps
        .par_iter()
        .map(|g| {
            let (com, radius) = objects.centre_for(g);
            g.is_valid().then(|| physical_quality(g, &com, radius, settings)).transpose()
        })
        .collect()
}

/// The objects of a cloud: one, or the DBSCAN clusters of a clutter cloud, each with its centre
/// of mass and radius, so that a grasp is scored about the object it holds.
struct Objects {
    /// (centre of mass, radius) per object; the last entry is the whole cloud's.
    centres: Vec<(Point3<f64>, f64)>,
    /// Cluster of each point (`None`: noise, or the cloud is one object).
    labels: Vec<Option<usize>>,
    tree: Option<KdTree>,
}

/// Neighbour distance, in median point spacings, that links points into one object.
const LINK_SPACINGS: f64 = 4.0;
/// Points whose spacing is sampled to estimate the cloud's median spacing.
const SPACING_SAMPLES: usize = 256;

impl Objects {
    fn of(cloud: &PointCloud) -> Result<Self> {
        let pts = cloud.points();
        let com = centre_of_mass(cloud);
        let whole = (com, characteristic_length(pts, &com));
        let single = || Objects { centres: vec![whole], labels: Vec::new(), tree: None };
        if pts.len() < 2 * SPACING_SAMPLES {
            return Ok(single());
        }
        let tree = KdTree::new(pts)?;
        let step = pts.len() / SPACING_SAMPLES;
        let mut spacing: Vec<f64> = (0..SPACING_SAMPLES)
            .map(|i| tree.k_nearest_vec(&pts[i * step], 2).last().map_or(0.0, |&(_, d)| d))
            .collect();
        spacing.sort_by(f64::total_cmp);
        let eps = LINK_SPACINGS * spacing[spacing.len() / 2];
        if !(eps.is_finite() && eps > 0.0) {
            return Ok(single());
        }
        let clusters = dbscan(cloud, eps, 4)?;
        if clusters.num_clusters <= 1 {
            return Ok(single());
        }
        let mut centres = Vec::with_capacity(clusters.num_clusters + 1);
        for c in 0..clusters.num_clusters {
            let part = cloud.select(&clusters.members(c))?;
            let com = centre_of_mass(&part);
            centres.push((com, characteristic_length(part.points(), &com)));
        }
        centres.push(whole);
        Ok(Objects { centres, labels: clusters.labels, tree: Some(tree) })
    }

    /// The centre and radius of the object most of `grasp`'s contact points lie on.
    fn centre_for(&self, grasp: &Grasp) -> (Point3<f64>, f64) {
        let whole = self.centres[self.centres.len() - 1];
        let Some(tree) = &self.tree else { return whole };
        let mut votes = vec![0usize; self.centres.len() - 1];
        for p in grasp.contacts.iter().flat_map(|c| &c.points) {
            let (i, _) = tree.nearest(&Point3::from(*p));
            if let Some(c) = self.labels[i] {
                votes[c] += 1;
            }
        }
        match votes.iter().enumerate().max_by_key(|&(c, v)| (*v, std::cmp::Reverse(c))) {
            Some((c, &v)) if v > 0 => self.centres[c],
            _ => whole,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grasp::ContactPatch;
    use dexplan_geometry::robot::HandConfig;
    use dexplan_geometry::shapes::{BoxParams, SphereParams, cuboid, sphere};

    /// A valid two-finger grasp with patches of `points` (outward normals `±y`).
    fn grasp(left: Vec<[f64; 3]>, right: Vec<[f64; 3]>) -> Grasp {
        let patch = |finger: usize, points: Vec<[f64; 3]>, ny: f64| ContactPatch {
            finger,
            normals: vec![[0.0, ny, 0.0]; points.len()],
            points,
        };
        Grasp {
            config: HandConfig {
                palm: nalgebra::Isometry3::identity(),
                q: nalgebra::DVector::from_element(1, 0.01),
            },
            width: 0.02,
            fitting_error: 0.001,
            collision: false,
            width_feasible: true,
            closed_at_limit: false,
            contacts: vec![patch(0, left, 1.0), patch(1, right, -1.0)],
            iterations: 1,
            sample: Some(0),
            quality: None,
            ranking: None,
        }
    }

    /// A square patch of half-side `h` around `(x, y, z)` on a face normal to y.
    fn square(x: f64, y: f64, z: f64, h: f64) -> Vec<[f64; 3]> {
        vec![[x - h, y, z - h], [x + h, y, z - h], [x + h, y, z + h], [x - h, y, z + h], [x, y, z]]
    }

    #[test]
    fn the_centre_of_mass_of_a_closed_sample_is_the_volume_centroid() {
        // A box with a heavy half: the surface centroid of an L-shaped union would differ; for a
        // closed box the divergence estimate lands on its centre, for a sphere on its centre.
        let b = cuboid(&BoxParams { x: 0.1, y: 0.04, z: 0.02 }).unwrap();
        let shifted = b.transformed(&nalgebra::Isometry3::translation(0.3, -0.2, 0.1));
        let c = centre_of_mass(&shifted.sample_surface(4000, 1).unwrap());
        assert!((c - Point3::new(0.3, -0.2, 0.1)).norm() < 2e-3, "{c}");
        let s = sphere(&SphereParams { radius: 0.03, ..Default::default() }).unwrap();
        assert!(centre_of_mass(&s.sample_surface(3000, 2).unwrap()).coords.norm() < 1.5e-3);
        // A hemisphere (closed: dome + flat disc): its volume centroid is 3R/8 above the disc,
        // while the surface points' centroid is at R/3 (dome area 2 pi R^2 at height R/2, disc at 0).
        let mut profile = vec![(0.0, 0.0)];
        profile.extend((0..32).map(|i| {
            let a = std::f64::consts::FRAC_PI_2 * i as f64 / 32.0;
            (a.cos(), a.sin())
        }));
        profile.push((0.0, 1.0));
        let dome = dexplan_geometry::shapes::revolve(&profile, 96).unwrap();
        let cloud = dome.sample_surface(20000, 3).unwrap();
        let c = centre_of_mass(&cloud);
        assert!((c.z - 0.375).abs() < 0.02, "hemisphere centre of mass at {}", c.z);
        let mean_z = cloud.points().iter().map(|p| p.z).sum::<f64>() / cloud.len() as f64;
        assert!((mean_z - 1.0 / 3.0).abs() < 0.02, "surface centroid at {mean_z}");
    }

    #[test]
    fn a_pinch_far_from_the_centre_holds_less_weight_than_one_across_it() {
        let com = Point3::origin();
        let settings = RankingSettings::default();
        // Pads across the centre of mass on the faces y = -/+ 0.01.
        let across = grasp(square(0.0, -0.01, 0.0, 0.004), square(0.0, 0.01, 0.0, 0.004));
        // The same pads 4 cm to the side (+x): gravity at the centre twists the object out.
        let rim = grasp(square(0.04, -0.01, 0.0, 0.004), square(0.04, 0.01, 0.0, 0.004));
        let a = physical_quality(&across, &com, 0.05, &settings).unwrap();
        let b = physical_quality(&rim, &com, 0.05, &settings).unwrap();
        // Across the centre: friction of both pads carries the weight, about mu per unit normal force
        // (inscribed 8-edge pyramid: between mu cos(pi/8) and mu; the LP is accurate to about 1e-8).
        assert!(a.gravity > 0.45 && a.gravity <= 0.5 + 1e-7, "{a:?}");
        assert!(b.gravity < 0.5 * a.gravity, "{a:?} {b:?}");
        assert!(a.score > b.score && a.epsilon > b.epsilon);
        assert!(a.com_offset < 1e-12 && (b.com_offset - 0.04).abs() < 1e-12);
        // Single points at the rim (no patch): no pure force through the centre, nothing held.
        let points = grasp(vec![[0.04, -0.01, 0.0]], vec![[0.04, 0.01, 0.0]]);
        assert_eq!(physical_quality(&points, &com, 0.05, &settings).unwrap().gravity, 0.0);
    }

    #[test]
    fn in_clutter_each_grasp_is_scored_about_the_object_it_holds() {
        // Box B alone, and box B next to a larger box A 10 cm away in one cloud: a grasp across
        // B's centre scores the same in both (about B's centre of mass, not the pair's).
        let b = cuboid(&BoxParams { x: 0.1, y: 0.02, z: 0.02 }).unwrap();
        let alone = b.sample_surface(3000, 1).unwrap();
        let a = cuboid(&BoxParams { x: 0.06, y: 0.06, z: 0.06 })
            .unwrap()
            .transformed(&nalgebra::Isometry3::translation(0.0, 0.13, 0.0));
        let clutter = alone.concat(&a.sample_surface(6000, 2).unwrap());
        let across = grasp(square(0.0, -0.01, 0.0, 0.004), square(0.0, 0.01, 0.0, 0.004));
        let score = |cloud: &PointCloud| {
            let mut gs = vec![across.clone()];
            rank_grasps(&mut gs, cloud, &RankingSettings::default()).unwrap()[0].unwrap()
        };
        let (one, two) = (score(&alone), score(&clutter));
        assert!((one.score - two.score).abs() < 1e-9 && one.com_offset < 2e-3, "{one:?} {two:?}");
        // Scored about the pair's centre instead, the same grasp would be off-centre by about 7 cm.
        let pair = centre_of_mass(&clutter);
        assert!(pair.coords.norm() > 0.05, "{pair}");
    }

    #[test]
    fn ranking_puts_valid_grasps_first_by_score_and_is_invariant_to_input_order() {
        let b = cuboid(&BoxParams { x: 0.1, y: 0.02, z: 0.02 }).unwrap();
        let cloud = b.sample_surface(3000, 1).unwrap();
        let mut rim = grasp(square(0.04, -0.01, 0.0, 0.004), square(0.04, 0.01, 0.0, 0.004));
        rim.sample = Some(1);
        rim.fitting_error = 0.0001; // fits better: first by fitting error
        let mut across = grasp(square(0.0, -0.01, 0.0, 0.004), square(0.0, 0.01, 0.0, 0.004));
        across.sample = Some(2);
        let mut colliding = across.clone();
        colliding.collision = true;
        colliding.sample = Some(3);
        let mut grasps = vec![colliding.clone(), rim.clone(), across.clone()];
        let scores = rank_grasps(&mut grasps, &cloud, &RankingSettings::default()).unwrap();
        let order: Vec<_> = grasps.iter().map(|g| g.sample.unwrap()).collect();
        assert_eq!(order, [2, 1, 3]);
        assert!(scores[0].unwrap().score > scores[1].unwrap().score && scores[2].is_none());
        assert_eq!(grasps.iter().map(|g| g.ranking).collect::<Vec<_>>(), scores);
        let mut again = vec![across, colliding, rim];
        rank_grasps(&mut again, &cloud, &RankingSettings::default()).unwrap();
        assert_eq!(again.iter().map(|g| g.sample.unwrap()).collect::<Vec<_>>(), order);
    }
}
