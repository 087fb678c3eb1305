//! Arguments and helpers shared by several commands.

use std::path::{Path, PathBuf};

use clap::Args;
use dexplan_geometry::PointCloud;
use dexplan_geometry::io::{self, CloudFormat, PcdEncoding, PlyEncoding, StlEncoding, WriteOptions};
use nalgebra::Point3;
use serde_json::{Value, json};

use super::cloud::FormatArg;
use crate::failure::input_error;
use crate::output::check_writable;

/// An input cloud file with an optional format override.
#[derive(Debug, Args)]
pub(crate) struct InputCloud {
    /// Input cloud (PLY, PCD, XYZ, CSV; OBJ/STL/PLY meshes give their vertices).
    pub(crate) path: PathBuf,
    /// Input format, when the extension does not tell.
    #[arg(long, value_enum)]
    pub(crate) format: Option<FormatArg>,
}

impl InputCloud {
    /// Reads the cloud; refuses an empty one.
    pub(crate) fn load(&self) -> anyhow::Result<PointCloud> {
        let cloud = match self.format {
            Some(f) => io::read_cloud_as(&self.path, f.format())?,
            None => io::read_cloud(&self.path)?,
        };
        if cloud.is_empty() {
            return Err(input_error(format!("{}: the cloud has no points", self.path.display())));
        }
        Ok(cloud)
    }
}

/// An output file: `--out PATH` and `--force`.
#[derive(Debug, Args)]
pub(crate) struct OutputFile {
    /// Output file; its extension chooses the format.
    #[arg(long, short = 'o')]
    pub(crate) out: PathBuf,
    /// Overwrite the output file if it exists.
    #[arg(long)]
    pub(crate) force: bool,
}

impl OutputFile {
    /// Writes `cloud` in `format` (binary unless `ascii`), after the overwrite checks.
    pub(crate) fn write_cloud(
        &self,
        cloud: &PointCloud,
        format: CloudFormat,
        ascii: bool,
        inputs: &[&Path],
    ) -> anyhow::Result<()> {
        check_writable(&self.out, self.force, inputs)?;
        let options = if ascii {
            WriteOptions {
                ply: PlyEncoding::Ascii,
                pcd: PcdEncoding::Ascii,
                stl: StlEncoding::Ascii,
                ..Default::default()
            }
        } else {
            WriteOptions::default()
        };
        io::write_cloud_as(&self.out, cloud, format, &options)?;
        Ok(())
    }

    /// Writes `cloud` in the format of the output's extension.
    pub(crate) fn write_cloud_by_extension(
        &self,
        cloud: &PointCloud,
        inputs: &[&Path],
    ) -> anyhow::Result<()> {
        let format = CloudFormat::from_path(&self.out)?;
        self.write_cloud(cloud, format, false, inputs)
    }

    /// Checks the output may be written (for writers other than clouds).
    pub(crate) fn check(&self, inputs: &[&Path]) -> anyhow::Result<()> {
        check_writable(&self.out, self.force, inputs)
    }
}

/// The median (upper one for an even count); `None` for no values.
/// Reads a settings TOML file (`None`: the defaults) and checks it with `validate`; errors name
/// the file (or "settings").
pub(crate) fn read_toml_settings<T, E: std::fmt::Display>(
    config: Option<&Path>,
    validate: impl Fn(&T) -> Result<(), E>,
) -> anyhow::Result<T>
where
    T: serde::de::DeserializeOwned + Default,
{
    let s = match config {
        Some(path) => {
            let named = |m: String| input_error(format!("{}: {m}", path.display()));
            let text = std::fs::read_to_string(path).map_err(|e| named(format!("cannot read: {e}")))?;
            toml::from_str::<T>(&text).map_err(|e| named(e.message().to_string()))?
        }
        None => T::default(),
    };
    validate(&s).map_err(|e| {
        input_error(format!("{}: {e}", config.map_or("settings".into(), |p| p.display().to_string())))
    })?;
    Ok(s)
}

pub(crate) fn median(v: &[f64]) -> Option<f64> {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    (!s.is_empty()).then(|| s[s.len() / 2])
}

/// Parses `x,y,z`.
pub(crate) fn parse_point3(text: &str, what: &str) -> anyhow::Result<Point3<f64>> {
    let values: Vec<f64> = text
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| input_error(format!("{what}: expected x,y,z numbers, got {text:?}")))?;
    match values[..] {
        [x, y, z] if values.iter().all(|v| v.is_finite()) => Ok(Point3::new(x, y, z)),
        _ => Err(input_error(format!("{what}: expected three finite numbers x,y,z, got {text:?}"))),
    }
}

/// A JSON summary of a cloud: counts, bounds, extent.
pub(crate) fn cloud_summary(cloud: &PointCloud) -> Value {
    let bounds = cloud.aabb().map(|b| {
        json!({
            "min": [b.min.x, b.min.y, b.min.z],
            "max": [b.max.x, b.max.y, b.max.z],
            "extent": [b.extent().x, b.extent().y, b.extent().z],
        })
    });
    json!({
        "schema": "dexplan.cloud-info/1",
        "points": cloud.len(),
        "normals": cloud.has_normals(),
        "bounds": bounds,
        "unit_warning": unit_hint(cloud),
    })
}

/// Largest object extent (m) that still looks like metres at grasping scale.
const MAX_PLAUSIBLE_EXTENT_M: f64 = 10.0;
/// Smallest.
const MIN_PLAUSIBLE_EXTENT_M: f64 = 0.001;

/// A warning when the cloud's size suggests it is not in metres.
pub(crate) fn unit_hint(cloud: &PointCloud) -> Option<String> {
    let extent = cloud.aabb()?.extent().max();
    if extent > MAX_PLAUSIBLE_EXTENT_M {
        Some(format!(
            "the cloud is {extent:.1} units wide; dexplan works in metres — if it is in millimetres, use --scale 0.001"
        ))
    } else if extent > 0.0 && extent < MIN_PLAUSIBLE_EXTENT_M {
        Some(format!("the cloud is only {extent:.2e} m wide; check its unit (see --scale)"))
    } else {
        None
    }
}

/// Reads a `dexplan.grasps/1` file; an unreadable or malformed file is an input error naming it.
pub(crate) fn read_grasp_file(path: &Path) -> anyhow::Result<dexplan_grasp::GraspFile> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| input_error(format!("{}: cannot read the grasps file: {e}", path.display())))?;
    Ok(dexplan_grasp::GraspFile::from_json(&text, &path.display().to_string())?)
}

/// [`read_grasp_file`], refusing a file whose grasps do not have `hand`'s DOF count.
pub(crate) fn read_grasp_file_for(
    path: &Path,
    hand: &dexplan_geometry::robot::HandModel,
) -> anyhow::Result<dexplan_grasp::GraspFile> {
    let file = read_grasp_file(path)?;
    check_grasp_dofs(&file, path, hand)?;
    Ok(file)
}

/// Refuses a grasps file (read from `path`) whose grasps do not have `hand`'s DOF count.
pub(crate) fn check_grasp_dofs(
    file: &dexplan_grasp::GraspFile,
    path: &Path,
    hand: &dexplan_geometry::robot::HandModel,
) -> anyhow::Result<()> {
    match file.grasps.iter().enumerate().find(|(_, g)| g.config.q.len() != hand.num_dofs()) {
        Some((i, g)) => Err(input_error(format!(
            "{}: grasp {i} has {} joint values but hand {} has {} DOFs",
            path.display(),
            g.config.q.len(),
            hand.name(),
            hand.num_dofs()
        ))),
        None => Ok(()),
    }
}
