//! `HandSurface`: the hand surface discretised into points with outward
//! normals and covered by one oriented box per link (thesis ch. 5 used 1798
//! points with 216 per fingertip; ch. 6 used `N_p = 450` points and `N_b = 7`
//! boxes, sampling only the front surface).
//!
//! Points are sampled area-uniformly on each link's collision geometry (its
//! visual geometry when it has no collision element); the count given is
//! split over geometry elements in proportion to their area (largest
//! remainder, so the total is exact). With `contact_only`, only points on the
//! desired contact surfaces are kept (sampling continues until the count is
//! reached). Points are stored in their link frames;
//! [`HandSurface::transform_into`] poses them for a [`HandConfig`] without allocating.

use nalgebra::{Isometry3, Point3, Vector3};

use super::geometry::Shape;
use super::hand::{HandConfig, HandModel, Region};
use crate::error::{GeometryError, Result};
use crate::obb::OrientedBox;
use crate::random::rng_for_item;

/// How many points to sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SampleCount {
    /// This many points in total.
    Total(usize),
    /// This many points per square metre of surface.
    PerSquareMetre(f64),
}

/// Options of [`HandSurface::sample`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceOptions {
    /// Number or density of points (default `Total(450)`, `N_p` of ch. 6).
    pub count: SampleCount,
    /// Random seed.
    pub seed: u64,
    /// Keep only points on the desired contact surfaces (ch. 6: "only the front surface").
    pub contact_only: bool,
    /// Exactly this many points on every fingertip link (ch. 5: 216), the rest
    /// of the count spread over the other links by area (the total grows if
    /// the fingertips alone need more); `None`: all by area.
    pub per_fingertip: Option<usize>,
}

impl Default for SurfaceOptions {
    fn default() -> Self {
        Self { count: SampleCount::Total(450), seed: 0, contact_only: false, per_fingertip: None }
    }
}

/// The bounding box of one link, in that link's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkBox {
    /// Link index.
    pub link: usize,
    /// The box, `link_from_box` pose.
    pub in_link: OrientedBox,
}

/// Sampled hand surface in link frames.
#[derive(Debug, Clone, PartialEq)]
pub struct HandSurface {
    links: Vec<usize>,
    points: Vec<Point3<f64>>,
    normals: Vec<Vector3<f64>>,
    regions: Vec<Region>,
    weights: Vec<f64>,
    contact: Vec<bool>,
    fingers: Vec<Option<usize>>,
    boxes: Vec<LinkBox>,
}

/// A hand surface posed in the world: buffers reused by [`HandSurface::transform_into`].
#[derive(Debug, Clone, PartialEq)]
pub struct PosedSurface {
    /// `world_from_link` of every link.
    pub link_poses: Vec<Isometry3<f64>>,
    /// Points (world frame).
    pub points: Vec<Point3<f64>>,
    /// Outward unit normals (world frame).
    pub normals: Vec<Vector3<f64>>,
    /// One box per covered link (world frame), in [`HandSurface::boxes`] order.
    pub boxes: Vec<OrientedBox>,
}

fn link_geometry(hand: &HandModel, l: usize) -> &[super::LinkGeometry] {
    let link = &hand.robot().links()[l];
    if link.collisions.is_empty() { &link.visuals } else { &link.collisions }
}

impl HandSurface {
    /// Samples the surface of `hand`. Fails when the hand has no geometry, or
    /// (with `contact_only`) no contact surface with area.
    pub fn sample(hand: &HandModel, options: &SurfaceOptions) -> Result<Self> {
        let robot = hand.robot();
        // (link, element index, area) of every geometry element considered.
        let mut elements = Vec::new();
        for l in 0..robot.num_links() {
            for (g, geom) in link_geometry(hand, l).iter().enumerate() {
                let on_contact =
                    hand.contact_surfaces().iter().any(|c| c.link == l && c.geometry.is_none_or(|x| x == g));
                if !options.contact_only || on_contact {
                    elements.push((l, g, geom.shape.area()));
                }
            }
        }
        // With contact_only, weight areas by the accepted fraction (pilot sample).
        let accept = |l: usize, g: usize, n: &Vector3<f64>| {
            hand.contact_surfaces().iter().any(|c| c.contains(l, g, n))
        };
        let mut eff_area = Vec::with_capacity(elements.len());
        for (i, &(l, g, a)) in elements.iter().enumerate() {
            let frac = if options.contact_only {
                let geom = &link_geometry(hand, l)[g];
                let to_link = geom.link_from_geometry.rotation;
                if let Shape::Box { half_extents: h } = geom.shape {
                    // Exact: the faces whose normal is in the cone.
                    let mut acc = 0.0;
                    for k in 0..3 {
                        let face = 4.0 * h[(k + 1) % 3] * h[(k + 2) % 3];
                        for sign in [-1.0, 1.0] {
                            let mut n = Vector3::zeros();
                            n[k] = sign;
                            if accept(l, g, &(to_link * n)) {
                                acc += face;
                            }
                        }
                    }
                    acc / a
                } else {
                    // Estimated from a pilot sample.
                    const PILOT: usize = 4000;
                    let (mut p, mut n) = (Vec::new(), Vec::new());
                    geom.shape.sample(
                        PILOT,
                        &mut rng_for_item(options.seed ^ 0x5eed, i as u64),
                        &mut p,
                        &mut n,
                    )?;
                    n.iter().filter(|n| accept(l, g, &(to_link * **n))).count() as f64 / PILOT as f64
                }
            } else {
                1.0
            };
            eff_area.push(a * frac);
        }
        let total_area: f64 = eff_area.iter().sum();
        if total_area.is_nan() || total_area <= 0.0 {
            return Err(GeometryError::invalid(format!(
                "hand '{}': no {} surface to sample",
                hand.name(),
                if options.contact_only { "contact" } else { "link" }
            )));
        }
        let total = match options.count {
            SampleCount::Total(n) => n,
            SampleCount::PerSquareMetre(d) if d.is_finite() && d >= 0.0 => (d * total_area).round() as usize,
            SampleCount::PerSquareMetre(d) => {
                return Err(GeometryError::invalid(format!(
                    "surface density must be finite and >= 0, got {d}"
                )));
            }
        };
        let counts = match options.per_fingertip {
            None => largest_remainder(&eff_area, total),
            Some(k) => {
                let tips = hand.fingertip_links();
                let mut counts = vec![0; elements.len()];
                let mut used = 0;
                for &t in &tips {
                    let idx: Vec<usize> = (0..elements.len()).filter(|&i| elements[i].0 == t).collect();
                    let w: Vec<f64> = idx.iter().map(|&i| eff_area[i]).collect();
                    for (&i, c) in idx.iter().zip(largest_remainder(&w, k)) {
                        counts[i] = c;
                        used += c;
                    }
                }
                let rest: Vec<usize> =
                    (0..elements.len()).filter(|&i| !tips.contains(&elements[i].0)).collect();
                let w: Vec<f64> = rest.iter().map(|&i| eff_area[i]).collect();
                for (&i, c) in rest.iter().zip(largest_remainder(&w, total.saturating_sub(used))) {
                    counts[i] = c;
                }
                counts
            }
        };
        let mut s = HandSurface {
            links: Vec::with_capacity(total),
            points: Vec::with_capacity(total),
            normals: Vec::with_capacity(total),
            regions: Vec::with_capacity(total),
            weights: Vec::with_capacity(total),
            contact: Vec::with_capacity(total),
            fingers: Vec::with_capacity(total),
            boxes: Vec::new(),
        };
        let (mut p, mut n) = (Vec::new(), Vec::new());
        for (i, (&(l, g, _), &want)) in elements.iter().zip(&counts).enumerate() {
            let geom = &link_geometry(hand, l)[g];
            let mut rng = rng_for_item(options.seed, i as u64);
            let mut got = 0;
            let mut rounds = 0;
            while got < want && rounds < 64 {
                rounds += 1;
                p.clear();
                n.clear();
                let batch = if options.contact_only { 2 * (want - got) + 16 } else { want - got };
                geom.shape.sample(batch, &mut rng, &mut p, &mut n)?;
                for (pt, nm) in p.iter().zip(&n) {
                    if got == want {
                        break;
                    }
                    let pl = geom.link_from_geometry * pt;
                    let nl = geom.link_from_geometry.rotation * nm;
                    let is_contact = accept(l, g, &nl);
                    if options.contact_only && !is_contact {
                        continue;
                    }
                    s.links.push(l);
                    s.points.push(pl);
                    s.normals.push(nl);
                    s.regions.push(hand.regions()[l]);
                    s.weights.push(1.0);
                    s.contact.push(is_contact);
                    s.fingers.push(hand.finger_of_link(l));
                    got += 1;
                }
            }
        }
        for l in 0..robot.num_links() {
            if let Some(b) = link_box(link_geometry(hand, l))? {
                s.boxes.push(LinkBox { link: l, in_link: b });
            }
        }
        Ok(s)
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Link of every point.
    pub fn links(&self) -> &[usize] {
        &self.links
    }

    /// Points in their link frames.
    pub fn points_in_link(&self) -> &[Point3<f64>] {
        &self.points
    }

    /// Outward unit normals in their link frames.
    pub fn normals_in_link(&self) -> &[Vector3<f64>] {
        &self.normals
    }

    /// Region of every point.
    pub fn regions(&self) -> &[Region] {
        &self.regions
    }

    /// Weight of every point (1.0 unless set).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Sets the weight of every point (e.g. thesis ch. 6 weight shaping). Fails
    /// on a length mismatch or negative / non-finite weights.
    pub fn set_weights(&mut self, weights: Vec<f64>) -> Result<()> {
        if weights.len() != self.len() || weights.iter().any(|w| !(w.is_finite() && *w >= 0.0)) {
            return Err(GeometryError::invalid(format!(
                "hand surface weights: need {} finite non-negative values, got {}",
                self.len(),
                weights.len()
            )));
        }
        self.weights = weights;
        Ok(())
    }

    /// Whether every point lies on a desired contact surface.
    pub fn contact_flags(&self) -> &[bool] {
        &self.contact
    }

    /// Finger of every point (`None` on the palm or other links).
    pub fn fingers(&self) -> &[Option<usize>] {
        &self.fingers
    }

    /// One box per link with geometry, in link frames.
    pub fn boxes(&self) -> &[LinkBox] {
        &self.boxes
    }

    /// Buffers sized for this surface, to pass to [`Self::transform_into`].
    pub fn posed_buffers(&self, hand: &HandModel) -> PosedSurface {
        PosedSurface {
            link_poses: vec![Isometry3::identity(); hand.robot().num_links()],
            points: vec![Point3::origin(); self.len()],
            normals: vec![Vector3::zeros(); self.len()],
            boxes: self.boxes.iter().map(|b| b.in_link).collect(),
        }
    }

    /// Poses the surface for `config` into `out` (from [`Self::posed_buffers`]).
    /// Does not allocate.
    pub fn transform_into(
        &self,
        hand: &HandModel,
        config: &HandConfig,
        out: &mut PosedSurface,
    ) -> Result<()> {
        if out.points.len() != self.len()
            || out.normals.len() != self.len()
            || out.boxes.len() != self.boxes.len()
        {
            return Err(GeometryError::invalid("posed surface buffers do not match this hand surface"));
        }
        hand.link_poses(config, &mut out.link_poses)?;
        for i in 0..self.len() {
            let pose = &out.link_poses[self.links[i]];
            out.points[i] = pose * self.points[i];
            out.normals[i] = pose.rotation * self.normals[i];
        }
        for (dst, b) in out.boxes.iter_mut().zip(&self.boxes) {
            *dst = b.in_link.transformed(&out.link_poses[b.link]);
        }
        Ok(())
    }
}

/// Splits `total` over items in proportion to `weights` (exact total).
fn largest_remainder(weights: &[f64], total: usize) -> Vec<usize> {
    let sum: f64 = weights.iter().sum();
    if sum.is_nan() || sum <= 0.0 {
        return vec![0; weights.len()];
    }
    let raw: Vec<f64> = weights.iter().map(|w| w / sum * total as f64).collect();
    let mut counts: Vec<usize> = raw.iter().map(|r| r.floor() as usize).collect();
    let assigned: usize = counts.iter().sum();
    let mut order: Vec<usize> = (0..weights.len()).collect();
    order.sort_by(|&a, &b| (raw[b] - raw[b].floor()).total_cmp(&(raw[a] - raw[a].floor())).then(a.cmp(&b)));
    for &i in order.iter().take(total.saturating_sub(assigned)) {
        counts[i] += 1;
    }
    counts
}

/// The box of a link: exact for a single primitive, else a PCA fit of the
/// hull points of all its elements.
fn link_box(geoms: &[super::LinkGeometry]) -> Result<Option<OrientedBox>> {
    match geoms {
        [] => Ok(None),
        [g] if !matches!(g.shape, Shape::Mesh { .. }) => {
            let pts = g.shape.hull_points();
            let local = OrientedBox::from_points_in_frame(&nalgebra::UnitQuaternion::identity(), &pts)?;
            Ok(Some(local.transformed(&g.link_from_geometry)))
        }
        _ => {
            let pts: Vec<Point3<f64>> = geoms
                .iter()
                .flat_map(|g| g.shape.hull_points().into_iter().map(move |p| g.link_from_geometry * p))
                .collect();
            Ok(Some(OrientedBox::from_points(&pts)?))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::largest_remainder;

    #[test]
    fn largest_remainder_is_exact_and_proportional() {
        let c = largest_remainder(&[1.0, 1.0, 2.0], 10);
        assert_eq!(c.iter().sum::<usize>(), 10);
        assert_eq!(c[2], 5);
        assert_eq!(largest_remainder(&[3.0], 7), vec![7]);
        assert_eq!(largest_remainder(&[0.0, 0.0], 7), vec![0, 0]);
    }
}
