//! Region features of the learned explorer (thesis ch. 3): what the scorer sees of one
//! region proposal.
//!
//! The thesis feeds rendered depth images to an R-CNN. Here each region (a k-means centre
//! of the object cloud, see [`super`]) gets a small **depth patch**: an orthographic height
//! map of everything near it (object and scene points, e.g. bin walls), rendered by a
//! virtual camera looking down the world `-z` axis (gravity; the project's z is up), a
//! `G x G` grid centred on the region, the highest point per cell relative to the centre.
//! Rendering the patch from the cloud instead of the sensor's image makes the explorer
//! independent of where the camera stood and usable on any cloud. Seven geometric features
//! follow: the antipodal axes ISF would start from ([`crate::isf::pregrasp`]), their
//! narrowest width, the local normal's z, the point density, the height above the lowest
//! scene point and the clearance around the region. Every length is divided by the hand's
//! widest jaw opening, and the patch spans three openings, so the features follow the hand,
//! not one benchmark object.

use dexplan_geometry::KdTree;
use nalgebra::Point3;

/// Number of geometric features after the patch.
pub const GEOMETRIC_FEATURES: usize = 7;
/// Patch heights are clamped to this many jaw openings (below the centre: also empty cells).
const HEIGHT_CLAMP: f64 = 4.0;
/// Half the patch side, in jaw openings.
const PATCH_HALF_OPENINGS: f64 = 1.5;

/// Number of scorer inputs for a `cells x cells` patch.
pub fn feature_count(cells: usize) -> usize {
    cells * cells + GEOMETRIC_FEATURES
}

/// What the features of one region need besides the clouds.
#[derive(Debug, Clone, Copy)]
pub struct RegionContext {
    /// The hand's jaw widths at its DOF limits, narrow first (m).
    pub widths: [f64; 2],
    /// Patch cells per side (`G`).
    pub cells: usize,
    /// Lowest z of the object and scene points (the bin floor or table; m).
    pub floor: f64,
}

/// Appends the features of the region at `centre` to `out` ([`feature_count`] values).
/// `axes` are the antipodal-axis widths ISF found at the centre (any order).
pub fn region_features(
    object: &KdTree,
    scene: Option<&KdTree>,
    centre: &Point3<f64>,
    axes: &[f64],
    ctx: &RegionContext,
    out: &mut Vec<f64>,
) {
    let scale = ctx.widths[1].max(1e-6);
    let half = PATCH_HALF_OPENINGS * scale;
    let g = ctx.cells.max(1);
    let cell = 2.0 * half / g as f64;
    let start = out.len();
    out.resize(start + g * g, f64::NEG_INFINITY);
    // Clearance: the highest point in the ring between one and 1.5 openings from the centre.
    let (mut ring_top, mut near, mut nz, mut nz_count) = (f64::NEG_INFINITY, 0usize, 0.0, 0usize);
    let mut visit = |tree: &KdTree, is_object: bool| {
        let normals = tree.normals();
        tree.for_each_within(centre, half * std::f64::consts::SQRT_2, |i| {
            let p = tree.points()[i];
            let d = p - centre;
            let (cx, cy) = ((d.x + half) / cell, (d.y + half) / cell);
            if cx >= 0.0 && cy >= 0.0 && (cx as usize) < g && (cy as usize) < g {
                let slot = &mut out[start + cy as usize * g + cx as usize];
                *slot = slot.max(d.z / scale);
            }
            let r = d.norm();
            if r > scale && r <= half {
                ring_top = ring_top.max(d.z / scale);
            }
            if is_object && r <= scale {
                near += 1;
                if let Some(n) = normals {
                    nz += n[i].z;
                    nz_count += 1;
                }
            }
        });
    };
    visit(object, true);
    if let Some(s) = scene {
        visit(s, false);
    }
    let mut above = 0usize;
    for v in &mut out[start..] {
        *v = v.clamp(-HEIGHT_CLAMP, HEIGHT_CLAMP);
        if *v > 0.5 {
            above += 1;
        }
    }
    let narrowest = axes.iter().copied().fold(f64::INFINITY, f64::min);
    out.extend_from_slice(&[
        axes.len() as f64,
        if narrowest.is_finite() { narrowest / scale } else { 1.5 },
        if nz_count > 0 { nz / nz_count as f64 } else { 0.0 },
        (1.0 + near as f64).ln(),
        ((centre.z - ctx.floor) / scale).clamp(0.0, 4.0 * HEIGHT_CLAMP),
        if ring_top.is_finite() { ring_top.clamp(-HEIGHT_CLAMP, HEIGHT_CLAMP) } else { -HEIGHT_CLAMP },
        above as f64 / (g * g) as f64,
    ]);
}

#[cfg(test)]
mod tests {
    use super::*;
    use dexplan_geometry::PointCloud;
    use nalgebra::Vector3;

    /// A flat square of points at height `z`, upward normals.
    fn plate(z: f64, half: f64, n: usize) -> KdTree {
        let mut pts = Vec::new();
        for i in 0..n {
            for j in 0..n {
                let t = |k: usize| -half + 2.0 * half * k as f64 / (n - 1) as f64;
                pts.push(Point3::new(t(i), t(j), z));
            }
        }
        let normals = vec![Vector3::z(); pts.len()];
        KdTree::from_cloud(&PointCloud::with_normals(pts, normals).unwrap()).unwrap()
    }

    #[test]
    fn a_flat_plate_gives_a_flat_patch_and_a_step_shows_up_in_its_cells() {
        let ctx = RegionContext { widths: [0.01, 0.03], cells: 4, floor: 0.0 };
        let top = plate(0.05, 0.1, 41);
        let mut f = Vec::new();
        region_features(&top, None, &Point3::new(0.0, 0.0, 0.05), &[], &ctx, &mut f);
        assert_eq!(f.len(), feature_count(4));
        assert!(f[..16].iter().all(|v| v.abs() < 1e-12), "{f:?}");
        // Upward normals, height 5 cm = 5/3 openings, nothing above.
        assert!((f[16 + 2] - 1.0).abs() < 1e-12);
        assert!((f[16 + 4] - 0.05 / 0.03).abs() < 1e-9);
        assert_eq!(f[16 + 6], 0.0);
        // A wall 2.7 cm high at x = 4 cm fills the patch's +x column (cells index x fastest).
        let wall: Vec<Point3<f64>> = (0..40)
            .flat_map(|j| {
                (0..10).map(move |k| Point3::new(0.04, -0.1 + 0.005 * j as f64, 0.05 + 0.003 * k as f64))
            })
            .collect();
        let wall = KdTree::new(&wall).unwrap();
        let mut g = Vec::new();
        region_features(&top, Some(&wall), &Point3::new(0.0, 0.0, 0.05), &[0.02], &ctx, &mut g);
        for row in 0..4 {
            assert!((g[row * 4 + 3] - 0.027 / 0.03).abs() < 1e-9, "{g:?}");
            assert!(g[row * 4].abs() < 1e-12);
        }
        assert_eq!(g[16], 1.0);
        assert!((g[17] - 0.02 / 0.03).abs() < 1e-12);
        assert!(g[16 + 6] > 0.2);
    }
}
