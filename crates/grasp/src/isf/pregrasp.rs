//! Surface-guided initial orientations for the guided sampling (thesis ch. 2,
//! Alg. 3 line 4; an extension of the thesis, which draws a uniformly random
//! orientation).
//!
//! A uniformly random orientation at a k-means centre points the jaws' opening
//! axis in a random direction, so most samples start with one jaw buried in
//! the object or with nothing between the jaws, and ISF (a local method) ends
//! in collision or touching with one finger only. Here each centre gets a set
//! of *antipodal axes*: directions `a` (the local PCA normal and 8 tangent
//! directions over a half circle) along which the object, within a thin tube
//! around the line `c + t a`, has an outward-facing surface on both sides of
//! the centre (normal `. a > 0.5` at `t > 0`, `< -0.5` at `t < 0`) whose
//! outermost points lie no farther apart than the widest jaw opening. The
//! pre-grasp centre is their midpoint. A sample then aligns the hand's opening
//! axis with one of these axes (random sign) and draws the roll about it,
//! keeping the best of a few rolls by the collision count of the start pose.
//! Centres without an antipodal axis fall back to the uniform orientation.
//! Scanned (partial) clouds benefit most: their k-means centres face the
//! camera, where the local normal axis has no visible opposite side but a
//! tangent chord does.

use dexplan_geometry::KdTree;
use nalgebra::{Matrix3, Point3, SymmetricEigen, Unit, Vector3};

/// Half-width of the tube around a candidate axis (m).
pub const TUBE_RADIUS: f64 = 0.003;
/// Neighbours of the centre used for the local PCA normal.
const PCA_NEIGHBOURS: usize = 24;
/// Tangent directions tried (over a half circle).
const TANGENTS: usize = 8;
/// Minimum `|normal . axis|` of a jaw-side surface point.
const FACING: f64 = 0.5;

/// One antipodal axis at a k-means centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreGrasp {
    /// Midpoint of the two outermost facing surfaces along the axis (world).
    pub centre: Point3<f64>,
    /// The opening axis (world, unit).
    pub axis: Unit<Vector3<f64>>,
    /// Distance between the two outermost facing surfaces (m).
    pub width: f64,
}

/// The antipodal axes at `centre` whose width lies in `[min_width, max_width]`,
/// best first (narrowest first, so the jaws have the most room). Empty when the
/// tree has no normals or the neighbourhood is degenerate.
pub fn antipodal_axes(tree: &KdTree, centre: &Point3<f64>, min_width: f64, max_width: f64) -> Vec<PreGrasp> {
    let Some(normals) = tree.normals() else { return Vec::new() };
    let Some(n) = local_normal(tree, centre) else { return Vec::new() };
    let (t1, t2) = tangent_basis(&n);
    let mut axes = vec![n];
    for k in 0..TANGENTS {
        let phi = std::f64::consts::PI * k as f64 / TANGENTS as f64;
        axes.push(Unit::new_normalize(t1 * phi.cos() + t2 * phi.sin()));
    }
    let mut near = Vec::new();
    // Only extremes are taken over these points: their order does not matter, no sort needed.
    tree.for_each_within(centre, max_width + TUBE_RADIUS, |i| near.push(i));
    let mut out = Vec::new();
    for a in axes {
        let (mut hi, mut lo) = (f64::NEG_INFINITY, f64::INFINITY);
        for &i in &near {
            let d = tree.points()[i] - centre;
            let t = d.dot(&a);
            if (d - a.into_inner() * t).norm_squared() > TUBE_RADIUS * TUBE_RADIUS {
                continue;
            }
            let f = normals[i].dot(&a);
            if t > 0.0 && f > FACING {
                hi = hi.max(t);
            } else if t < 0.0 && f < -FACING {
                lo = lo.min(t);
            }
        }
        let width = hi - lo;
        if width.is_finite() && width >= min_width && width <= max_width {
            out.push(PreGrasp { centre: centre + a.into_inner() * (0.5 * (hi + lo)), axis: a, width });
        }
    }
    out.sort_by(|x, y| x.width.total_cmp(&y.width));
    out
}

/// The PCA normal (least-variance direction) of the points nearest `centre`.
fn local_normal(tree: &KdTree, centre: &Point3<f64>) -> Option<Unit<Vector3<f64>>> {
    let mut nn = Vec::new();
    tree.k_nearest(centre, PCA_NEIGHBOURS.min(tree.len()), &mut nn);
    if nn.len() < 3 {
        return None;
    }
    let pts = tree.points();
    let mean = nn.iter().fold(Vector3::zeros(), |s, &(i, _)| s + pts[i].coords) / nn.len() as f64;
    let mut cov = Matrix3::zeros();
    for &(i, _) in &nn {
        let d = pts[i].coords - mean;
        cov += d * d.transpose();
    }
    let eig = SymmetricEigen::new(cov);
    let k = eig.eigenvalues.imin();
    let v: Vector3<f64> = eig.eigenvectors.column(k).into_owned();
    Unit::try_new(v, 1e-12)
}

/// Two unit vectors completing `n` to an orthonormal basis.
fn tangent_basis(n: &Unit<Vector3<f64>>) -> (Vector3<f64>, Vector3<f64>) {
    let helper = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let t1 = n.cross(&helper).normalize();
    let t2 = n.cross(&t1);
    (t1, t2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use dexplan_geometry::PointCloud;

    /// A cylinder of radius `r` about z (outward normals), `n` rings of 36 points.
    fn cylinder(r: f64) -> KdTree {
        let (mut p, mut nr) = (Vec::new(), Vec::new());
        for k in 0..20 {
            for j in 0..72 {
                let a = std::f64::consts::TAU * j as f64 / 72.0;
                p.push(Point3::new(r * a.cos(), r * a.sin(), -0.02 + 0.002 * k as f64));
                nr.push(Vector3::new(a.cos(), a.sin(), 0.0));
            }
        }
        KdTree::from_cloud(&PointCloud::with_normals(p, nr).unwrap()).unwrap()
    }

    #[test]
    fn a_cylinder_side_gives_its_diameter_centred_on_the_axis() {
        let tree = cylinder(0.01);
        // A centre slightly inside the surface at +x, like a k-means centre of a patch.
        let c = Point3::new(0.007, 0.0, 0.0);
        let axes = antipodal_axes(&tree, &c, 0.01, 0.03);
        assert!(!axes.is_empty());
        let best = axes[0];
        // The radial axis (the PCA normal) spans the diameter; its midpoint is on the axis.
        let radial = axes.iter().find(|g| g.axis.x.abs() > 0.99).expect("radial axis");
        assert!((radial.width - 0.02).abs() < 1e-3, "width {}", radial.width);
        assert!(radial.centre.coords.xy().norm() < 1e-3, "centre {}", radial.centre);
        // No axis along the cylinder's length (no facing caps), widths within range.
        assert!(axes.iter().all(|g| g.axis.z.abs() < 0.9 && g.width <= 0.03 && g.width >= 0.01));
        assert!(best.width <= radial.width);
    }

    #[test]
    fn too_wide_or_too_narrow_objects_give_no_axis() {
        let tree = cylinder(0.03);
        assert!(antipodal_axes(&tree, &Point3::new(0.027, 0.0, 0.0), 0.01, 0.03).is_empty());
        let thin = cylinder(0.002);
        assert!(antipodal_axes(&thin, &Point3::new(0.001, 0.0, 0.0), 0.01, 0.03).is_empty());
    }

    #[test]
    fn a_cloud_without_normals_gives_no_axis() {
        let p = vec![Point3::origin(), Point3::new(0.01, 0.0, 0.0), Point3::new(0.0, 0.01, 0.0)];
        let tree = KdTree::new(&p).unwrap();
        assert!(antipodal_axes(&tree, &Point3::origin(), 0.0, 1.0).is_empty());
    }
}
