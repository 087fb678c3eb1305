//! Procedural objects at grasping scale (2-25 cm): primitives (box,
//! cylinder, sphere, ellipsoid, capsule, torus, superquadric), everyday
//! objects (mug, bottle, L-bracket, screwdriver), toys with concavities
//! (dumbbell, U-block, cross, star) and seeded irregular objects ([`irregular`]).
//!
//! The thesis evaluates its planners on sets of household objects and tools
//! (ch. 2 Figs. 2.6-2.7, ch. 5 Fig. 5.6, ch. 6 Fig. 6.8); these generators give
//! reproducible stand-ins of similar size and variety without shipping
//! meshes. Every mesh is closed and outward-wound (each edge shared by exactly
//! two triangles with opposite orientation, positive `signed_volume`), built
//! from three generic tools in [`builders`]: ring grids (parametric surfaces,
//! surfaces of revolution, swept tubes), and polygon extrusion with
//! ear-clipping triangulation. [`ShapeSpec`] names every shape and its
//! parameters for files and the command line.

pub mod builders;
pub mod irregular;
mod objects;
mod params;
mod primitives;
mod spec;

pub use builders::{
    MAX_RESOLUTION, RowClosure, extrude, parametric_periodic, parametric_with_poles, revolve, ring_grid,
    swept_tube, triangulate_polygon,
};
pub use irregular::{random_family, random_object, random_set};
pub use objects::{bottle, cross, dumbbell, l_bracket, mug, screwdriver, star, u_block};
pub use params::*;
pub use primitives::{capsule, cuboid, cylinder, ellipsoid, sphere, superquadric, torus};
pub use spec::{ShapeSpec, benchmark_objects};
