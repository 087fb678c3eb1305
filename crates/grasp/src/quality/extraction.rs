//! Contact extraction for `Q_gsp` (thesis ch. 6, "Grasp Quality Evaluation").
//!
//! The thesis builds the grasp wrench space of a final MDISF grasp in four steps:
//!
//! 1. contact points are the nearest neighbours of the posed hand surface on the
//!    object: a hand point is kept if its nearest object point is within
//!    `max_distance`;
//! 2. contacts with a large normal alignment error are removed: the hand normal
//!    (outward from the hand) and the object normal (outward from the object) must
//!    be roughly opposite, `n_hand . n_obj <= -cos(max_misalignment)`;
//! 3. centre points and average normals are extracted by k-means: a seeded
//!    k-means per finger link on the surviving object points
//!    (`clusters_per_link` centres each, [`dexplan_geometry::cluster::kmeans_points`],
//!    seeded with `seed + link position` in ascending link order), averaging the
//!    inward normals `-n_obj`;
//! 4. the contacts use the soft-finger model.

use dexplan_geometry::cluster::{KMeansSettings, kmeans_points};
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use nalgebra::{Point3, Vector3};

use super::contact::{Contact, ContactModel};
use crate::error::{GraspError, Result};

/// Settings of the contact extraction. The thesis gives no values for steps 1-3;
/// the defaults are this crate's choices, the contact model is the thesis's
/// soft finger.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExtractionSettings {
    /// Largest hand-to-object distance of a contact, metres (default 0.005).
    pub max_distance: f64,
    /// Largest angle between the hand normal and the reversed object normal,
    /// radians (default 30 degrees).
    pub max_misalignment: f64,
    /// k-means centres per finger link (default 1: one contact per touching link).
    pub clusters_per_link: usize,
    /// Lloyd iterations of the k-means (default 20).
    pub kmeans_iterations: usize,
    /// Seed of the k-means++ seeding (default 0).
    pub seed: u64,
    /// Contact model of the extracted contacts: soft finger (thesis ch. 6, ref. [69])
    /// with `mu = 0.5` and torsional friction 0.005 m (the torsional coefficient of
    /// the thesis's MuJoCo contacts, ch. 8).
    pub model: ContactModel,
}

impl Default for ExtractionSettings {
    fn default() -> Self {
        ExtractionSettings {
            max_distance: 0.005,
            max_misalignment: 30f64.to_radians(),
            clusters_per_link: 1,
            kmeans_iterations: 20,
            seed: 0,
            model: ContactModel::SoftFinger { mu: 0.5, torsional_mu: 0.005 },
        }
    }
}

/// An object cloud prepared for repeated contact extraction (KD-tree built once).
pub struct ContactExtractor {
    points: Vec<Point3<f64>>,
    normals: Vec<Vector3<f64>>,
    tree: Option<ImmutableKdTree<f64, 3>>,
}

impl std::fmt::Debug for ContactExtractor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ContactExtractor").field("points", &self.points.len()).finish()
    }
}

impl ContactExtractor {
    /// Prepares the object cloud (points and outward unit normals).
    pub fn new(points: &[Point3<f64>], normals: &[Vector3<f64>]) -> Result<Self> {
        if points.len() != normals.len() {
            return Err(GraspError::invalid(format!(
                "contact extraction: object cloud has {} points but {} normals",
                points.len(),
                normals.len()
            )));
        }
        if let Some(i) = points
            .iter()
            .zip(normals)
            .position(|(p, n)| !(p.coords.iter().chain(n.iter()).all(|v| v.is_finite()) && n.norm() > 1e-12))
        {
            return Err(GraspError::invalid(format!(
                "contact extraction: object point {i} has a non-finite position or a zero normal"
            )));
        }
        let coords: Vec<[f64; 3]> = points.iter().map(|p| [p.x, p.y, p.z]).collect();
        let tree = if coords.is_empty() {
            None
        } else {
            Some(ImmutableKdTree::new_from_slice(&coords).map_err(|e| {
                GraspError::invalid(format!("contact extraction: cannot index the object cloud: {e:?}"))
            })?)
        };
        Ok(ContactExtractor {
            points: points.to_vec(),
            normals: normals.iter().map(|n| n.normalize()).collect(),
            tree,
        })
    }

    /// Extracts contacts from the posed hand surface: points, outward normals and
    /// a finger/link id per point. Contacts come out grouped by ascending link id.
    /// No contact found gives an empty list.
    pub fn extract(
        &self,
        hand_points: &[Point3<f64>],
        hand_normals: &[Vector3<f64>],
        link_ids: &[usize],
        settings: &ExtractionSettings,
    ) -> Result<Vec<Contact>> {
        if hand_points.len() != hand_normals.len() || hand_points.len() != link_ids.len() {
            return Err(GraspError::invalid(format!(
                "contact extraction: hand surface has {} points, {} normals, {} link ids",
                hand_points.len(),
                hand_normals.len(),
                link_ids.len()
            )));
        }
        settings.model.validate()?;
        let Some(tree) = &self.tree else { return Ok(Vec::new()) };
        let max_d2 = settings.max_distance * settings.max_distance;
        let cos_max = settings.max_misalignment.cos();
        // (link id, object point index) of the surviving candidates.
        let mut candidates: Vec<(usize, usize)> = Vec::new();
        for ((p, n), &link) in hand_points.iter().zip(hand_normals).zip(link_ids) {
            if !p.coords.iter().chain(n.iter()).all(|v| v.is_finite()) {
                continue;
            }
            let nn = tree.query(&[p.x, p.y, p.z]).nearest_one::<SquaredEuclidean<f64>>().execute();
            let j = nn.item as usize;
            let norm = n.norm();
            if nn.distance <= max_d2 && norm > 0.0 && n.dot(&self.normals[j]) / norm <= -cos_max {
                candidates.push((link, j));
            }
        }
        candidates.sort_unstable();
        let mut group = Vec::new();
        let mut contacts = Vec::new();
        for (link_pos, chunk) in candidates.chunk_by(|a, b| a.0 == b.0).enumerate() {
            group.clear();
            group.extend(chunk.iter().map(|&(_, j)| self.points[j]));
            // Fewer candidates than centres: one centre per candidate. Coincident points give
            // duplicate centres whose clusters stay empty (ties go to the lower centre) and are
            // skipped below.
            let k = settings.clusters_per_link.max(1).min(group.len());
            let km_settings = KMeansSettings {
                max_iterations: settings.kmeans_iterations.max(1),
                tolerance: 0.0,
                seed: settings.seed.wrapping_add(link_pos as u64),
            };
            let assignment = kmeans_points(&group, k, &km_settings)?.labels;
            for c in 0..k {
                let mut pos = Vector3::zeros();
                let mut normal = Vector3::zeros();
                let mut count = 0usize;
                for (&a, &(_, j)) in assignment.iter().zip(chunk) {
                    if a == c {
                        pos += self.points[j].coords;
                        normal -= self.normals[j];
                        count += 1;
                    }
                }
                if count == 0 || normal.norm() < 1e-9 * count as f64 {
                    continue;
                }
                if let Ok(contact) = Contact::new(Point3::from(pos / count as f64), normal, settings.model) {
                    contacts.push(contact);
                }
            }
        }
        Ok(contacts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extracts_one_contact_per_touching_link() {
        // Object: a small patch on the plane z = 0 with normals +z.
        let mut pts = Vec::new();
        for i in -5..=5 {
            for j in -5..=5 {
                pts.push(Point3::new(i as f64 * 0.002, j as f64 * 0.002, 0.0));
            }
        }
        let normals = vec![Vector3::z(); pts.len()];
        let ex = ContactExtractor::new(&pts, &normals).unwrap();
        // Link 0 touches (normal -z, 1 mm above); link 1 is too far; link 2 is misaligned.
        let mut hp = Vec::new();
        let mut hn = Vec::new();
        let mut ids = Vec::new();
        for k in 0..4 {
            let x = k as f64 * 0.002;
            hp.extend([Point3::new(x, 0.0, 0.001), Point3::new(x, 0.0, 0.05), Point3::new(x, 0.002, 0.001)]);
            hn.extend([-Vector3::z(), -Vector3::z(), Vector3::x()]);
            ids.extend([0, 1, 2]);
        }
        let contacts = ex.extract(&hp, &hn, &ids, &ExtractionSettings::default()).unwrap();
        assert_eq!(contacts.len(), 1);
        assert!((contacts[0].position - Point3::new(0.003, 0.0, 0.0)).norm() < 1e-12);
        assert!((contacts[0].normal + Vector3::z()).norm() < 1e-12);
        assert!(ex.extract(&hp, &hn, &ids[..1], &ExtractionSettings::default()).is_err());
    }

    #[test]
    fn clusters_per_link_splits_blobs_and_merges_duplicates() {
        // Two object patches 4 cm apart on z = 0; one link touches both, another touches a single point.
        let mut pts = Vec::new();
        for x0 in [0.0, 0.04] {
            for i in 0..5 {
                pts.push(Point3::new(x0 + i as f64 * 0.001, 0.0, 0.0));
            }
        }
        pts.push(Point3::new(0.0, 0.1, 0.0));
        let ex = ContactExtractor::new(&pts, &vec![Vector3::z(); pts.len()]).unwrap();
        let mut hp: Vec<_> = pts[..10].iter().map(|p| p + Vector3::new(0.0, 0.0, 0.001)).collect();
        let mut ids = vec![0; 10];
        for _ in 0..4 {
            hp.push(Point3::new(0.0, 0.1, 0.002));
            ids.push(1);
        }
        let hn = vec![-Vector3::z(); hp.len()];
        let s = ExtractionSettings { clusters_per_link: 3, ..Default::default() };
        let contacts = ex.extract(&hp, &hn, &ids, &s).unwrap();
        // Link 0: 3 centres over 2 blobs (one blob split in two); link 1: 4 hits of one object point.
        assert_eq!(contacts.len(), 4, "{contacts:?}");
        assert!((contacts[3].position - Point3::new(0.0, 0.1, 0.0)).norm() < 1e-12);
        let two = ExtractionSettings { clusters_per_link: 2, ..Default::default() };
        let mut xs: Vec<f64> = ex
            .extract(&hp[..10], &hn[..10], &ids[..10], &two)
            .unwrap()
            .iter()
            .map(|c| c.position.x)
            .collect();
        xs.sort_by(f64::total_cmp);
        assert_eq!(xs.len(), 2);
        assert!((xs[0] - 0.002).abs() < 1e-12 && (xs[1] - 0.042).abs() < 1e-12, "{xs:?}");
        // Deterministic for the seed.
        assert_eq!(ex.extract(&hp, &hn, &ids, &s).unwrap(), contacts);
    }
}
