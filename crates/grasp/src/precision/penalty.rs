//! The collision penalty `E_col` (thesis ch. 5, Fig. 5.3) and the correspondence update of Alg. 7
//! (lines 4 and 7), producing the [`Terms`] of one linearisation; also the final penetration check.
//!
//! Object (and obstacle) points are transformed into every link box and tested for inclusion. The
//! collided points of a box are pushed out through one face: the face with the least total depth
//! over them. For a finger link this is the inner (pad) face when the object intrudes from the inner
//! side and the outer face when it intrudes from the back (the inner/outer cases of Fig. 5.3, whose
//! sign test on the hand normals this generalises to any box); every collided point `o_l` pairs with
//! its projection `p_l` on that face, fixed on the link, and the residual `p_l - o_l` moves the face
//! onto the point. Hand points below the ground plane pair with the plane.

use dexplan_geometry::KdTree;
use dexplan_geometry::robot::PosedSurface;
use nalgebra::{Point3, Unit, Vector3};

use crate::grasp::ContactPatch;
use crate::precision::hand_points::HandPoints;
use crate::precision::terms::{Term, TermKind, Terms};

/// At most this many collided object points per box, and ground points per hand, enter one
/// linearisation (evenly strided): enough rows to push a link out, bounded cost.
pub const MAX_COLLISION_ROWS: usize = 48;

/// A support plane (the ground of Table 5.1: the object rests on it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ground {
    /// A point on the plane.
    pub point: Point3<f64>,
    /// Upward unit normal (the free side).
    pub normal: Unit<Vector3<f64>>,
}

/// The object, obstacles and ground a hand must not penetrate.
#[derive(Debug)]
pub struct CollisionScene {
    /// Object tree (with normals).
    pub object: KdTree,
    /// Obstacles (e.g. the rest of a scene), collision only.
    pub obstacles: Option<KdTree>,
    /// The ground, if any.
    pub ground: Option<Ground>,
}

/// Per-finger contact estimate of one update: pad centre and normal (world); the pad point
/// closest to the object surface (smallest signed distance along its nearest object point's
/// normal) with that object point `c` and the mean normal `n_c` of the pad's nearest object points.
///
/// `E_cls` pulls the closest pad point, not the pad centre, onto `c` (a departure from the thesis's
/// means): a pad that cannot lie flat on the surface (the BarrettHand's coupled distal joint tilts it)
/// would otherwise end with half of its box inside the object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FingerContact {
    /// `p_f`: the pad centre.
    pub p_f: Point3<f64>,
    /// `n_f` (outward from the hand).
    pub n_f: Vector3<f64>,
    /// Hand-surface index of the pad point closest to the object.
    pub closest: usize,
    /// `c`: the object point nearest to it.
    pub c: Point3<f64>,
    /// `n_c` (outward from the object, unit).
    pub n_c: Vector3<f64>,
}

/// Scratch of the collision search.
#[derive(Debug, Default, Clone)]
pub struct PenaltyScratch {
    inside: Vec<(Point3<f64>, Point3<f64>)>,
}

impl CollisionScene {
    /// The fingertip contacts (Alg. 7 line 4): nearest object points of every pad point.
    pub fn contacts(&self, points: &HandPoints, posed: &PosedSurface, out: &mut Vec<FingerContact>) {
        out.clear();
        let normals = self.object.normals();
        for pad in points.pads() {
            let pose = &posed.link_poses[pad.link];
            let mut n = Vector3::zeros();
            let mut best = (f64::INFINITY, pad.points[0], 0);
            for &i in &pad.points {
                let (j, dist) = self.object.nearest(&posed.points[i]);
                let signed = match normals {
                    Some(ns) => {
                        n += ns[j];
                        (posed.points[i] - self.object.points()[j]).dot(&ns[j])
                    }
                    None => dist,
                };
                if signed < best.0 {
                    best = (signed, i, j);
                }
            }
            let p_f = pose * pad.centre_in_link;
            let n_f = pose.rotation * pad.normal_in_link;
            let c = self.object.points()[best.2];
            let n_c =
                n.try_normalize(1e-12).unwrap_or_else(|| (p_f - c).try_normalize(1e-12).unwrap_or(-n_f));
            out.push(FingerContact { p_f, n_f, closest: best.1, c, n_c });
        }
    }

    /// Appends the `E_col` terms of the posed hand to `terms`.
    pub fn collision_terms(
        &self,
        points: &HandPoints,
        posed: &PosedSurface,
        terms: &mut Terms,
        scratch: &mut PenaltyScratch,
    ) {
        let link_boxes = points.surface().boxes();
        for (k, lb) in link_boxes.iter().enumerate() {
            let b = &posed.boxes[k];
            scratch.inside.clear();
            let radius = b.half_extents.norm();
            for tree in std::iter::once(&self.object).chain(self.obstacles.as_ref()) {
                tree.for_each_within(&b.center(), radius, |j| {
                    let o = tree.points()[j];
                    let local = b.pose.inverse_transform_point(&o);
                    if (0..3).all(|a| local[a].abs() <= b.half_extents[a]) {
                        scratch.inside.push((o, local));
                    }
                });
            }
            if scratch.inside.is_empty() {
                continue;
            }
            // The escape face: least total depth over the collided points.
            let mut best = (0, 1.0, f64::INFINITY);
            for axis in 0..3 {
                for sign in [1.0, -1.0] {
                    let depth: f64 =
                        scratch.inside.iter().map(|(_, l)| b.half_extents[axis] - sign * l[axis]).sum();
                    if depth < best.2 {
                        best = (axis, sign, depth);
                    }
                }
            }
            let (axis, sign, _) = best;
            let stride = scratch.inside.len().div_ceil(MAX_COLLISION_ROWS);
            for (o, local) in scratch.inside.iter().step_by(stride) {
                let mut on_face = *local;
                on_face[axis] = sign * b.half_extents[axis];
                let point = lb.in_link.pose * on_face;
                terms.list.push(Term {
                    link: lb.link,
                    point,
                    normal: Vector3::zeros(),
                    kind: TermKind::Object { o: *o },
                });
            }
        }
        if let Some(g) = &self.ground {
            let below = |i: &usize| (posed.points[*i] - g.point).dot(&g.normal) < 0.0;
            let n = (0..posed.points.len()).filter(below).count();
            if n > 0 {
                let stride = n.div_ceil(MAX_COLLISION_ROWS);
                let s = points.surface();
                for i in (0..posed.points.len()).filter(below).step_by(stride) {
                    terms.list.push(Term {
                        link: s.links()[i],
                        point: s.points_in_link()[i],
                        normal: Vector3::zeros(),
                        kind: TermKind::Ground { o_g: g.point, n_g: g.normal.into_inner() },
                    });
                }
            }
        }
    }

    /// The deepest penetration (m): object or obstacle points inside a link box (depth below its
    /// nearest face), hand points or box corners below the ground; 0 when none.
    pub fn penetration(&self, posed: &PosedSurface) -> f64 {
        let mut worst: f64 = 0.0;
        for b in &posed.boxes {
            let radius = b.half_extents.norm();
            for tree in std::iter::once(&self.object).chain(self.obstacles.as_ref()) {
                tree.for_each_within(&b.center(), radius, |j| {
                    worst = worst.max(-b.signed_distance(&tree.points()[j]));
                });
            }
        }
        if let Some(g) = &self.ground {
            let corners = posed.boxes.iter().flat_map(|b| b.corners());
            for p in posed.points.iter().copied().chain(corners) {
                worst = worst.max(-(p - g.point).dot(&g.normal));
            }
        }
        worst
    }

    /// Object points within `distance` of each finger's pad points (sorted indices per finger).
    pub fn contact_patches(
        &self,
        points: &HandPoints,
        posed: &PosedSurface,
        distance: f64,
    ) -> Vec<Vec<usize>> {
        points
            .pads()
            .iter()
            .map(|pad| {
                let mut idx = Vec::new();
                for &i in &pad.points {
                    self.object.for_each_within(&posed.points[i], distance, |j| idx.push(j));
                }
                idx.sort_unstable();
                idx.dedup();
                idx
            })
            .collect()
    }

    /// [`Self::contact_patches`] as the grasp's contact patches: the object points and normals
    /// near each finger's pads.
    pub fn grasp_contacts(
        &self,
        points: &HandPoints,
        posed: &PosedSurface,
        distance: f64,
    ) -> Vec<ContactPatch> {
        let cloud = self.object.points();
        let normals = self.object.normals().unwrap_or_default();
        self.contact_patches(points, posed, distance)
            .iter()
            .enumerate()
            .map(|(f, idx)| ContactPatch {
                finger: f,
                points: idx.iter().map(|&j| cloud[j].coords.into()).collect(),
                normals: idx.iter().map(|&j| normals.get(j).copied().unwrap_or_default().into()).collect(),
            })
            .collect()
    }
}

/// Builds the per-finger terms `Q_com`, `Q_align` and `E_cls` from the contacts (Alg. 7 lines 4, 7).
pub fn finger_terms(
    points: &HandPoints,
    contacts: &[FingerContact],
    p_com: &Point3<f64>,
    approach: &Vector3<f64>,
    terms: &mut Terms,
) {
    let n_perp = polygon_normal(contacts, approach);
    for (pad, fc) in points.pads().iter().zip(contacts) {
        let base = Term {
            link: pad.link,
            point: pad.centre_in_link,
            normal: pad.normal_in_link,
            kind: TermKind::Com { n_perp, p_com: *p_com },
        };
        terms.list.push(base);
        terms.list.push(Term { kind: TermKind::Align { n_c: fc.n_c }, ..base });
        let tip_point = points.surface().points_in_link()[fc.closest];
        terms.list.push(Term { point: tip_point, kind: TermKind::Cls { c: fc.c, n_c: fc.n_c }, ..base });
    }
}

/// `n_perp`: the normal of the plane fitted to the fingertips (least-variance direction); for two
/// fingertips (or a degenerate polygon), the direction normal to their line closest to `approach`.
pub fn polygon_normal(contacts: &[FingerContact], approach: &Vector3<f64>) -> Vector3<f64> {
    let n = contacts.len() as f64;
    let mean = contacts.iter().fold(Vector3::zeros(), |a, c| a + c.p_f.coords) / n;
    let cov = contacts.iter().fold(nalgebra::Matrix3::zeros(), |m, c| {
        let d = c.p_f.coords - mean;
        m + d * d.transpose()
    });
    let eig = cov.symmetric_eigen();
    let mut order = [0, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let (small, mid) = (eig.eigenvalues[order[0]], eig.eigenvalues[order[1]]);
    let normal = if contacts.len() >= 3 && mid > 1e-12 && small < 0.25 * mid {
        eig.eigenvectors.column(order[0]).into_owned()
    } else {
        let line = eig.eigenvectors.column(order[2]).into_owned();
        let v = approach - line * line.dot(approach);
        v.try_normalize(1e-9)
            .unwrap_or_else(|| line.cross(&Vector3::x()).try_normalize(1e-9).unwrap_or_else(Vector3::y))
    };
    // Orient along the approach, for a stable sign.
    if normal.dot(approach) < 0.0 { -normal } else { normal }
}
