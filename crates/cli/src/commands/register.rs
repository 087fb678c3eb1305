//! `dexplan register`: point-to-plane ICP of one cloud onto another (thesis eqs. 2.3-2.5).

use std::path::PathBuf;

use clap::Args;
use dexplan_geometry::process::{NormalOrientation, estimate_normals};
use dexplan_grasp::isf::{RegisterSettings, register};

use super::common::{InputCloud, OutputFile};
use crate::failure::input_error;

/// Align a source cloud to a target cloud by point-to-plane ICP.
#[derive(Debug, Args)]
pub(crate) struct RegisterArgs {
    /// Cloud to move.
    #[arg(long)]
    source: PathBuf,
    /// Fixed cloud (normals estimated when missing).
    #[arg(long)]
    target: PathBuf,
    /// Correspondences farther apart are outliers (m).
    #[arg(long, default_value_t = 0.05)]
    max_distance: f64,
    /// Maximum iterations.
    #[arg(long, default_value_t = 100)]
    iterations: usize,
    /// Write the aligned source cloud here.
    #[arg(long, short = 'o')]
    out: Option<PathBuf>,
    /// Overwrite the output file if it exists.
    #[arg(long)]
    force: bool,
}

pub(crate) fn run(a: RegisterArgs) -> anyhow::Result<()> {
    let out = a.out.as_ref().map(|p| OutputFile { out: p.clone(), force: a.force });
    if let Some(o) = &out {
        o.check(&[&a.source, &a.target])?;
    }
    let source = InputCloud { path: a.source.clone(), format: None }.load()?;
    let mut target = InputCloud { path: a.target.clone(), format: None }.load()?;
    if !target.has_normals() {
        eprintln!("note: target {} has no normals; estimating them (k = 15)", a.target.display());
        target = estimate_normals(&target, 15, NormalOrientation::Outward)
            .map_err(|e| input_error(format!("{}: estimating normals failed: {e}", a.target.display())))?;
    }
    let settings =
        RegisterSettings { max_distance: a.max_distance, max_iterations: a.iterations, ..Default::default() };
    let reg = register(&source, &target, &settings).map_err(|e| {
        if e.is_input_error() {
            input_error(format!("{} -> {}: {e}", a.source.display(), a.target.display()))
        } else {
            e.into()
        }
    })?;
    let t = reg.transform.translation.vector;
    let r = reg.transform.rotation.scaled_axis();
    println!("rmse:        {:.6} m", reg.rmse);
    println!("iterations:  {}", reg.iterations);
    println!("pairs:       {}", reg.pairs);
    println!("translation: [{:.6}, {:.6}, {:.6}] m", t.x, t.y, t.z);
    println!("rotation:    [{:.6}, {:.6}, {:.6}] (axis-angle, rad)", r.x, r.y, r.z);
    if let Some(o) = &out {
        let aligned = source.transformed(&reg.transform);
        o.write_cloud_by_extension(&aligned, &[&a.source, &a.target])?;
        eprintln!("wrote {}", o.out.display());
    }
    Ok(())
}
