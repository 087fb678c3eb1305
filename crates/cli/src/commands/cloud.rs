//! `dexplan cloud ...`: inspect, convert and process point clouds.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Args, Subcommand, ValueEnum};
use dexplan_geometry::PointCloud;
use dexplan_geometry::cluster::dbscan;
use dexplan_geometry::io::{self, CloudFormat, MeshFormat};
use dexplan_geometry::process::{
    NormalOrientation, RansacSettings, estimate_normals, segment_plane, statistical_outlier_removal,
    voxel_downsample,
};
use serde_json::json;

use super::common::{InputCloud, OutputFile, parse_point3};
use crate::output::print_json;
use crate::progress::Progress;

/// Inspect, convert and process point clouds (PLY, PCD, XYZ, CSV; meshes read as their vertices).
#[derive(Debug, Args)]
pub(crate) struct CloudArgs {
    #[command(subcommand)]
    command: CloudCommand,
}

#[derive(Debug, Subcommand)]
enum CloudCommand {
    /// Print size, bounds, normals and a unit check of a cloud.
    Info(InfoArgs),
    /// Convert between cloud formats (format chosen by extension).
    Convert(ConvertArgs),
    /// Sample a mesh surface (OBJ, STL, PLY) into a cloud with normals.
    Sample(SampleArgs),
    /// Estimate normals by k-nearest-neighbour PCA.
    Normals(NormalsArgs),
    /// Voxel-grid downsampling (optionally with statistical outlier removal).
    Downsample(DownsampleArgs),
    /// Remove the dominant plane (table) by RANSAC and split the rest into objects by DBSCAN.
    Segment(SegmentArgs),
}

pub(crate) fn run(args: CloudArgs) -> anyhow::Result<()> {
    match args.command {
        CloudCommand::Info(a) => info(a),
        CloudCommand::Convert(a) => convert(a),
        CloudCommand::Sample(a) => sample(a),
        CloudCommand::Normals(a) => normals(a),
        CloudCommand::Downsample(a) => downsample(a),
        CloudCommand::Segment(a) => segment(a),
    }
}

#[derive(Debug, Args)]
struct InfoArgs {
    #[command(flatten)]
    input: InputCloud,
    /// Print machine-readable JSON instead of text.
    #[arg(long)]
    json: bool,
}

fn info(a: InfoArgs) -> anyhow::Result<()> {
    let cloud = a.input.load()?;
    let summary = super::common::cloud_summary(&cloud);
    if a.json {
        let mut value = summary;
        value["file"] = json!(a.input.path.display().to_string());
        return print_json(&value);
    }
    println!("file:     {}", a.input.path.display());
    println!("points:   {}", cloud.len());
    println!("normals:  {}", if cloud.has_normals() { "yes" } else { "no" });
    if let Some(b) = cloud.aabb() {
        let e = b.extent();
        println!("min:      [{:.6}, {:.6}, {:.6}]", b.min.x, b.min.y, b.min.z);
        println!("max:      [{:.6}, {:.6}, {:.6}]", b.max.x, b.max.y, b.max.z);
        println!("extent:   [{:.6}, {:.6}, {:.6}] m", e.x, e.y, e.z);
    }
    if let Some(hint) = super::common::unit_hint(&cloud) {
        println!("warning:  {hint}");
    }
    Ok(())
}

#[derive(Debug, Args)]
struct ConvertArgs {
    #[command(flatten)]
    input: InputCloud,
    #[command(flatten)]
    out: OutputFile,
    /// Output format; default from the output extension.
    #[arg(long, value_enum)]
    to: Option<FormatArg>,
    /// Write text (ASCII) instead of binary where the format has both.
    #[arg(long)]
    ascii: bool,
    /// Multiply coordinates by this factor (e.g. 0.001 for millimetres to metres).
    #[arg(long, default_value_t = 1.0)]
    scale: f64,
}

/// Cloud file formats for `--format` / `--to`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub(crate) enum FormatArg {
    /// Stanford PLY.
    Ply,
    /// PCL's PCD.
    Pcd,
    /// x y z [nx ny nz] text lines.
    Xyz,
    /// Comma-separated values.
    Csv,
}

impl FormatArg {
    pub(crate) fn format(self) -> CloudFormat {
        match self {
            FormatArg::Ply => CloudFormat::Ply,
            FormatArg::Pcd => CloudFormat::Pcd,
            FormatArg::Xyz => CloudFormat::Xyz,
            FormatArg::Csv => CloudFormat::Csv,
        }
    }
}

fn convert(a: ConvertArgs) -> anyhow::Result<()> {
    let cloud = a.input.load()?;
    let cloud = if a.scale == 1.0 { cloud } else { cloud.scaled(a.scale)? };
    let format = match a.to {
        Some(f) => f.format(),
        None => CloudFormat::from_path(&a.out.out)?,
    };
    a.out.write_cloud(&cloud, format, a.ascii, &[&a.input.path])?;
    eprintln!("wrote {} points to {}", cloud.len(), a.out.out.display());
    Ok(())
}

#[derive(Debug, Args)]
struct SampleArgs {
    /// Mesh file (OBJ, STL or PLY with faces).
    mesh: PathBuf,
    #[command(flatten)]
    out: OutputFile,
    /// Number of points.
    #[arg(long, short = 'n', default_value_t = 5000)]
    points: usize,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

fn sample(a: SampleArgs) -> anyhow::Result<()> {
    let mesh = read_mesh(&a.mesh)?;
    let cloud = mesh.sample_surface(a.points, a.seed).with_context(|| a.mesh.display().to_string())?;
    a.out.write_cloud_by_extension(&cloud, &[&a.mesh])?;
    eprintln!(
        "sampled {} points from {} triangles into {}",
        cloud.len(),
        mesh.num_triangles(),
        a.out.out.display()
    );
    Ok(())
}

pub(crate) fn read_mesh(path: &Path) -> anyhow::Result<dexplan_geometry::Mesh> {
    MeshFormat::from_path(path)?;
    Ok(io::read_mesh(path)?)
}

#[derive(Debug, Args)]
struct NormalsArgs {
    #[command(flatten)]
    input: InputCloud,
    #[command(flatten)]
    out: OutputFile,
    /// Neighbours used per point.
    #[arg(long, short = 'k', default_value_t = 15)]
    k: usize,
    /// Orientation: `outward` (closed objects), `none`, or a viewpoint `x,y,z` (e.g. the camera position).
    #[arg(long, default_value = "outward")]
    orient: String,
}

fn normals(a: NormalsArgs) -> anyhow::Result<()> {
    let orientation = match a.orient.as_str() {
        "outward" => NormalOrientation::Outward,
        "none" => NormalOrientation::None,
        other => NormalOrientation::TowardViewpoint(parse_point3(other, "--orient")?),
    };
    let cloud = a.input.load()?;
    let progress = Progress::spinner("estimating normals");
    let with_normals =
        estimate_normals(&cloud, a.k, orientation).context(a.input.path.display().to_string())?;
    progress.finish();
    a.out.write_cloud_by_extension(&with_normals, &[&a.input.path])?;
    eprintln!("estimated {} normals into {}", with_normals.len(), a.out.out.display());
    Ok(())
}

#[derive(Debug, Args)]
struct DownsampleArgs {
    #[command(flatten)]
    input: InputCloud,
    #[command(flatten)]
    out: OutputFile,
    /// Voxel edge length (m).
    #[arg(long, default_value_t = 0.005)]
    voxel: f64,
    /// Also remove statistical outliers: points whose mean distance to their k neighbours exceeds
    /// mean + RATIO * std (given as k,RATIO, e.g. 20,2.0).
    #[arg(long, value_name = "K,RATIO")]
    remove_outliers: Option<String>,
}

fn downsample(a: DownsampleArgs) -> anyhow::Result<()> {
    let cloud = a.input.load()?;
    let before = cloud.len();
    let outliers = a.remove_outliers.as_deref().map(parse_k_ratio).transpose()?;
    let progress = Progress::spinner("downsampling");
    let mut result = voxel_downsample(&cloud, a.voxel)?;
    if let Some((k, ratio)) = outliers {
        progress.set_label("removing outliers");
        result = statistical_outlier_removal(&result, k, ratio)?.0;
    }
    progress.finish();
    a.out.write_cloud_by_extension(&result, &[&a.input.path])?;
    eprintln!("{before} -> {} points into {}", result.len(), a.out.out.display());
    Ok(())
}

fn parse_k_ratio(spec: &str) -> anyhow::Result<(usize, f64)> {
    let bad = || {
        crate::failure::input_error(format!("--remove-outliers: expected K,RATIO like 20,2.0, got {spec:?}"))
    };
    let (k, r) = spec.split_once(',').ok_or_else(bad)?;
    Ok((k.trim().parse().map_err(|_| bad())?, r.trim().parse().map_err(|_| bad())?))
}

#[derive(Debug, Args)]
struct SegmentArgs {
    #[command(flatten)]
    input: InputCloud,
    /// Where to write the points that are not on the plane (the objects).
    #[command(flatten)]
    out: OutputFile,
    /// Also write the plane (table) points here.
    #[arg(long)]
    plane_out: Option<PathBuf>,
    /// Maximum distance (m) of a plane inlier.
    #[arg(long, default_value_t = 0.005)]
    distance: f64,
    /// RANSAC iterations at most.
    #[arg(long, default_value_t = 1000)]
    iterations: usize,
    /// Split the objects into clusters by DBSCAN with this neighbourhood radius (m);
    /// each cluster is written as <out-stem>-<i>.<ext>.
    #[arg(long)]
    cluster_eps: Option<f64>,
    /// DBSCAN: minimum neighbours of a core point.
    #[arg(long, default_value_t = 10)]
    min_points: usize,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

fn segment(a: SegmentArgs) -> anyhow::Result<()> {
    let cloud = a.input.load()?;
    let settings = RansacSettings {
        distance_threshold: a.distance,
        max_iterations: a.iterations,
        seed: a.seed,
        ..RansacSettings::default()
    };
    let progress = Progress::spinner("segmenting the plane");
    let seg = segment_plane(&cloud, &settings).context(a.input.path.display().to_string())?;
    progress.finish();
    let n = seg.plane.normal;
    eprintln!(
        "plane: normal [{:.4}, {:.4}, {:.4}], offset {:.4} m, {} inliers; {} points remain",
        n.x,
        n.y,
        n.z,
        seg.plane.offset,
        seg.inliers.len(),
        seg.rest.len()
    );
    if let Some(plane_out) = &a.plane_out {
        OutputFile { out: plane_out.clone(), force: a.out.force }
            .write_cloud_by_extension(&seg.plane_cloud, &[&a.input.path])?;
    }
    match a.cluster_eps {
        None => a.out.write_cloud_by_extension(&seg.rest, &[&a.input.path])?,
        Some(eps) => write_clusters(&seg.rest, eps, a.min_points, &a.out, &a.input.path)?,
    }
    Ok(())
}

fn write_clusters(
    rest: &PointCloud,
    eps: f64,
    min_points: usize,
    out: &OutputFile,
    input: &Path,
) -> anyhow::Result<()> {
    let clusters = dbscan(rest, eps, min_points)?;
    let stem = out.out.file_stem().and_then(|s| s.to_str()).unwrap_or("cluster");
    let ext = out.out.extension().and_then(|s| s.to_str()).unwrap_or("ply");
    for c in 0..clusters.num_clusters {
        let path = out.out.with_file_name(format!("{stem}-{c}.{ext}"));
        let part = rest.select(&clusters.members(c))?;
        OutputFile { out: path.clone(), force: out.force }.write_cloud_by_extension(&part, &[input])?;
        eprintln!("cluster {c}: {} points -> {}", part.len(), path.display());
    }
    eprintln!("{} clusters, {} noise points", clusters.num_clusters, clusters.noise_count());
    Ok(())
}
