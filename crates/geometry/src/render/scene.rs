//! `Scene`: what to draw — point layers (a shaded object cloud, coloured
//! overlay point sets such as a posed hand surface or contact points) and
//! 3-D line segments and arrows (approach directions) — and its z-buffered
//! rasterisation through a [`View`].

use nalgebra::{Point3, Vector3};

use super::image::RgbImage;
use super::view::{DEFAULT_DIRECTION, View};
use crate::cloud::PointCloud;
use crate::error::{GeometryError, Result};

/// Points closer to the camera plane than this (m) are not drawn; segments are clipped there.
const NEAR: f64 = 1e-4;

/// How the points of a layer are shaded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shading {
    /// The layer colour as is.
    Flat,
    /// Headlight Lambert shading by the normals: `0.3 + 0.7 |n . view|`.
    Normals,
    /// Nearer points brighter: from 100% (nearest) to 50% (farthest point of the layer).
    Depth,
}

/// A set of points drawn as discs of one colour.
#[derive(Debug, Clone, PartialEq)]
pub struct PointLayer {
    /// World-frame points.
    pub points: Vec<Point3<f64>>,
    /// Unit normals (needed by [`Shading::Normals`]; same length as `points`).
    pub normals: Option<Vec<Vector3<f64>>>,
    /// Base colour.
    pub color: [u8; 3],
    /// Disc radius in pixels.
    pub radius_px: f64,
    /// Shading rule.
    pub shading: Shading,
    /// Draw over everything else, ignoring depth (e.g. contact points).
    pub on_top: bool,
}

/// A 3-D segment, optionally with an arrow head at `b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Start (world frame).
    pub a: Point3<f64>,
    /// End (world frame).
    pub b: Point3<f64>,
    /// Colour.
    pub color: [u8; 3],
    /// Line width in pixels.
    pub width_px: f64,
    /// Draw an arrow head at `b`.
    pub arrow_head: bool,
    /// Draw over everything else, ignoring depth.
    pub on_top: bool,
}

/// Everything drawn in one panel, in drawing order (layers, then segments).
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Background colour.
    pub background: [u8; 3],
    /// Point layers.
    pub layers: Vec<PointLayer>,
    /// Segments and arrows.
    pub segments: Vec<Segment>,
}

impl Default for Scene {
    fn default() -> Self {
        Self::new()
    }
}

impl Scene {
    /// An empty scene on a white background.
    pub fn new() -> Self {
        Self { background: [255, 255, 255], layers: Vec::new(), segments: Vec::new() }
    }

    /// Adds a cloud, shaded by its normals if it has them, else by depth.
    pub fn with_cloud(mut self, cloud: &PointCloud, color: [u8; 3], radius_px: f64) -> Self {
        let normals = cloud.normals().map(<[_]>::to_vec);
        let shading = if normals.is_some() { Shading::Normals } else { Shading::Depth };
        self.layers.push(PointLayer {
            points: cloud.points().to_vec(),
            normals,
            color,
            radius_px,
            shading,
            on_top: false,
        });
        self
    }

    /// Adds flat-coloured, z-buffered points (e.g. a posed hand surface).
    pub fn with_points(mut self, points: &[Point3<f64>], color: [u8; 3], radius_px: f64) -> Self {
        self.layers.push(PointLayer {
            points: points.to_vec(),
            normals: None,
            color,
            radius_px,
            shading: Shading::Flat,
            on_top: false,
        });
        self
    }

    /// Adds flat-coloured points drawn over everything (e.g. contact points).
    pub fn with_points_on_top(self, points: &[Point3<f64>], color: [u8; 3], radius_px: f64) -> Self {
        let mut s = self.with_points(points, color, radius_px);
        if let Some(l) = s.layers.last_mut() {
            l.on_top = true;
        }
        s
    }

    /// Adds a z-buffered segment.
    pub fn with_segment(mut self, a: Point3<f64>, b: Point3<f64>, color: [u8; 3], width_px: f64) -> Self {
        self.segments.push(Segment { a, b, color, width_px, arrow_head: false, on_top: false });
        self
    }

    /// Adds an arrow from `tail` to `tip`, drawn over everything.
    pub fn with_arrow(mut self, tail: Point3<f64>, tip: Point3<f64>, color: [u8; 3], width_px: f64) -> Self {
        self.segments.push(Segment { a: tail, b: tip, color, width_px, arrow_head: true, on_top: true });
        self
    }

    /// Every point of the scene (layer points and segment ends), e.g. for framing.
    pub fn all_points(&self) -> impl Iterator<Item = &Point3<f64>> {
        self.layers
            .iter()
            .flat_map(|l| l.points.iter())
            .chain(self.segments.iter().flat_map(|s| [&s.a, &s.b]))
    }

    /// Renders through a view automatically framed on all points, looking from
    /// `direction` (see [`View::framing`]; `None` = [`DEFAULT_DIRECTION`]).
    pub fn render_framed(
        &self,
        width: u32,
        height: u32,
        direction: Option<&Vector3<f64>>,
    ) -> Result<RgbImage> {
        self.validate()?;
        let points: Vec<Point3<f64>> = self.all_points().copied().collect();
        let view = View::framing(&points, width, height, direction.unwrap_or(&DEFAULT_DIRECTION))?;
        self.render(&view)
    }

    /// Renders through `view`.
    ///
    /// Fails when there is nothing to draw, or a point, normal, radius or width
    /// is not finite, or normals do not match their points.
    ///
    /// ```
    /// use dexplan_geometry::render::{Scene, View};
    /// use dexplan_geometry::camera::{Intrinsics, look_at};
    /// use nalgebra::{Point3, Vector3};
    /// let view = View::new(
    ///     Intrinsics::from_hfov(64, 64, 1.0).unwrap(),
    ///     look_at(Point3::new(0.0, 0.0, 1.0), Point3::origin(), Vector3::y()).unwrap(),
    /// ).unwrap();
    /// let img = Scene::new().with_points(&[Point3::origin()], [255, 0, 0], 3.0).render(&view).unwrap();
    /// assert_eq!(img.pixel(32, 32), Some([255, 0, 0]));
    /// assert!(Scene::new().render(&view).is_err());
    /// ```
    pub fn render(&self, view: &View) -> Result<RgbImage> {
        self.validate()?;
        let k = &view.intrinsics;
        let mut img = RgbImage::new(k.width, k.height, self.background)?;
        for layer in self.layers.iter().filter(|l| !l.on_top) {
            draw_layer(&mut img, view, layer);
        }
        for s in self.segments.iter().filter(|s| !s.on_top) {
            draw_segment(&mut img, view, s);
        }
        for layer in self.layers.iter().filter(|l| l.on_top) {
            draw_layer(&mut img, view, layer);
        }
        for s in self.segments.iter().filter(|s| s.on_top) {
            draw_segment(&mut img, view, s);
        }
        Ok(img)
    }

    fn validate(&self) -> Result<()> {
        let finite = |p: &Point3<f64>| p.coords.iter().all(|c| c.is_finite());
        if self.all_points().next().is_none() {
            return Err(GeometryError::invalid("nothing to render: the scene has no points and no segments"));
        }
        for (i, l) in self.layers.iter().enumerate() {
            if let Some(j) = l.points.iter().position(|p| !finite(p)) {
                return Err(GeometryError::invalid(format!("render: layer {i}, point {j} is not finite")));
            }
            if !(l.radius_px.is_finite() && l.radius_px >= 0.0) {
                return Err(GeometryError::invalid(format!(
                    "render: layer {i} has point radius {} px (must be finite and >= 0)",
                    l.radius_px
                )));
            }
            match &l.normals {
                Some(n) if n.len() != l.points.len() => {
                    return Err(GeometryError::invalid(format!(
                        "render: layer {i} has {} normals for {} points",
                        n.len(),
                        l.points.len()
                    )));
                }
                Some(n) if n.iter().any(|v| !v.iter().all(|c| c.is_finite())) => {
                    return Err(GeometryError::invalid(format!("render: layer {i} has a non-finite normal")));
                }
                None if l.shading == Shading::Normals => {
                    return Err(GeometryError::invalid(format!(
                        "render: layer {i} is shaded by normals but has none"
                    )));
                }
                _ => {}
            }
        }
        for (i, s) in self.segments.iter().enumerate() {
            if !(finite(&s.a) && finite(&s.b) && s.width_px.is_finite() && s.width_px >= 0.0) {
                return Err(GeometryError::invalid(format!(
                    "render: segment {i} has a non-finite end or a bad width"
                )));
            }
        }
        Ok(())
    }
}

fn scale(color: [u8; 3], f: f64) -> [u8; 3] {
    color.map(|c| (f64::from(c) * f.clamp(0.0, 1.0)).round() as u8)
}

fn draw_layer(img: &mut RgbImage, view: &View, layer: &PointLayer) {
    let (mut z_lo, mut z_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    if layer.shading == Shading::Depth {
        for p in &layer.points {
            let z = view.to_camera(p).z;
            if z > NEAR {
                z_lo = z_lo.min(z);
                z_hi = z_hi.max(z);
            }
        }
    }
    for (i, p) in layer.points.iter().enumerate() {
        let Some((u, v, z)) = view.project(p).filter(|q| q.2 > NEAR) else { continue };
        let f = match layer.shading {
            Shading::Flat => 1.0,
            Shading::Normals => {
                let n = layer.normals.as_ref().map_or(Vector3::z(), |n| n[i]);
                0.3 + 0.7 * view.dir_to_camera(&n).z.abs().min(1.0)
            }
            Shading::Depth if z_hi > z_lo => 1.0 - 0.5 * (z - z_lo) / (z_hi - z_lo),
            Shading::Depth => 1.0,
        };
        img.disc(u, v, z as f32, layer.radius_px, scale(layer.color, f), layer.on_top);
    }
}

fn draw_segment(img: &mut RgbImage, view: &View, s: &Segment) {
    let (mut a, mut b) = (view.to_camera(&s.a), view.to_camera(&s.b));
    if a.z <= NEAR && b.z <= NEAR {
        return;
    }
    // Clip to the near plane.
    let head_visible = b.z > NEAR;
    if a.z <= NEAR {
        a = a + (b - a) * ((NEAR - a.z) / (b.z - a.z));
    } else if b.z <= NEAR {
        b = a + (b - a) * ((NEAR - a.z) / (b.z - a.z));
    }
    let k = &view.intrinsics;
    let (Some(pa), Some(pb)) = (k.project(&a), k.project(&b)) else { return };
    let ta = (pa.0, pa.1, a.z as f32);
    let tb = (pb.0, pb.1, b.z as f32);
    img.segment(ta, tb, s.width_px, s.color, s.on_top);
    if s.arrow_head && head_visible {
        let (dx, dy) = (pb.0 - pa.0, pb.1 - pa.1);
        let len = (dx * dx + dy * dy).sqrt();
        if len > 1e-9 {
            let head = (0.3 * len).min(12.0);
            let (ux, uy) = (dx / len, dy / len);
            for sign in [-1.0, 1.0] {
                let (c, sn) = (0.42f64.cos(), sign * 0.42f64.sin());
                let (rx, ry) = (ux * c - uy * sn, ux * sn + uy * c);
                let end = (pb.0 - head * rx, pb.1 - head * ry, tb.2);
                img.segment(tb, end, s.width_px, s.color, s.on_top);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{Intrinsics, look_at};

    fn top_view(side: u32) -> View {
        View::new(
            Intrinsics::from_hfov(side, side, 90f64.to_radians()).unwrap(),
            look_at(Point3::new(0.0, 0.0, 1.0), Point3::origin(), Vector3::y()).unwrap(),
        )
        .unwrap()
    }

    #[test]
    fn nearer_layer_wins_and_on_top_layer_overrides() {
        let view = top_view(41);
        let near = [Point3::new(0.0, 0.0, 0.2)];
        let far = [Point3::origin()];
        for swap in [false, true] {
            let mut s = Scene::new();
            let layers = if swap {
                [(&far, [0, 0, 255]), (&near, [255, 0, 0])]
            } else {
                [(&near, [255, 0, 0]), (&far, [0, 0, 255])]
            };
            for (p, c) in layers {
                s = s.with_points(p, c, 2.0);
            }
            assert_eq!(s.render(&view).unwrap().pixel(20, 20), Some([255, 0, 0]));
        }
        let s = Scene::new().with_points(&near, [255, 0, 0], 2.0).with_points_on_top(&far, [0, 255, 0], 1.0);
        assert_eq!(s.render(&view).unwrap().pixel(20, 20), Some([0, 255, 0]));
    }

    #[test]
    fn normal_shading_is_brightest_facing_the_camera() {
        let view = top_view(41);
        let cloud = PointCloud::with_normals(
            vec![Point3::new(-0.3, 0.0, 0.0), Point3::new(0.3, 0.0, 0.0)],
            vec![Vector3::z(), Vector3::new(1.0, 0.0, 1.0).normalize()],
        )
        .unwrap();
        let img = Scene::new().with_cloud(&cloud, [200, 200, 200], 1.0).render(&view).unwrap();
        let (ua, _, _) = view.project(&cloud.points()[0]).unwrap();
        let (ub, _, _) = view.project(&cloud.points()[1]).unwrap();
        let a = img.pixel(ua.round() as u32, 20).unwrap();
        let b = img.pixel(ub.round() as u32, 20).unwrap();
        assert_eq!(a, [200; 3], "facing the camera: full brightness");
        let expect = (200.0 * (0.3 + 0.7 * std::f64::consts::FRAC_1_SQRT_2)).round() as u8;
        assert_eq!(b, [expect; 3]);
    }

    #[test]
    fn depth_shading_darkens_far_points() {
        let view = top_view(41);
        let cloud = PointCloud::new(vec![Point3::new(-0.3, 0.0, 0.5), Point3::new(0.3, 0.0, 0.0)]).unwrap();
        let img = Scene::new().with_cloud(&cloud, [200, 100, 0], 1.0).render(&view).unwrap();
        let (ua, va, _) = view.project(&cloud.points()[0]).unwrap();
        let (ub, vb, _) = view.project(&cloud.points()[1]).unwrap();
        assert_eq!(img.pixel(ua.round() as u32, va.round() as u32), Some([200, 100, 0]));
        assert_eq!(img.pixel(ub.round() as u32, vb.round() as u32), Some([100, 50, 0]));
    }

    #[test]
    fn arrow_and_clipped_segment_are_drawn() {
        let view = top_view(41);
        let img = Scene::new()
            .with_arrow(Point3::new(-0.4, 0.0, 0.0), Point3::new(0.4, 0.0, 0.0), [0, 0, 0], 1.0)
            .render(&view)
            .unwrap();
        assert_eq!(img.pixel(20, 20), Some([0; 3]));
        let (ub, _, _) = view.project(&Point3::new(0.4, 0.0, 0.0)).unwrap();
        // The head's barbs leave the shaft's row behind the tip.
        let barb = (ub as u32 - 4..ub as u32)
            .any(|c| (12..19).chain(22..29).any(|r| img.pixel(c, r) == Some([0; 3])));
        assert!(barb);
        // A segment from behind the camera to the origin is clipped, not dropped.
        let img = Scene::new()
            .with_segment(Point3::new(0.0, 0.0, 5.0), Point3::origin(), [9, 9, 9], 1.0)
            .render(&view)
            .unwrap();
        assert_eq!(img.pixel(20, 20), Some([9; 3]));
    }

    #[test]
    fn bad_scenes_give_clear_errors() {
        let view = top_view(11);
        let err = Scene::new().render(&view).unwrap_err().to_string();
        assert!(err.contains("nothing to render"), "{err}");
        let err = Scene::new()
            .with_points(&[Point3::new(0.0, f64::NAN, 0.0)], [0; 3], 1.0)
            .render(&view)
            .unwrap_err()
            .to_string();
        assert!(err.contains("layer 0, point 0"), "{err}");
        let mut s = Scene::new().with_points(&[Point3::origin()], [0; 3], 1.0);
        s.layers[0].shading = Shading::Normals;
        assert!(s.render(&view).unwrap_err().to_string().contains("has none"));
        assert!(Scene::new().with_points(&[Point3::origin()], [0; 3], -1.0).render(&view).is_err());
        assert!(Scene::new().render_framed(10, 10, None).is_err());
    }

    #[test]
    fn framed_render_shows_the_whole_cloud() {
        let pts: Vec<Point3<f64>> = (0..200)
            .map(|i| {
                let a = i as f64 * 0.1;
                Point3::new(0.05 * a.cos(), 0.05 * a.sin(), 0.001 * i as f64)
            })
            .collect();
        let cloud = PointCloud::new(pts.clone()).unwrap();
        let img = Scene::new().with_cloud(&cloud, [50, 120, 200], 1.5).render_framed(120, 80, None).unwrap();
        assert_eq!((img.width(), img.height()), (120, 80));
        assert!(img.distinct_colors() > 10, "shaded, not uniform");
        // No drawn pixel touches the border (10% margin).
        for c in 0..120 {
            assert_eq!(img.pixel(c, 0), Some([255; 3]));
            assert_eq!(img.pixel(c, 79), Some([255; 3]));
        }
    }
}
