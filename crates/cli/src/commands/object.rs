//! `dexplan object ...`: procedural objects at grasping scale.

use clap::{Args, Subcommand};
use dexplan_geometry::io::{self, MeshFormat, WriteOptions};
use dexplan_geometry::shapes::ShapeSpec;

use super::common::OutputFile;
use crate::failure::input_error;

/// Generate procedural objects (box, cylinder, mug, bottle, ...) as meshes.
#[derive(Debug, Args)]
pub(crate) struct ObjectArgs {
    #[command(subcommand)]
    command: ObjectCommand,
}

#[derive(Debug, Subcommand)]
enum ObjectCommand {
    /// List the shapes and their parameters.
    List,
    /// Generate one shape and write it as a mesh (OBJ, STL or PLY by extension).
    Gen(GenArgs),
}

#[derive(Debug, Args)]
struct GenArgs {
    /// Shape name (see `dexplan object list`).
    shape: String,
    /// Shape parameter NAME=VALUE in metres (or radians / exponents); repeatable.
    #[arg(long = "param", short = 'p', value_name = "NAME=VALUE")]
    params: Vec<String>,
    /// Seed of the `random` shape (the same as `--param seed=N`).
    #[arg(long)]
    seed: Option<u32>,
    #[command(flatten)]
    out: OutputFile,
}

pub(crate) fn run(args: ObjectArgs) -> anyhow::Result<()> {
    match args.command {
        ObjectCommand::List => {
            for name in ShapeSpec::names() {
                let params = ShapeSpec::param_names(name).unwrap_or(&[]);
                println!("{name:<14} {}", params.join(" "));
            }
            Ok(())
        }
        ObjectCommand::Gen(a) => generate(a),
    }
}

fn generate(a: GenArgs) -> anyhow::Result<()> {
    let mut params = a.params.iter().map(|p| parse_param(p)).collect::<anyhow::Result<Vec<_>>>()?;
    if let Some(seed) = a.seed {
        if a.shape != "random" {
            return Err(input_error(format!(
                "--seed: only the 'random' shape has a seed, not '{}'",
                a.shape
            )));
        }
        params.push(("seed".to_string(), f64::from(seed)));
    }
    let spec = ShapeSpec::from_name_and_params(&a.shape, &params)?;
    let mesh = spec.mesh()?;
    let format = MeshFormat::from_path(&a.out.out)?;
    a.out.check(&[])?;
    io::write_mesh_as(&a.out.out, &mesh, format, &WriteOptions::default())?;
    let e = mesh.aabb().map(|b| b.extent()).unwrap_or_default();
    eprintln!(
        "{}: {} vertices, {} triangles, extent {:.3} x {:.3} x {:.3} m -> {}",
        a.shape,
        mesh.num_vertices(),
        mesh.num_triangles(),
        e.x,
        e.y,
        e.z,
        a.out.out.display()
    );
    Ok(())
}

fn parse_param(text: &str) -> anyhow::Result<(String, f64)> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| input_error(format!("--param: expected NAME=VALUE, got {text:?}")))?;
    let value: f64 = value
        .trim()
        .parse()
        .map_err(|_| input_error(format!("--param {name}: {value:?} is not a number")))?;
    Ok((name.trim().to_string(), value))
}
