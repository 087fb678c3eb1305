//! Named, serde-friendly parameter sets of the procedural shapes, with
//! defaults at grasping scale (2-25 cm, the sizes of the thesis objects) and
//! validation with messages that name the shape and the parameter.

use serde::{Deserialize, Serialize};

use super::builders::check_resolution;
use crate::error::{GeometryError, Result};

/// Smallest accepted length parameter (1 mm).
pub const MIN_LENGTH: f64 = 0.001;
/// Largest accepted length parameter (1 m).
pub const MAX_LENGTH: f64 = 1.0;

/// A parameter value type settable from a command-line number.
trait FromParam: Sized {
    fn from_param(shape: &str, name: &str, value: f64) -> Result<Self>;
}

impl FromParam for f64 {
    fn from_param(shape: &str, name: &str, value: f64) -> Result<Self> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(GeometryError::invalid(format!("{shape}.{name} must be a finite number, got {value}")))
        }
    }
}

impl FromParam for usize {
    fn from_param(shape: &str, name: &str, value: f64) -> Result<Self> {
        if value.is_finite() && value >= 0.0 && value.fract() == 0.0 && value <= 1e9 {
            Ok(value as usize)
        } else {
            Err(GeometryError::invalid(format!("{shape}.{name} must be a whole number, got {value}")))
        }
    }
}

/// Defines a parameter struct with defaults, its field list and a setter.
macro_rules! shape_params {
    ($(#[$m:meta])* $name:ident = $shape:literal {
        $($(#[$fm:meta])* $field:ident : $ty:ty = $default:expr),* $(,)?
    }) => {
        $(#[$m])*
        #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
        #[serde(default, deny_unknown_fields)]
        pub struct $name {
            $($(#[$fm])* pub $field: $ty,)*
        }

        impl Default for $name {
            fn default() -> Self {
                Self { $($field: $default,)* }
            }
        }

        impl $name {
            /// The shape name used by [`super::ShapeSpec::from_name_and_params`].
            pub const SHAPE: &'static str = $shape;
            /// The parameter names, in declaration order.
            pub const FIELDS: &'static [&'static str] = &[$(stringify!($field)),*];

            /// Sets parameter `name` to `value`; fails on an unknown name
            /// (listing the valid ones) or a value of the wrong kind.
            pub fn set(&mut self, name: &str, value: f64) -> Result<()> {
                match name {
                    $(stringify!($field) => {
                        self.$field = <$ty as FromParam>::from_param($shape, name, value)?;
                        Ok(())
                    })*
                    _ => Err(GeometryError::invalid(format!(
                        "unknown parameter '{name}' for shape '{}'; valid parameters: {}",
                        $shape,
                        Self::FIELDS.join(", ")
                    ))),
                }
            }
        }
    };
}

/// Fails unless `value` is a length in `[MIN_LENGTH, MAX_LENGTH]`.
fn length(shape: &str, name: &str, value: f64) -> Result<()> {
    if !value.is_finite() || value <= 0.0 {
        return Err(GeometryError::invalid(format!("{shape}.{name} must be a positive length, got {value}")));
    }
    if value > MAX_LENGTH {
        return Err(GeometryError::invalid(format!(
            "{shape}.{name} = {value} m is larger than 1 m; sizes are in metres (did you give millimetres?)"
        )));
    }
    if value < MIN_LENGTH {
        return Err(GeometryError::invalid(format!(
            "{shape}.{name} = {value} m is smaller than 1 mm; sizes are in metres"
        )));
    }
    Ok(())
}

/// Fails unless `small < large`, naming both parameters.
fn less(shape: &str, small: (&str, f64), large: (&str, f64)) -> Result<()> {
    if small.1 < large.1 {
        Ok(())
    } else {
        Err(GeometryError::invalid(format!(
            "{shape}.{} ({}) must be smaller than {} ({})",
            small.0, small.1, large.0, large.1
        )))
    }
}

fn lengths(shape: &str, values: &[(&str, f64)]) -> Result<()> {
    values.iter().try_for_each(|(n, v)| length(shape, n, *v))
}

shape_params! {
    /// A box centred at the origin with edge lengths `x`, `y`, `z`.
    BoxParams = "box" {
        /// Edge length along x (m).
        x: f64 = 0.06,
        /// Edge length along y (m).
        y: f64 = 0.04,
        /// Edge length along z (m).
        z: f64 = 0.10,
    }
}

shape_params! {
    /// A cylinder along z.
    CylinderParams = "cylinder" {
        /// Radius (m).
        radius: f64 = 0.03,
        /// Height (m).
        height: f64 = 0.10,
        /// Facets around the axis.
        segments: usize = 48,
    }
}

shape_params! {
    /// A UV sphere.
    SphereParams = "sphere" {
        /// Radius (m).
        radius: f64 = 0.03,
        /// Facets around the z axis.
        segments: usize = 48,
        /// Latitude bands from pole to pole.
        rings: usize = 24,
    }
}

shape_params! {
    /// An ellipsoid with semi-axes `rx`, `ry`, `rz`.
    EllipsoidParams = "ellipsoid" {
        /// Semi-axis along x (m).
        rx: f64 = 0.04,
        /// Semi-axis along y (m).
        ry: f64 = 0.03,
        /// Semi-axis along z (m).
        rz: f64 = 0.02,
        /// Facets around the z axis.
        segments: usize = 48,
        /// Latitude bands from pole to pole.
        rings: usize = 24,
    }
}

shape_params! {
    /// A capsule along z: a cylinder of `length` capped by two hemispheres.
    CapsuleParams = "capsule" {
        /// Radius of the cylinder and hemispheres (m).
        radius: f64 = 0.02,
        /// Length of the cylindrical part (m); total length is `length + 2 radius`.
        length: f64 = 0.08,
        /// Facets around the axis.
        segments: usize = 48,
        /// Latitude bands per hemisphere.
        rings: usize = 12,
    }
}

shape_params! {
    /// A torus about the z axis.
    TorusParams = "torus" {
        /// Distance from the axis to the tube centre (m).
        major_radius: f64 = 0.04,
        /// Tube radius (m), smaller than `major_radius`.
        minor_radius: f64 = 0.012,
        /// Facets around the z axis.
        segments: usize = 48,
        /// Facets around the tube.
        rings: usize = 24,
    }
}

shape_params! {
    /// A superquadric (superellipsoid) `(|x/rx|^(2/e2) + |y/ry|^(2/e2))^(e2/e1) + |z/rz|^(2/e1) = 1`.
    /// `e1 = e2 = 1` is an ellipsoid, small exponents approach a box, 2 an octahedron.
    SuperquadricParams = "superquadric" {
        /// Semi-axis along x (m).
        rx: f64 = 0.03,
        /// Semi-axis along y (m).
        ry: f64 = 0.03,
        /// Semi-axis along z (m).
        rz: f64 = 0.04,
        /// North-south (latitude) exponent, in [0.1, 4].
        e1: f64 = 0.5,
        /// East-west (longitude) exponent, in [0.1, 4].
        e2: f64 = 0.5,
        /// Facets around the z axis.
        segments: usize = 48,
        /// Latitude bands from pole to pole.
        rings: usize = 32,
    }
}

shape_params! {
    /// A mug: a revolved cylindrical shell with a cavity open at the top, plus
    /// a handle (a tube along a half circle in the xz plane, on the +x side).
    MugParams = "mug" {
        /// Outer radius of the body (m).
        outer_radius: f64 = 0.04,
        /// Body height (m).
        height: f64 = 0.10,
        /// Side wall thickness (m), smaller than `outer_radius`.
        wall: f64 = 0.005,
        /// Bottom thickness (m), smaller than `height`.
        bottom: f64 = 0.008,
        /// Radius of the handle's centre-line half circle (m); at most `height / 2`.
        handle_radius: f64 = 0.03,
        /// Radius of the handle tube (m), smaller than `handle_radius`.
        handle_thickness: f64 = 0.006,
        /// Facets around the axis (and along the handle).
        segments: usize = 48,
    }
}

shape_params! {
    /// A bottle: a revolved profile of body, rounded shoulder, neck and cap.
    BottleParams = "bottle" {
        /// Body radius (m).
        body_radius: f64 = 0.035,
        /// Height of the straight body (m).
        body_height: f64 = 0.15,
        /// Height of the shoulder that narrows to the neck (m).
        shoulder_height: f64 = 0.04,
        /// Neck radius (m), smaller than `body_radius`.
        neck_radius: f64 = 0.013,
        /// Neck height (m).
        neck_height: f64 = 0.03,
        /// Cap radius (m), at most `body_radius`.
        cap_radius: f64 = 0.015,
        /// Cap height (m).
        cap_height: f64 = 0.02,
        /// Facets around the axis.
        segments: usize = 48,
    }
}

shape_params! {
    /// An L-bracket: an L profile in the xz plane extruded along y.
    LBracketParams = "l_bracket" {
        /// Length of the horizontal leg along x (m).
        length_x: f64 = 0.08,
        /// Height of the vertical leg along z (m).
        length_z: f64 = 0.06,
        /// Plate thickness (m), smaller than both legs.
        thickness: f64 = 0.008,
        /// Extrusion width along y (m).
        width: f64 = 0.04,
    }
}

shape_params! {
    /// A screwdriver-like composite along z: handle, thin shaft and a tapered tip
    /// (one revolved profile, so one closed surface).
    ScrewdriverParams = "screwdriver" {
        /// Handle radius (m).
        handle_radius: f64 = 0.014,
        /// Handle length (m).
        handle_length: f64 = 0.10,
        /// Shaft radius (m), smaller than `handle_radius`.
        shaft_radius: f64 = 0.003,
        /// Shaft length (m).
        shaft_length: f64 = 0.10,
        /// Length of the tapered tip (m).
        tip_length: f64 = 0.008,
        /// Facets around the axis.
        segments: usize = 32,
    }
}

shape_params! {
    /// A dumbbell along z: two balls joined by a bar (one revolved profile).
    DumbbellParams = "dumbbell" {
        /// Ball radius (m).
        ball_radius: f64 = 0.025,
        /// Bar radius (m), smaller than `ball_radius`.
        bar_radius: f64 = 0.01,
        /// Distance between the ball centres (m); the balls must not touch.
        separation: f64 = 0.12,
        /// Facets around the axis.
        segments: usize = 48,
        /// Latitude bands per ball.
        rings: usize = 24,
    }
}

shape_params! {
    /// A U-shaped block (staple): a U profile in the xz plane, opening up, extruded along y.
    UBlockParams = "u_block" {
        /// Outer width along x (m).
        width: f64 = 0.06,
        /// Outer height along z (m).
        height: f64 = 0.05,
        /// Extrusion depth along y (m).
        depth: f64 = 0.03,
        /// Wall and base thickness (m); `2 thickness < width`, `thickness < height`.
        thickness: f64 = 0.012,
    }
}

shape_params! {
    /// A plus-shaped (cross) plate in the xy plane, extruded along z.
    CrossParams = "cross" {
        /// Tip-to-tip span of each arm pair (m).
        span: f64 = 0.08,
        /// Arm width (m), smaller than `span`.
        arm_width: f64 = 0.025,
        /// Plate thickness along z (m).
        thickness: f64 = 0.02,
    }
}

shape_params! {
    /// A star plate in the xy plane, extruded along z.
    StarParams = "star" {
        /// Radius of the star's points (m).
        outer_radius: f64 = 0.04,
        /// Radius of the notches between points (m), smaller than `outer_radius`.
        inner_radius: f64 = 0.018,
        /// Number of points, 3 to 32.
        points: usize = 5,
        /// Plate thickness along z (m).
        thickness: f64 = 0.02,
    }
}

fn exponent(shape: &str, name: &str, value: f64) -> Result<()> {
    if (0.1..=4.0).contains(&value) {
        Ok(())
    } else {
        Err(GeometryError::invalid(format!("{shape}.{name} must be in [0.1, 4], got {value}")))
    }
}

impl BoxParams {
    /// Checks sizes.
    pub fn validate(&self) -> Result<()> {
        lengths(Self::SHAPE, &[("x", self.x), ("y", self.y), ("z", self.z)])
    }
}

impl CylinderParams {
    /// Checks sizes and resolution.
    pub fn validate(&self) -> Result<()> {
        lengths(Self::SHAPE, &[("radius", self.radius), ("height", self.height)])?;
        check_resolution("cylinder.segments", self.segments, 3)
    }
}

impl SphereParams {
    /// Checks size and resolution.
    pub fn validate(&self) -> Result<()> {
        length(Self::SHAPE, "radius", self.radius)?;
        check_resolution("sphere.segments", self.segments, 3)?;
        check_resolution("sphere.rings", self.rings, 2)
    }
}

impl EllipsoidParams {
    /// Checks sizes and resolution.
    pub fn validate(&self) -> Result<()> {
        lengths(Self::SHAPE, &[("rx", self.rx), ("ry", self.ry), ("rz", self.rz)])?;
        check_resolution("ellipsoid.segments", self.segments, 3)?;
        check_resolution("ellipsoid.rings", self.rings, 2)
    }
}

impl CapsuleParams {
    /// Checks sizes and resolution.
    pub fn validate(&self) -> Result<()> {
        lengths(Self::SHAPE, &[("radius", self.radius), ("length", self.length)])?;
        check_resolution("capsule.segments", self.segments, 3)?;
        check_resolution("capsule.rings", self.rings, 1)
    }
}

impl TorusParams {
    /// Checks sizes (tube thinner than the ring) and resolution.
    pub fn validate(&self) -> Result<()> {
        let s = Self::SHAPE;
        lengths(s, &[("major_radius", self.major_radius), ("minor_radius", self.minor_radius)])?;
        less(s, ("minor_radius", self.minor_radius), ("major_radius", self.major_radius))?;
        check_resolution("torus.segments", self.segments, 3)?;
        check_resolution("torus.rings", self.rings, 3)
    }
}

impl SuperquadricParams {
    /// Checks sizes, exponents and resolution.
    pub fn validate(&self) -> Result<()> {
        let s = Self::SHAPE;
        lengths(s, &[("rx", self.rx), ("ry", self.ry), ("rz", self.rz)])?;
        exponent(s, "e1", self.e1)?;
        exponent(s, "e2", self.e2)?;
        check_resolution("superquadric.segments", self.segments, 3)?;
        check_resolution("superquadric.rings", self.rings, 2)
    }
}

impl MugParams {
    /// Checks sizes (wall thinner than the radius, handle fits the body) and resolution.
    pub fn validate(&self) -> Result<()> {
        let s = Self::SHAPE;
        lengths(
            s,
            &[
                ("outer_radius", self.outer_radius),
                ("height", self.height),
                ("wall", self.wall),
                ("bottom", self.bottom),
                ("handle_radius", self.handle_radius),
                ("handle_thickness", self.handle_thickness),
            ],
        )?;
        less(s, ("wall", self.wall), ("outer_radius", self.outer_radius))?;
        less(s, ("bottom", self.bottom), ("height", self.height))?;
        less(s, ("handle_thickness", self.handle_thickness), ("handle_radius", self.handle_radius))?;
        if self.handle_radius + self.handle_thickness > self.height / 2.0 {
            return Err(GeometryError::invalid(format!(
                "mug.handle_radius + handle_thickness ({}) must be at most height / 2 ({})",
                self.handle_radius + self.handle_thickness,
                self.height / 2.0
            )));
        }
        check_resolution("mug.segments", self.segments, 3)
    }
}

impl BottleParams {
    /// Checks sizes (neck narrower than the body, cap not wider) and resolution.
    pub fn validate(&self) -> Result<()> {
        let s = Self::SHAPE;
        lengths(
            s,
            &[
                ("body_radius", self.body_radius),
                ("body_height", self.body_height),
                ("shoulder_height", self.shoulder_height),
                ("neck_radius", self.neck_radius),
                ("neck_height", self.neck_height),
                ("cap_radius", self.cap_radius),
                ("cap_height", self.cap_height),
            ],
        )?;
        less(s, ("neck_radius", self.neck_radius), ("body_radius", self.body_radius))?;
        if self.cap_radius > self.body_radius {
            return Err(GeometryError::invalid(format!(
                "bottle.cap_radius ({}) must be at most body_radius ({})",
                self.cap_radius, self.body_radius
            )));
        }
        check_resolution("bottle.segments", self.segments, 3)
    }
}

impl LBracketParams {
    /// Checks sizes (plate thinner than both legs).
    pub fn validate(&self) -> Result<()> {
        let s = Self::SHAPE;
        lengths(
            s,
            &[
                ("length_x", self.length_x),
                ("length_z", self.length_z),
                ("thickness", self.thickness),
                ("width", self.width),
            ],
        )?;
        less(s, ("thickness", self.thickness), ("length_x", self.length_x))?;
        less(s, ("thickness", self.thickness), ("length_z", self.length_z))
    }
}

impl ScrewdriverParams {
    /// Checks sizes (shaft thinner than the handle) and resolution.
    pub fn validate(&self) -> Result<()> {
        let s = Self::SHAPE;
        lengths(
            s,
            &[
                ("handle_radius", self.handle_radius),
                ("handle_length", self.handle_length),
                ("shaft_radius", self.shaft_radius),
                ("shaft_length", self.shaft_length),
                ("tip_length", self.tip_length),
            ],
        )?;
        less(s, ("shaft_radius", self.shaft_radius), ("handle_radius", self.handle_radius))?;
        check_resolution("screwdriver.segments", self.segments, 3)
    }
}

impl DumbbellParams {
    /// Checks sizes (bar thinner than the balls, balls apart) and resolution.
    pub fn validate(&self) -> Result<()> {
        let s = Self::SHAPE;
        lengths(
            s,
            &[
                ("ball_radius", self.ball_radius),
                ("bar_radius", self.bar_radius),
                ("separation", self.separation),
            ],
        )?;
        less(s, ("bar_radius", self.bar_radius), ("ball_radius", self.ball_radius))?;
        less(s, ("2 ball_radius", 2.0 * self.ball_radius), ("separation", self.separation))?;
        check_resolution("dumbbell.segments", self.segments, 3)?;
        check_resolution("dumbbell.rings", self.rings, 4)
    }
}

impl UBlockParams {
    /// Checks sizes (the opening and the base are non-empty).
    pub fn validate(&self) -> Result<()> {
        let s = Self::SHAPE;
        lengths(
            s,
            &[
                ("width", self.width),
                ("height", self.height),
                ("depth", self.depth),
                ("thickness", self.thickness),
            ],
        )?;
        less(s, ("2 thickness", 2.0 * self.thickness), ("width", self.width))?;
        less(s, ("thickness", self.thickness), ("height", self.height))
    }
}

impl CrossParams {
    /// Checks sizes (arms narrower than the span).
    pub fn validate(&self) -> Result<()> {
        let s = Self::SHAPE;
        lengths(s, &[("span", self.span), ("arm_width", self.arm_width), ("thickness", self.thickness)])?;
        less(s, ("arm_width", self.arm_width), ("span", self.span))
    }
}

impl StarParams {
    /// Checks sizes (notches inside the points) and the point count.
    pub fn validate(&self) -> Result<()> {
        let s = Self::SHAPE;
        lengths(
            s,
            &[
                ("outer_radius", self.outer_radius),
                ("inner_radius", self.inner_radius),
                ("thickness", self.thickness),
            ],
        )?;
        less(s, ("inner_radius", self.inner_radius), ("outer_radius", self.outer_radius))?;
        if !(3..=32).contains(&self.points) {
            return Err(GeometryError::invalid(format!("star.points must be 3 to 32, got {}", self.points)));
        }
        Ok(())
    }
}

shape_params! {
    /// A seeded irregular object ([`super::irregular`]): its family is `seed mod 7`
    /// (blob, union, blend, thin, flat, long, hollow), its shape and size drawn from the seed.
    RandomParams = "random" {
        /// The object's seed.
        seed: usize = 1,
        /// Longest bounding-box side (m); 0: the drawn size (log-uniform in 2-15 cm).
        size: f64 = 0.0,
        /// Grid cells along the longest side of the marching-tetrahedra mesher.
        resolution: usize = 40,
    }
}

impl RandomParams {
    /// Checks the size (0 or a length) and the resolution (8-200 cells).
    pub fn validate(&self) -> Result<()> {
        if self.size != 0.0 {
            length(Self::SHAPE, "size", self.size)?;
        }
        if !(8..=200).contains(&self.resolution) {
            return Err(GeometryError::invalid(format!(
                "random.resolution must be 8 to 200 cells, got {}",
                self.resolution
            )));
        }
        Ok(())
    }
}
