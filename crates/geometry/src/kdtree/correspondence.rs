//! Filtered nearest-neighbour correspondences for surface fitting.
//!
//! Thesis ch. 2 (ISF, "correspondence matching", Fig. 2.2a and Alg. 2 lines
//! 8-9): each source point `p_i` (gripper surface) is paired with its nearest
//! neighbour `q_i` on the target (object) surface via the KD-tree, then
//! - outlier filtering removes pairs whose distance exceeds a maximum,
//! - optionally, pairs whose normals disagree by more than a maximum angle are
//!   removed (when both sides have normals; a finger touching a surface has its
//!   outward normal opposed to the object's, hence [`NormalAgreement::Opposed`]),
//! - duplicate filtering: when several source points map to the same target
//!   point only the pair with the minimum distance is kept (ties: lowest source index).
//!
//! Results are ordered by source index. The buffers of [`Correspondences`] are
//! reused between calls, so a fitting loop does not allocate in steady state.
//! The parallel variants compute the nearest neighbours with rayon and apply the
//! same sequential filtering, so they give identical results.

use nalgebra::{Point3, Vector3};
use rayon::prelude::*;

use super::KdTree;
use crate::error::{GeometryError, Result};

/// Source points per rayon task in the parallel variants.
const PAR_CHUNK: usize = 256;

/// How source and target normals are expected to relate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NormalAgreement {
    /// Normals should point the same way (e.g. registering two scans of one surface).
    Aligned,
    /// Normals should point opposite ways (a finger surface touching an object).
    Opposed,
}

/// Filtering applied to nearest-neighbour pairs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CorrespondenceFilter {
    /// Pairs farther apart than this (m) are outliers and removed. `f64::INFINITY` keeps all.
    pub max_distance: f64,
    /// Maximum angle (rad) between the source normal and the (possibly negated,
    /// see `normal_agreement`) target normal; `None` disables the normal filter.
    /// Only used by the `*_oriented` methods on a tree that has normals.
    pub max_normal_angle: Option<f64>,
    /// Expected relation of the normals for the angle filter.
    pub normal_agreement: NormalAgreement,
    /// Keep only the closest pair per target point.
    pub remove_duplicates: bool,
}

impl Default for CorrespondenceFilter {
    /// No distance limit, no normal filter, duplicates removed.
    fn default() -> Self {
        Self {
            max_distance: f64::INFINITY,
            max_normal_angle: None,
            normal_agreement: NormalAgreement::Opposed,
            remove_duplicates: true,
        }
    }
}

impl CorrespondenceFilter {
    fn validate(&self) -> Result<()> {
        if self.max_distance.is_nan() || self.max_distance < 0.0 {
            return Err(GeometryError::invalid(format!(
                "correspondence max_distance must be >= 0, got {}",
                self.max_distance
            )));
        }
        if let Some(a) = self.max_normal_angle
            && !(a.is_finite() && a >= 0.0)
        {
            return Err(GeometryError::invalid(format!(
                "correspondence max_normal_angle must be finite and >= 0 rad, got {a}"
            )));
        }
        Ok(())
    }
}

/// One kept source-target pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Correspondence {
    /// Index into the source points.
    pub source: usize,
    /// Index into the tree's (target) points.
    pub target: usize,
    /// Euclidean distance between them (m).
    pub distance: f64,
}

/// Reusable output of [`KdTree::correspondences`]: the kept pairs (by source
/// index) and counts of what was filtered.
#[derive(Debug, Clone, Default)]
pub struct Correspondences {
    pairs: Vec<Correspondence>,
    nearest: Vec<(u32, f64)>,
    best_for_target: Vec<u32>,
    outliers: usize,
    normal_rejected: usize,
    duplicates: usize,
}

impl Correspondences {
    /// Empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// Kept pairs, ordered by source index.
    pub fn pairs(&self) -> &[Correspondence] {
        &self.pairs
    }

    /// Number of kept pairs.
    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    /// Whether no pair was kept.
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    /// Pairs removed because they were farther apart than `max_distance`.
    pub fn outliers(&self) -> usize {
        self.outliers
    }

    /// Pairs removed by the normal-angle filter.
    pub fn normal_rejected(&self) -> usize {
        self.normal_rejected
    }

    /// Pairs removed because a closer source point took the same target.
    pub fn duplicates(&self) -> usize {
        self.duplicates
    }

    /// Mean distance of the kept pairs, `None` when there are none.
    pub fn mean_distance(&self) -> Option<f64> {
        if self.pairs.is_empty() {
            return None;
        }
        Some(self.pairs.iter().map(|c| c.distance).sum::<f64>() / self.pairs.len() as f64)
    }
}

impl KdTree {
    /// Nearest-neighbour correspondences of `source` into this tree, filtered
    /// by distance and duplicates (the normal filter is ignored here; see
    /// [`KdTree::correspondences_oriented`]). Reuses `out`'s buffers.
    ///
    /// ```
    /// use dexplan_geometry::{CorrespondenceFilter, Correspondences, KdTree};
    /// use nalgebra::Point3;
    /// let tree = KdTree::new(&[Point3::origin(), Point3::new(1.0, 0.0, 0.0)]).unwrap();
    /// let src = [Point3::new(0.1, 0.0, 0.0), Point3::new(0.2, 0.0, 0.0), Point3::new(5.0, 0.0, 0.0)];
    /// let filter = CorrespondenceFilter { max_distance: 1.0, ..Default::default() };
    /// let mut out = Correspondences::new();
    /// tree.correspondences(&src, &filter, &mut out).unwrap();
    /// assert_eq!(out.len(), 1); // source 1 duplicates source 0's target; source 2 is an outlier
    /// assert_eq!((out.pairs()[0].source, out.pairs()[0].target), (0, 0));
    /// assert_eq!((out.duplicates(), out.outliers()), (1, 1));
    /// ```
    pub fn correspondences(
        &self,
        source: &[Point3<f64>],
        filter: &CorrespondenceFilter,
        out: &mut Correspondences,
    ) -> Result<()> {
        filter.validate()?;
        self.fill_nearest(source, filter.max_distance, out, false);
        self.filter_pairs(None, filter, out);
        Ok(())
    }

    /// [`KdTree::correspondences`] with the nearest-neighbour search spread
    /// over rayon's pool; results are identical.
    pub fn par_correspondences(
        &self,
        source: &[Point3<f64>],
        filter: &CorrespondenceFilter,
        out: &mut Correspondences,
    ) -> Result<()> {
        filter.validate()?;
        self.fill_nearest(source, filter.max_distance, out, true);
        self.filter_pairs(None, filter, out);
        Ok(())
    }

    /// Like [`KdTree::correspondences`], additionally applying the
    /// normal-angle filter when `filter.max_normal_angle` is set. Fails when
    /// the filter is set but the tree has no normals, or when
    /// `source_normals` does not match `source` in length.
    pub fn correspondences_oriented(
        &self,
        source: &[Point3<f64>],
        source_normals: &[Vector3<f64>],
        filter: &CorrespondenceFilter,
        out: &mut Correspondences,
    ) -> Result<()> {
        self.check_oriented(source, source_normals, filter)?;
        self.fill_nearest(source, filter.max_distance, out, false);
        self.filter_pairs(Some(source_normals), filter, out);
        Ok(())
    }

    /// Parallel [`KdTree::correspondences_oriented`]; results are identical.
    pub fn par_correspondences_oriented(
        &self,
        source: &[Point3<f64>],
        source_normals: &[Vector3<f64>],
        filter: &CorrespondenceFilter,
        out: &mut Correspondences,
    ) -> Result<()> {
        self.check_oriented(source, source_normals, filter)?;
        self.fill_nearest(source, filter.max_distance, out, true);
        self.filter_pairs(Some(source_normals), filter, out);
        Ok(())
    }

    fn check_oriented(
        &self,
        source: &[Point3<f64>],
        source_normals: &[Vector3<f64>],
        filter: &CorrespondenceFilter,
    ) -> Result<()> {
        filter.validate()?;
        if source_normals.len() != source.len() {
            return Err(GeometryError::invalid(format!(
                "{} source normals given for {} source points",
                source_normals.len(),
                source.len()
            )));
        }
        if filter.max_normal_angle.is_some() && self.normals.is_none() {
            return Err(GeometryError::invalid(
                "normal-angle correspondence filter requested but the KD-tree was built without normals \
                 (build it with KdTree::from_cloud on a cloud that has normals)",
            ));
        }
        Ok(())
    }

    /// Nearest target of every source point, searched only within `max_distance`: a source
    /// with no target that close gets `(u32::MAX, bound)`, an outlier for the filter (the
    /// bound is the next float above `max_distance^2`), and every other answer is the
    /// unbounded search's. Far sources are then cheap.
    fn fill_nearest(
        &self,
        source: &[Point3<f64>],
        max_distance: f64,
        out: &mut Correspondences,
        parallel: bool,
    ) {
        out.nearest.clear();
        out.nearest.resize(source.len(), (0, 0.0));
        let bound = (max_distance * max_distance).next_up();
        let query = |p: &Point3<f64>| self.tree.nearest_below(&[p.x, p.y, p.z], bound);
        if parallel {
            out.nearest.par_chunks_mut(PAR_CHUNK).zip(source.par_chunks(PAR_CHUNK)).for_each(|(dst, src)| {
                for (d, p) in dst.iter_mut().zip(src) {
                    *d = query(p);
                }
            });
        } else {
            for (d, p) in out.nearest.iter_mut().zip(source) {
                *d = query(p);
            }
        }
    }

    fn filter_pairs(
        &self,
        source_normals: Option<&[Vector3<f64>]>,
        filter: &CorrespondenceFilter,
        out: &mut Correspondences,
    ) {
        out.pairs.clear();
        out.outliers = 0;
        out.normal_rejected = 0;
        out.duplicates = 0;
        let max_d2 = filter.max_distance * filter.max_distance;
        let normal_check = match (source_normals, self.normals.as_deref(), filter.max_normal_angle) {
            (Some(sn), Some(tn), Some(angle)) => {
                let sign = match filter.normal_agreement {
                    NormalAgreement::Aligned => 1.0,
                    NormalAgreement::Opposed => -1.0,
                };
                Some((sn, tn, sign, angle.min(std::f64::consts::PI).cos()))
            }
            _ => None,
        };
        // First pass: distance and normal filters; candidates go to `pairs`.
        for (s, &(t, d2)) in out.nearest.iter().enumerate() {
            // No target found (beyond the bound, or a NaN query) is an outlier too.
            if d2 > max_d2 || t == u32::MAX {
                out.outliers += 1;
                continue;
            }
            if let Some((sn, tn, sign, cos_max)) = normal_check
                && sign * sn[s].dot(&tn[t as usize]) < cos_max
            {
                out.normal_rejected += 1;
                continue;
            }
            out.pairs.push(Correspondence { source: s, target: t as usize, distance: d2.sqrt() });
        }
        if !filter.remove_duplicates {
            return;
        }
        // Second pass: per target, remember the closest candidate (position in `pairs`).
        if out.best_for_target.len() != self.len() {
            out.best_for_target.clear();
            out.best_for_target.resize(self.len(), u32::MAX);
        }
        let best = &mut out.best_for_target;
        for (k, c) in out.pairs.iter().enumerate() {
            let slot = &mut best[c.target];
            // Candidates come in increasing source order, so `<` keeps the lowest source on ties.
            if *slot == u32::MAX || c.distance < out.pairs[*slot as usize].distance {
                *slot = k as u32;
            }
        }
        let before = out.pairs.len();
        let mut k = 0usize;
        out.pairs.retain(|c| {
            let keep = best[c.target] as usize == k;
            k += 1;
            keep
        });
        out.duplicates = before - out.pairs.len();
        // Reset only the touched slots so the next call starts clean without an O(n_target) pass.
        for c in &out.pairs {
            best[c.target] = u32::MAX;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_filter_and_validation() {
        let cloud = crate::PointCloud::with_normals(
            vec![Point3::origin(), Point3::new(1.0, 0.0, 0.0)],
            vec![Vector3::z(), Vector3::x()],
        )
        .unwrap();
        let tree = KdTree::from_cloud(&cloud).unwrap();
        let src = [Point3::new(0.0, 0.0, 0.1), Point3::new(1.0, 0.0, 0.1)];
        let src_n = [-Vector3::z(), -Vector3::z()];
        let filter = CorrespondenceFilter { max_normal_angle: Some(0.3), ..Default::default() };
        let mut out = Correspondences::new();
        tree.correspondences_oriented(&src, &src_n, &filter, &mut out).unwrap();
        assert_eq!(out.len(), 1);
        assert_eq!(out.pairs()[0].target, 0);
        assert_eq!(out.normal_rejected(), 1);
        let aligned = CorrespondenceFilter { normal_agreement: NormalAgreement::Aligned, ..filter };
        tree.correspondences_oriented(&src, &src_n, &aligned, &mut out).unwrap();
        assert_eq!(out.len(), 0);
        assert!(tree.correspondences_oriented(&src, &src_n[..1], &filter, &mut out).is_err());
        let bare = KdTree::new(cloud.points()).unwrap();
        assert!(bare.correspondences_oriented(&src, &src_n, &filter, &mut out).is_err());
        let bad = CorrespondenceFilter { max_distance: f64::NAN, ..Default::default() };
        assert!(tree.correspondences(&src, &bad, &mut out).is_err());
    }
}
