//! Output files: never overwrite what the user has without `--force`.

use std::path::Path;

use crate::failure::input_error;

/// Checks that `out` may be written: it must not exist unless `force`, and it
/// must not be one of the `inputs`.
pub(crate) fn check_writable(out: &Path, force: bool, inputs: &[&Path]) -> anyhow::Result<()> {
    for input in inputs {
        if same_file(out, input) {
            return Err(input_error(format!(
                "{}: output would overwrite the input file; choose another --out",
                out.display()
            )));
        }
    }
    if out.exists() && !force {
        return Err(input_error(format!("{}: file exists; pass --force to overwrite it", out.display())));
    }
    if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty() && !p.is_dir()) {
        return Err(input_error(format!("{}: folder {} does not exist", out.display(), parent.display())));
    }
    Ok(())
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}

/// Prints a JSON value to stdout, pretty.
pub(crate) fn print_json(value: &serde_json::Value) -> anyhow::Result<()> {
    println!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}
