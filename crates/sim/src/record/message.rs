//! Plain nalgebra-typed descriptions of what a recording shows: frame
//! transforms, scene entities made of primitives (cubes, spheres, arrows,
//! lines, triangle lists, text), colours and log levels. They mirror the
//! Foxglove message types of the same names; [`super::encode`] turns them
//! into Foxglove JSON.

use nalgebra::{Isometry3, Point3, Unit, UnitQuaternion, Vector3};

/// An RGBA colour, each channel in `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rgba {
    /// Red.
    pub r: f64,
    /// Green.
    pub g: f64,
    /// Blue.
    pub b: f64,
    /// Alpha (1 = opaque).
    pub a: f64,
}

impl Rgba {
    /// A colour from its four channels.
    pub const fn new(r: f64, g: f64, b: f64, a: f64) -> Self {
        Self { r, g, b, a }
    }
    /// An opaque colour.
    pub const fn rgb(r: f64, g: f64, b: f64) -> Self {
        Self { r, g, b, a: 1.0 }
    }
    /// Opaque red.
    pub const RED: Self = Self::rgb(0.9, 0.1, 0.1);
    /// Opaque green.
    pub const GREEN: Self = Self::rgb(0.1, 0.8, 0.2);
    /// Opaque blue.
    pub const BLUE: Self = Self::rgb(0.1, 0.3, 0.9);
    /// Opaque grey.
    pub const GREY: Self = Self::rgb(0.6, 0.6, 0.6);
    /// Opaque white.
    pub const WHITE: Self = Self::rgb(1.0, 1.0, 1.0);

    /// The channels as bytes (clamped to `[0, 1]`, rounded), e.g. for packed point colours.
    ///
    /// ```
    /// use dexplan_sim::record::Rgba;
    /// assert_eq!(Rgba::new(1.0, 0.5, -1.0, 2.0).to_bytes(), [255, 128, 0, 255]);
    /// ```
    pub fn to_bytes(self) -> [u8; 4] {
        let q = |c: f64| (c.clamp(0.0, 1.0) * 255.0).round() as u8;
        [q(self.r), q(self.g), q(self.b), q(self.a)]
    }
}

/// A transform between two named frames: `parent_from_child` maps child-frame
/// coordinates to parent-frame coordinates (Foxglove's `FrameTransform`).
#[derive(Debug, Clone, PartialEq)]
pub struct FrameTransform {
    /// Name of the parent frame (e.g. `"world"`).
    pub parent: String,
    /// Name of the child frame (e.g. `"palm"`).
    pub child: String,
    /// Pose of the child frame in the parent frame.
    pub parent_from_child: Isometry3<f64>,
}

impl FrameTransform {
    /// A transform from `parent` to `child`.
    pub fn new(
        parent: impl Into<String>,
        child: impl Into<String>,
        parent_from_child: Isometry3<f64>,
    ) -> Self {
        Self { parent: parent.into(), child: child.into(), parent_from_child }
    }
}

/// A box (Foxglove `CubePrimitive`): centre pose and edge lengths.
#[derive(Debug, Clone, PartialEq)]
pub struct Cube {
    /// Pose of the box centre in the entity frame.
    pub pose: Isometry3<f64>,
    /// Edge lengths along the box axes, in metres.
    pub size: Vector3<f64>,
    /// Colour.
    pub color: Rgba,
}

/// A sphere or ellipsoid (Foxglove `SpherePrimitive`): centre pose and diameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Sphere {
    /// Pose of the centre in the entity frame.
    pub pose: Isometry3<f64>,
    /// Diameters along the axes, in metres.
    pub size: Vector3<f64>,
    /// Colour.
    pub color: Rgba,
}

impl Sphere {
    /// A round sphere of `diameter` at `center`.
    pub fn at(center: Point3<f64>, diameter: f64, color: Rgba) -> Self {
        Self {
            pose: Isometry3::translation(center.x, center.y, center.z),
            size: Vector3::repeat(diameter),
            color,
        }
    }
}

/// An arrow (Foxglove `ArrowPrimitive`): the tail at the pose origin, pointing along the pose's +x axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Arrow {
    /// Tail position and orientation (+x is the arrow direction).
    pub pose: Isometry3<f64>,
    /// Length of the shaft.
    pub shaft_length: f64,
    /// Diameter of the shaft.
    pub shaft_diameter: f64,
    /// Length of the head.
    pub head_length: f64,
    /// Diameter of the head.
    pub head_diameter: f64,
    /// Colour.
    pub color: Rgba,
}

impl Arrow {
    /// An arrow from `tail` to `tip` (the head takes a quarter of the length) with
    /// the given shaft diameter; the head is twice as wide as the shaft. A
    /// zero-length arrow points along +x with zero length.
    ///
    /// ```
    /// use dexplan_sim::record::{Arrow, Rgba};
    /// use nalgebra::{Point3, Vector3};
    /// let a = Arrow::between(Point3::origin(), Point3::new(0.0, 0.0, 0.4), 0.01, Rgba::RED);
    /// assert!((a.shaft_length + a.head_length - 0.4).abs() < 1e-12);
    /// assert!((a.pose.rotation * Vector3::x() - Vector3::z()).norm() < 1e-12);
    /// ```
    pub fn between(tail: Point3<f64>, tip: Point3<f64>, shaft_diameter: f64, color: Rgba) -> Self {
        let d = tip - tail;
        let length = d.norm();
        let rotation = Unit::try_new(d, 1e-15)
            .and_then(|dir| {
                UnitQuaternion::rotation_between_axis(&Vector3::x_axis(), &dir).or_else(|| {
                    // Antiparallel to +x: half a turn about z.
                    Some(UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI))
                })
            })
            .unwrap_or_else(UnitQuaternion::identity);
        Self {
            pose: Isometry3::from_parts(tail.coords.into(), rotation),
            shaft_length: 0.75 * length,
            shaft_diameter,
            head_length: 0.25 * length,
            head_diameter: 2.0 * shaft_diameter,
            color,
        }
    }
}

/// How the points of a [`Line`] are connected (Foxglove `LineType`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineType {
    /// 0-1, 1-2, ..., (n-1)-n.
    Strip,
    /// A closed polygon: the strip plus n-0.
    Loop,
    /// Independent segments 0-1, 2-3, ...
    List,
}

/// A polyline or set of segments (Foxglove `LinePrimitive`).
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// How the points are connected.
    pub kind: LineType,
    /// Origin of the points in the entity frame.
    pub pose: Isometry3<f64>,
    /// Thickness: pixels if `scale_invariant`, metres otherwise.
    pub thickness: f64,
    /// Whether `thickness` is in screen pixels.
    pub scale_invariant: bool,
    /// The vertices.
    pub points: Vec<Point3<f64>>,
    /// Colour of the whole line.
    pub color: Rgba,
    /// Optional per-point colours (same length as `points`).
    pub colors: Option<Vec<Rgba>>,
}

impl Line {
    /// Independent segments `(a, b)` of one colour and a thickness in pixels.
    pub fn segments(segments: &[(Point3<f64>, Point3<f64>)], thickness_px: f64, color: Rgba) -> Self {
        Self {
            kind: LineType::List,
            pose: Isometry3::identity(),
            thickness: thickness_px,
            scale_invariant: true,
            points: segments.iter().flat_map(|&(a, b)| [a, b]).collect(),
            color,
            colors: None,
        }
    }
}

/// A triangle list (Foxglove `TriangleListPrimitive`): vertices taken in triples.
#[derive(Debug, Clone, PartialEq)]
pub struct Triangles {
    /// Origin of the vertices in the entity frame.
    pub pose: Isometry3<f64>,
    /// Vertices, three per triangle.
    pub points: Vec<Point3<f64>>,
    /// Colour of the whole surface.
    pub color: Rgba,
    /// Optional per-vertex colours (same length as `points`).
    pub colors: Option<Vec<Rgba>>,
}

impl Triangles {
    /// Triangles of one colour from a vertex list and index triples.
    pub fn from_mesh(vertices: &[Point3<f64>], triangles: &[[usize; 3]], color: Rgba) -> Self {
        Self {
            pose: Isometry3::identity(),
            points: triangles
                .iter()
                .flat_map(|t| t.iter().filter_map(|&i| vertices.get(i).copied()))
                .collect(),
            color,
            colors: None,
        }
    }
}

/// A text label (Foxglove `TextPrimitive`), always facing the camera.
#[derive(Debug, Clone, PartialEq)]
pub struct Text {
    /// Position of the label in the entity frame.
    pub position: Point3<f64>,
    /// Font size in pixels.
    pub font_size: f64,
    /// Colour.
    pub color: Rgba,
    /// The text.
    pub text: String,
}

/// One visual element of a scene (Foxglove `SceneEntity`): primitives sharing a frame.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneEntity {
    /// Identifier; an entity replaces the earlier entity of the same id on the same topic.
    pub id: String,
    /// Frame the primitives are expressed in.
    pub frame_id: String,
    /// Seconds after which the entity disappears; `None` keeps it until replaced.
    pub lifetime: Option<f64>,
    /// Whether the entity follows its frame when the frame moves later.
    pub frame_locked: bool,
    /// Key-value metadata shown by Foxglove.
    pub metadata: Vec<(String, String)>,
    /// Boxes.
    pub cubes: Vec<Cube>,
    /// Spheres.
    pub spheres: Vec<Sphere>,
    /// Arrows.
    pub arrows: Vec<Arrow>,
    /// Lines.
    pub lines: Vec<Line>,
    /// Triangle lists.
    pub triangles: Vec<Triangles>,
    /// Labels.
    pub texts: Vec<Text>,
}

impl SceneEntity {
    /// An empty entity `id` in frame `frame_id` (frame-locked, no lifetime).
    pub fn new(id: impl Into<String>, frame_id: impl Into<String>) -> Self {
        Self {
            id: id.into(),
            frame_id: frame_id.into(),
            lifetime: None,
            frame_locked: true,
            metadata: Vec::new(),
            cubes: Vec::new(),
            spheres: Vec::new(),
            arrows: Vec::new(),
            lines: Vec::new(),
            triangles: Vec::new(),
            texts: Vec::new(),
        }
    }
    /// Sets the lifetime in seconds.
    pub fn with_lifetime(mut self, seconds: f64) -> Self {
        self.lifetime = Some(seconds);
        self
    }
    /// Adds a metadata entry.
    pub fn with_metadata(mut self, key: impl Into<String>, value: impl Into<String>) -> Self {
        self.metadata.push((key.into(), value.into()));
        self
    }
    /// Adds a box.
    pub fn with_cube(mut self, cube: Cube) -> Self {
        self.cubes.push(cube);
        self
    }
    /// Adds a sphere.
    pub fn with_sphere(mut self, sphere: Sphere) -> Self {
        self.spheres.push(sphere);
        self
    }
    /// Adds an arrow.
    pub fn with_arrow(mut self, arrow: Arrow) -> Self {
        self.arrows.push(arrow);
        self
    }
    /// Adds a line.
    pub fn with_line(mut self, line: Line) -> Self {
        self.lines.push(line);
        self
    }
    /// Adds a triangle list.
    pub fn with_triangles(mut self, triangles: Triangles) -> Self {
        self.triangles.push(triangles);
        self
    }
    /// Adds a label.
    pub fn with_text(mut self, text: Text) -> Self {
        self.texts.push(text);
        self
    }
}

/// Severity of a log message (Foxglove `LogLevel`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogLevel {
    /// Debugging detail.
    Debug,
    /// Normal progress.
    Info,
    /// Something looks wrong.
    Warning,
    /// Something failed.
    Error,
}

impl LogLevel {
    /// The Foxglove enum value.
    pub(crate) fn code(self) -> u8 {
        match self {
            Self::Debug => 1,
            Self::Info => 2,
            Self::Warning => 3,
            Self::Error => 4,
        }
    }
}
