//! `dexplan scan`: a simulated depth camera turns a mesh into a single-view partial cloud.

use std::path::PathBuf;

use clap::Args;
use dexplan_geometry::camera::{DepthCamera, DepthNoise, Intrinsics, look_at};
use dexplan_geometry::{Mesh, PointCloud};
use nalgebra::{Point3, Vector3};

use super::cloud::read_mesh;
use super::common::{OutputFile, parse_point3};
use crate::failure::input_error;

/// Render a mesh with a simulated pinhole depth camera (z-buffer + Gaussian depth noise).
#[derive(Debug, Args)]
pub(crate) struct ScanArgs {
    /// Mesh file (OBJ, STL, PLY).
    mesh: PathBuf,
    #[command(flatten)]
    out: OutputFile,
    #[command(flatten)]
    camera: CameraArgs,
    /// Also write the depth image as a 16-bit PNG in millimetres (0 = no return).
    #[arg(long)]
    depth_png: Option<PathBuf>,
    /// Also write the depth image as a jet-coloured PNG.
    #[arg(long)]
    jet_png: Option<PathBuf>,
    /// Random seed of the depth noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

/// Camera placement, intrinsics and noise.
#[derive(Debug, Args)]
pub(crate) struct CameraArgs {
    /// Camera position x,y,z (m); default: 0.45 m from the object's centre, 35 degrees above it.
    #[arg(long)]
    eye: Option<String>,
    /// Point looked at x,y,z (m); default: the object's bounding-box centre.
    #[arg(long)]
    target: Option<String>,
    /// Image width in pixels.
    #[arg(long, default_value_t = 640)]
    width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 480)]
    height: u32,
    /// Horizontal field of view in degrees.
    #[arg(long, default_value_t = 60.0)]
    hfov: f64,
    /// Depth noise sigma = A + B z^2 (m), given as A,B; 0,0 for none.
    #[arg(long, default_value = "0.0005,0.001", value_name = "A,B")]
    noise: String,
}

/// Distance of the default viewpoint from the object's centre (m).
const DEFAULT_DISTANCE: f64 = 0.45;
/// Elevation of the default viewpoint (degrees).
const DEFAULT_ELEVATION_DEG: f64 = 35.0;

impl CameraArgs {
    /// The camera for `mesh` and the noise model.
    pub(crate) fn build(&self, mesh: &Mesh) -> anyhow::Result<(DepthCamera, DepthNoise)> {
        let bounds = mesh.aabb().ok_or_else(|| input_error("the mesh has no vertices"))?;
        let target = match &self.target {
            Some(t) => parse_point3(t, "--target")?,
            None => bounds.center(),
        };
        let eye = match &self.eye {
            Some(e) => parse_point3(e, "--eye")?,
            None => {
                let el = DEFAULT_ELEVATION_DEG.to_radians();
                target + Vector3::new(el.cos(), 0.0, el.sin()) * (DEFAULT_DISTANCE + bounds.diagonal() / 2.0)
            }
        };
        let world_from_camera = look_at(eye, target, Vector3::z())?;
        let intrinsics = Intrinsics::from_hfov(self.width, self.height, self.hfov.to_radians())?;
        let camera = DepthCamera::new(intrinsics, world_from_camera)?;
        let noise = parse_noise(&self.noise)?;
        Ok((camera, noise))
    }
}

fn parse_noise(text: &str) -> anyhow::Result<DepthNoise> {
    let p = parse_point3(&format!("{text},0"), "--noise")
        .map_err(|_| input_error(format!("--noise: expected A,B (metres), got {text:?}")))?;
    Ok(DepthNoise { sigma_base: p.x, sigma_quadratic: p.y })
}

pub(crate) fn run(a: ScanArgs) -> anyhow::Result<()> {
    let mesh = read_mesh(&a.mesh)?;
    a.out.check(&[&a.mesh])?;
    for extra in [&a.depth_png, &a.jet_png].into_iter().flatten() {
        OutputFile { out: extra.clone(), force: a.out.force }.check(&[&a.mesh])?;
    }
    let (camera, noise) = a.camera.build(&mesh)?;
    let image = camera.render_noisy(&mesh, &noise, a.seed)?;
    let cloud: PointCloud = image.to_cloud(camera.intrinsics(), camera.world_from_camera())?;
    if cloud.is_empty() {
        return Err(input_error(format!(
            "{}: the camera sees nothing of the mesh; check --eye/--target",
            a.mesh.display()
        )));
    }
    let eye: Point3<f64> = camera.world_from_camera().translation.vector.into();
    let cloud = dexplan_geometry::process::estimate_normals(
        &cloud,
        15,
        dexplan_geometry::process::NormalOrientation::TowardViewpoint(eye),
    )?;
    a.out.write_cloud_by_extension(&cloud, &[&a.mesh])?;
    if let Some(p) = &a.depth_png {
        image.write_png16(p, 1000.0)?;
    }
    if let Some(p) = &a.jet_png {
        image.write_png_jet(p)?;
    }
    eprintln!(
        "scanned {} points ({} valid pixels) into {}",
        cloud.len(),
        image.num_valid(),
        a.out.out.display()
    );
    Ok(())
}
