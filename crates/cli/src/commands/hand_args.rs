//! The hand arguments shared by every command that takes a hand or an arm
//! (`plan`, `verify`, `quality`, `hand ...`): a built-in name or a URDF path,
//! `--package-path` (repeatable, then `ROS_PACKAGE_PATH`) for `package://`
//! meshes, and `--sidecar` for grasp semantics kept outside `<stem>.toml`.
//! Loader warnings (ignored extension elements, unreadable visuals) go to stderr.

use std::path::{Path, PathBuf};

use clap::Args;
use dexplan_geometry::robot::sidecar::Sidecar;
use dexplan_geometry::robot::{HandModel, LoadOptions, RobotModel, builtin_hands};

use crate::failure::input_error;

/// How a hand's files are found (flattened into [`HandArg`] and the `hand` subcommands).
#[derive(Debug, Clone, Default, Args)]
pub(crate) struct HandFiles {
    /// Folder searched for `package://NAME/...` mesh paths (repeatable); NAME is a sub-folder,
    /// or the folder itself. The folders of ROS_PACKAGE_PATH are searched after these.
    #[arg(long = "package-path", value_name = "DIR")]
    pub(crate) package_paths: Vec<PathBuf>,
    /// Sidecar TOML with the hand's grasp semantics (default: `<stem>.toml` next to the URDF).
    #[arg(long, value_name = "TOML")]
    pub(crate) sidecar: Option<PathBuf>,
}

/// `--hand NAME|URDF` plus [`HandFiles`].
#[derive(Debug, Clone, Args)]
pub(crate) struct HandArg {
    /// Hand: a built-in name (see `dexplan hand list`, e.g. parallel-curved, zoo/flat-2f85) or a
    /// URDF path.
    #[arg(long)]
    pub(crate) hand: String,
    #[command(flatten)]
    pub(crate) files: HandFiles,
}

impl HandArg {
    /// Loads the hand (warnings on stderr).
    pub(crate) fn load(&self) -> anyhow::Result<HandModel> {
        load_hand(&self.hand, &self.files)
    }
}

impl HandFiles {
    /// The load options: `--package-path` folders, then those of `ROS_PACKAGE_PATH`.
    pub(crate) fn options(&self) -> LoadOptions {
        let mut package_paths = self.package_paths.clone();
        if let Some(env) = std::env::var_os("ROS_PACKAGE_PATH") {
            package_paths.extend(std::env::split_paths(&env).filter(|p| !p.as_os_str().is_empty()));
        }
        LoadOptions { package_paths, ..LoadOptions::default() }
    }
}

/// Loads a built-in hand or a URDF (+ sidecar); prints the loader's warnings on stderr.
pub(crate) fn load_hand(name: &str, files: &HandFiles) -> anyhow::Result<HandModel> {
    let hand = if builtin_hands().contains(&name) {
        match &files.sidecar {
            None => HandModel::builtin(name)?,
            Some(side) => HandModel::new(RobotModel::builtin(name)?, Some(&read_sidecar(side)?))?,
        }
    } else {
        let path = Path::new(name);
        if !path.is_file() {
            return Err(input_error(format!(
                "--hand {name}: neither a built-in hand ({}) nor an existing URDF file",
                builtin_hands().join(", ")
            )));
        }
        HandModel::from_urdf_file_with_sidecar(path, files.sidecar.as_deref(), &files.options())?
    };
    for w in hand.warnings() {
        eprintln!("warning: {w}");
    }
    Ok(hand)
}

fn read_sidecar(path: &Path) -> anyhow::Result<Sidecar> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| input_error(format!("{}: cannot read the sidecar: {e}", path.display())))?;
    Ok(Sidecar::parse(&text, &path.display().to_string())?)
}
