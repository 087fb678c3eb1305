//! `ShapeSpec`: a serde-friendly description of a procedural object, built
//! from a name and `name=value` parameters (the `dexplan object gen` CLI), and
//! the named benchmark object set.

use serde::{Deserialize, Serialize};

use super::objects::{bottle, cross, dumbbell, l_bracket, mug, screwdriver, star, u_block};
use super::params::*;
use super::primitives::{capsule, cuboid, cylinder, ellipsoid, sphere, superquadric, torus};
use crate::error::{GeometryError, Result};
use crate::mesh::Mesh;

/// A procedural object: its kind and named parameters. Serialises as
/// `{"shape": "mug", "outer_radius": 0.04, ...}`; missing parameters take
/// their defaults (thesis-like sizes), unknown ones are rejected.
///
/// ```
/// use dexplan_geometry::shapes::ShapeSpec;
/// let spec = ShapeSpec::from_name_and_params("sphere", &[("radius".into(), 0.05)]).unwrap();
/// let mesh = spec.mesh().unwrap();
/// assert!((mesh.aabb().unwrap().extent().z - 0.1).abs() < 1e-12);
/// assert!(ShapeSpec::from_name_and_params("sphere", &[("r".into(), 0.05)]).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case")]
#[non_exhaustive]
pub enum ShapeSpec {
    /// See [`BoxParams`].
    Box(BoxParams),
    /// See [`CylinderParams`].
    Cylinder(CylinderParams),
    /// See [`SphereParams`].
    Sphere(SphereParams),
    /// See [`EllipsoidParams`].
    Ellipsoid(EllipsoidParams),
    /// See [`CapsuleParams`].
    Capsule(CapsuleParams),
    /// See [`TorusParams`].
    Torus(TorusParams),
    /// See [`SuperquadricParams`].
    Superquadric(SuperquadricParams),
    /// See [`MugParams`].
    Mug(MugParams),
    /// See [`BottleParams`].
    Bottle(BottleParams),
    /// See [`LBracketParams`].
    LBracket(LBracketParams),
    /// See [`ScrewdriverParams`].
    Screwdriver(ScrewdriverParams),
    /// See [`DumbbellParams`].
    Dumbbell(DumbbellParams),
    /// See [`UBlockParams`].
    UBlock(UBlockParams),
    /// See [`CrossParams`].
    Cross(CrossParams),
    /// See [`StarParams`].
    Star(StarParams),
    /// See [`RandomParams`].
    Random(RandomParams),
}

/// Shape names in the order of [`ShapeSpec`]'s variants.
const NAMES: &[&str] = &[
    BoxParams::SHAPE,
    CylinderParams::SHAPE,
    SphereParams::SHAPE,
    EllipsoidParams::SHAPE,
    CapsuleParams::SHAPE,
    TorusParams::SHAPE,
    SuperquadricParams::SHAPE,
    MugParams::SHAPE,
    BottleParams::SHAPE,
    LBracketParams::SHAPE,
    ScrewdriverParams::SHAPE,
    DumbbellParams::SHAPE,
    UBlockParams::SHAPE,
    CrossParams::SHAPE,
    StarParams::SHAPE,
    RandomParams::SHAPE,
];

/// Applies `(name, value)` pairs to a default parameter set and validates it.
macro_rules! with_params {
    ($variant:ident, $ty:ty, $params:expr) => {{
        let mut p = <$ty>::default();
        for (name, value) in $params {
            p.set(name, *value)?;
        }
        p.validate()?;
        ShapeSpec::$variant(p)
    }};
}

impl ShapeSpec {
    /// The valid shape names (`"box"`, `"cylinder"`, ..., `"star"`).
    pub fn names() -> &'static [&'static str] {
        NAMES
    }

    /// The shape's name, as accepted by [`ShapeSpec::from_name_and_params`].
    pub fn name(&self) -> &'static str {
        match self {
            Self::Box(_) => BoxParams::SHAPE,
            Self::Cylinder(_) => CylinderParams::SHAPE,
            Self::Sphere(_) => SphereParams::SHAPE,
            Self::Ellipsoid(_) => EllipsoidParams::SHAPE,
            Self::Capsule(_) => CapsuleParams::SHAPE,
            Self::Torus(_) => TorusParams::SHAPE,
            Self::Superquadric(_) => SuperquadricParams::SHAPE,
            Self::Mug(_) => MugParams::SHAPE,
            Self::Bottle(_) => BottleParams::SHAPE,
            Self::LBracket(_) => LBracketParams::SHAPE,
            Self::Screwdriver(_) => ScrewdriverParams::SHAPE,
            Self::Dumbbell(_) => DumbbellParams::SHAPE,
            Self::UBlock(_) => UBlockParams::SHAPE,
            Self::Cross(_) => CrossParams::SHAPE,
            Self::Star(_) => StarParams::SHAPE,
            Self::Random(_) => RandomParams::SHAPE,
        }
    }

    /// The parameter names of shape `name`, `None` for an unknown shape.
    pub fn param_names(name: &str) -> Option<&'static [&'static str]> {
        Some(match name {
            BoxParams::SHAPE => BoxParams::FIELDS,
            CylinderParams::SHAPE => CylinderParams::FIELDS,
            SphereParams::SHAPE => SphereParams::FIELDS,
            EllipsoidParams::SHAPE => EllipsoidParams::FIELDS,
            CapsuleParams::SHAPE => CapsuleParams::FIELDS,
            TorusParams::SHAPE => TorusParams::FIELDS,
            SuperquadricParams::SHAPE => SuperquadricParams::FIELDS,
            MugParams::SHAPE => MugParams::FIELDS,
            BottleParams::SHAPE => BottleParams::FIELDS,
            LBracketParams::SHAPE => LBracketParams::FIELDS,
            ScrewdriverParams::SHAPE => ScrewdriverParams::FIELDS,
            DumbbellParams::SHAPE => DumbbellParams::FIELDS,
            UBlockParams::SHAPE => UBlockParams::FIELDS,
            CrossParams::SHAPE => CrossParams::FIELDS,
            StarParams::SHAPE => StarParams::FIELDS,
            RandomParams::SHAPE => RandomParams::FIELDS,
            _ => return None,
        })
    }

    /// Shape `name` with its defaults overridden by `params`, validated.
    ///
    /// Fails with [`GeometryError::InvalidInput`] on an unknown shape (listing
    /// the valid names), an unknown parameter (listing the shape's
    /// parameters), a non-integer resolution, or impossible sizes (non-positive,
    /// outside 1 mm..1 m, an inner radius not below the outer one, ...).
    pub fn from_name_and_params(name: &str, params: &[(String, f64)]) -> Result<ShapeSpec> {
        let params = params.iter().map(|(n, v)| (n.as_str(), v));
        Ok(match name {
            BoxParams::SHAPE => with_params!(Box, BoxParams, params),
            CylinderParams::SHAPE => with_params!(Cylinder, CylinderParams, params),
            SphereParams::SHAPE => with_params!(Sphere, SphereParams, params),
            EllipsoidParams::SHAPE => with_params!(Ellipsoid, EllipsoidParams, params),
            CapsuleParams::SHAPE => with_params!(Capsule, CapsuleParams, params),
            TorusParams::SHAPE => with_params!(Torus, TorusParams, params),
            SuperquadricParams::SHAPE => with_params!(Superquadric, SuperquadricParams, params),
            MugParams::SHAPE => with_params!(Mug, MugParams, params),
            BottleParams::SHAPE => with_params!(Bottle, BottleParams, params),
            LBracketParams::SHAPE => with_params!(LBracket, LBracketParams, params),
            ScrewdriverParams::SHAPE => with_params!(Screwdriver, ScrewdriverParams, params),
            DumbbellParams::SHAPE => with_params!(Dumbbell, DumbbellParams, params),
            UBlockParams::SHAPE => with_params!(UBlock, UBlockParams, params),
            CrossParams::SHAPE => with_params!(Cross, CrossParams, params),
            StarParams::SHAPE => with_params!(Star, StarParams, params),
            RandomParams::SHAPE => with_params!(Random, RandomParams, params),
            _ => {
                return Err(GeometryError::invalid(format!(
                    "unknown shape '{name}'; valid shapes: {}",
                    NAMES.join(", ")
                )));
            }
        })
    }

    /// Checks the parameters without building the mesh.
    pub fn validate(&self) -> Result<()> {
        match self {
            Self::Box(p) => p.validate(),
            Self::Cylinder(p) => p.validate(),
            Self::Sphere(p) => p.validate(),
            Self::Ellipsoid(p) => p.validate(),
            Self::Capsule(p) => p.validate(),
            Self::Torus(p) => p.validate(),
            Self::Superquadric(p) => p.validate(),
            Self::Mug(p) => p.validate(),
            Self::Bottle(p) => p.validate(),
            Self::LBracket(p) => p.validate(),
            Self::Screwdriver(p) => p.validate(),
            Self::Dumbbell(p) => p.validate(),
            Self::UBlock(p) => p.validate(),
            Self::Cross(p) => p.validate(),
            Self::Star(p) => p.validate(),
            Self::Random(p) => p.validate(),
        }
    }

    /// The closed, outward-wound mesh of this shape, centred at its
    /// bounding-box centre (metres).
    pub fn mesh(&self) -> Result<Mesh> {
        match self {
            Self::Box(p) => cuboid(p),
            Self::Cylinder(p) => cylinder(p),
            Self::Sphere(p) => sphere(p),
            Self::Ellipsoid(p) => ellipsoid(p),
            Self::Capsule(p) => capsule(p),
            Self::Torus(p) => torus(p),
            Self::Superquadric(p) => superquadric(p),
            Self::Mug(p) => mug(p),
            Self::Bottle(p) => bottle(p),
            Self::LBracket(p) => l_bracket(p),
            Self::Screwdriver(p) => screwdriver(p),
            Self::Dumbbell(p) => dumbbell(p),
            Self::UBlock(p) => u_block(p),
            Self::Cross(p) => cross(p),
            Self::Star(p) => star(p),
            Self::Random(p) => super::irregular::random_object(p),
        }
    }
}

/// Ten named, varied objects at thesis-like sizes (2-25 cm) for grasp
/// benchmarks: convex and concave, round and flat, thin and bulky.
pub fn benchmark_objects() -> Vec<(String, ShapeSpec)> {
    let list = [
        ("soup_can", ShapeSpec::Cylinder(CylinderParams { radius: 0.034, height: 0.102, segments: 48 })),
        ("tennis_ball", ShapeSpec::Sphere(SphereParams { radius: 0.033, ..Default::default() })),
        ("cracker_box", ShapeSpec::Box(BoxParams { x: 0.06, y: 0.158, z: 0.21 })),
        ("mug", ShapeSpec::Mug(MugParams::default())),
        ("bottle", ShapeSpec::Bottle(BottleParams::default())),
        ("screwdriver", ShapeSpec::Screwdriver(ScrewdriverParams::default())),
        ("l_bracket", ShapeSpec::LBracket(LBracketParams::default())),
        (
            "donut",
            ShapeSpec::Torus(TorusParams { major_radius: 0.035, minor_radius: 0.015, ..Default::default() }),
        ),
        ("rounded_block", ShapeSpec::Superquadric(SuperquadricParams::default())),
        ("dumbbell", ShapeSpec::Dumbbell(DumbbellParams::default())),
        ("staple", ShapeSpec::UBlock(UBlockParams::default())),
        ("star", ShapeSpec::Star(StarParams::default())),
    ];
    list.into_iter().map(|(n, s)| (n.to_string(), s)).collect()
}
