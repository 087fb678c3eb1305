//! Voxel-grid downsampling.
//!
//! Space is divided into cubes of edge `voxel` aligned with the origin (voxel
//! key `floor(p / voxel)` per axis); every occupied voxel becomes one output
//! point, the mean of its points. Normals, when present, are averaged and
//! renormalised (if they cancel out, the first point's normal is kept). Output
//! is ordered by voxel key (x, then y, then z), so it does not depend on the
//! input order of points in different voxels, and within a voxel points are
//! summed in index order: the result is deterministic.

use nalgebra::{Point3, Vector3};
use rayon::prelude::*;

use super::check_positive;
use crate::cloud::PointCloud;
use crate::error::{GeometryError, Result};

/// Voxel indices must stay well inside `i64` (and exact in `f64`).
const MAX_VOXEL_INDEX: f64 = (1u64 << 52) as f64;

/// The cloud downsampled to one point per occupied voxel of edge `voxel` (m).
/// Fails on a non-positive or non-finite `voxel`, or one so small against the
/// coordinates that voxel indices would overflow.
///
/// ```
/// use dexplan_geometry::PointCloud;
/// use dexplan_geometry::process::voxel_downsample;
/// use nalgebra::Point3;
/// let c = PointCloud::new(vec![Point3::new(0.1, 0.1, 0.1), Point3::new(0.3, 0.1, 0.1), Point3::new(1.5, 0.0, 0.0)]).unwrap();
/// let d = voxel_downsample(&c, 1.0).unwrap();
/// assert_eq!(d.len(), 2);
/// assert!((d.points()[0].x - 0.2).abs() < 1e-12);
/// ```
pub fn voxel_downsample(cloud: &PointCloud, voxel: f64) -> Result<PointCloud> {
    voxel_downsample_with_map(cloud, voxel).map(|(c, _)| c)
}

/// [`voxel_downsample`], also returning for every input point the index of the
/// output point (voxel) it was merged into.
pub fn voxel_downsample_with_map(cloud: &PointCloud, voxel: f64) -> Result<(PointCloud, Vec<usize>)> {
    check_positive("voxel size", voxel)?;
    let points = cloud.points();
    let inv = 1.0 / voxel;
    let mut keyed: Vec<([i64; 3], u32)> = Vec::with_capacity(points.len());
    if points.len() > u32::MAX as usize {
        return Err(GeometryError::invalid("voxel downsampling supports at most 2^32 - 1 points"));
    }
    for (i, p) in points.iter().enumerate() {
        let mut key = [0i64; 3];
        for axis in 0..3 {
            let f = (p[axis] * inv).floor();
            if f.is_nan() || f.abs() >= MAX_VOXEL_INDEX {
                return Err(GeometryError::invalid(format!(
                    "voxel size {voxel} m is too small for point {i} ({}, {}, {}): voxel index overflows",
                    p.x, p.y, p.z
                )));
            }
            key[axis] = f as i64;
        }
        keyed.push((key, i as u32));
    }
    // Pack keys (relative to the smallest) into one u64 when every axis spans
    // fewer than 2^21 voxels: same order as the lexicographic [i64; 3] key, faster sort.
    let mut lo = [i64::MAX; 3];
    let mut hi = [i64::MIN; 3];
    for (key, _) in &keyed {
        for a in 0..3 {
            lo[a] = lo[a].min(key[a]);
            hi[a] = hi[a].max(key[a]);
        }
    }
    let packable = (0..3).all(|a| keyed.is_empty() || hi[a] - lo[a] < (1 << 21));
    let order: Vec<u32> = if packable {
        let mut packed: Vec<(u64, u32)> = keyed
            .iter()
            .map(|(k, i)| {
                let rel = |a: usize| (k[a] - lo[a]) as u64;
                ((rel(0) << 42) | (rel(1) << 21) | rel(2), *i)
            })
            .collect();
        // (key, index) pairs are unique, so an unstable sort is deterministic.
        packed.par_sort_unstable();
        packed.into_iter().map(|(_, i)| i).collect()
    } else {
        keyed.par_sort_unstable();
        keyed.iter().map(|(_, i)| *i).collect()
    };
    let voxel_key = |i: u32| {
        let p = &points[i as usize];
        [(p.x * inv).floor(), (p.y * inv).floor(), (p.z * inv).floor()]
    };
    merge_groups(cloud, &order, voxel_key)
}

/// Means of consecutive runs of `order` with equal voxel key, and the map from
/// input point to output point.
fn merge_groups(
    cloud: &PointCloud,
    order: &[u32],
    voxel_key: impl Fn(u32) -> [f64; 3],
) -> Result<(PointCloud, Vec<usize>)> {
    let points = cloud.points();
    let normals = cloud.normals();
    let mut out_points = Vec::new();
    let mut out_normals: Vec<Vector3<f64>> = Vec::new();
    let mut map = vec![0usize; points.len()];
    let mut start = 0;
    while start < order.len() {
        let key = voxel_key(order[start]);
        let mut end = start;
        let mut sum = Vector3::zeros();
        let mut nsum = Vector3::zeros();
        while end < order.len() && voxel_key(order[end]) == key {
            let i = order[end] as usize;
            sum += points[i].coords;
            if let Some(ns) = normals {
                nsum += ns[i];
            }
            map[i] = out_points.len();
            end += 1;
        }
        out_points.push(Point3::from(sum / (end - start) as f64));
        if let Some(ns) = normals {
            let norm = nsum.norm();
            let first = order[start] as usize;
            out_normals.push(if norm > 1e-9 * (end - start) as f64 { nsum / norm } else { ns[first] });
        }
        start = end;
    }
    // Fails only if a sum overflows (coordinates near f64::MAX).
    let out = match normals {
        Some(_) => PointCloud::with_normals(out_points, out_normals)?,
        None => PointCloud::new(out_points)?,
    };
    Ok((out, map))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normals_average_and_validation() {
        let c = PointCloud::with_normals(
            vec![Point3::new(0.1, 0.1, 0.1), Point3::new(0.2, 0.1, 0.1), Point3::new(-0.5, 0.0, 0.0)],
            vec![Vector3::x(), Vector3::y(), Vector3::z()],
        )
        .unwrap();
        let (d, map) = voxel_downsample_with_map(&c, 1.0).unwrap();
        assert_eq!(d.len(), 2);
        // Voxel (-1,0,0) sorts first.
        assert_eq!(map, vec![1, 1, 0]);
        assert_eq!(d.normals().unwrap()[0], Vector3::z());
        let n = d.normals().unwrap()[1];
        assert!((n - Vector3::new(1.0, 1.0, 0.0).normalize()).norm() < 1e-12);
        // Cancelling normals fall back to the first point's.
        let opp =
            PointCloud::with_normals(vec![Point3::origin(); 2], vec![Vector3::x(), -Vector3::x()]).unwrap();
        assert_eq!(voxel_downsample(&opp, 0.1).unwrap().normals().unwrap()[0], Vector3::x());
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(voxel_downsample(&c, bad).is_err());
        }
        let far = PointCloud::new(vec![Point3::new(1e10, 0.0, 0.0)]).unwrap();
        assert!(voxel_downsample(&far, 1e-10).is_err());
        assert!(voxel_downsample(&PointCloud::default(), 0.1).unwrap().is_empty());
        // Spans over 2^21 voxels take the unpacked-key path; same ordering rule.
        let wide = PointCloud::new(vec![
            Point3::new(1e7, 0.0, 0.0),
            Point3::new(0.5, 0.0, 0.0),
            Point3::new(0.2, 0.0, 0.0),
        ])
        .unwrap();
        let (d, map) = voxel_downsample_with_map(&wide, 1.0).unwrap();
        assert_eq!(map, vec![1, 0, 0]);
        assert!((d.points()[0].x - 0.35).abs() < 1e-12 && d.points()[1].x == 1e7);
    }
}
