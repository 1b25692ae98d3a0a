//! `cargo xtask`: project automation.
//!
//! - `cargo xtask gen --torso N` writes the kernel for N torso elements into
//!   `occupant-runtime` (and the kernel index); `cargo xtask gen` regenerates every
//!   checked-in kernel; `cargo xtask gen --check` fails if any checked-in file differs
//!   from what the generator makes now (CI runs it).
//! - `cargo xtask audit --torso N [--out FILE]` writes the Markdown audit report of the
//!   generated equations (default `target/audit/torso{N}.md`).
//!
//! Generation and checking share one function ([`codegen_files`]), so the check tests
//! exactly what generation writes. Files are written only when their bytes differ.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};

/// Torso counts whose kernels are always checked in.
const DEFAULT_TORSO: [usize; 5] = [1, 2, 3, 4, 5];

#[derive(Parser)]
#[command(name = "cargo xtask", about = "occupant project automation")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Generate kernels (or check that the checked-in ones are fresh).
    Gen {
        /// Torso counts to generate (repeatable); default: every checked-in kernel.
        #[arg(long = "torso", value_name = "N")]
        torso: Vec<usize>,
        /// Do not write; fail if any checked-in generated file is stale.
        #[arg(long)]
        check: bool,
    },
    /// Write the audit report (Markdown) of the generated equations for N torso elements.
    Audit {
        /// Torso count.
        #[arg(long = "torso", value_name = "N")]
        torso: usize,
        /// Output file (default: target/audit/torso{N}.md).
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
    },
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives one level below the workspace root")
        .to_path_buf()
}

/// Torso counts that have a kernel file checked in.
fn checked_in(root: &Path) -> Vec<usize> {
    let dir = root.join("crates/occupant-runtime/src/kernels");
    let mut ns: Vec<usize> = std::fs::read_dir(&dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .filter_map(|e| {
                    let name = e.file_name().into_string().ok()?;
                    name.strip_prefix("torso")?
                        .strip_suffix(".rs")?
                        .parse()
                        .ok()
                })
                .collect()
        })
        .unwrap_or_default();
    ns.sort_unstable();
    ns
}

/// Every generated file for the kernels `ns`: (path relative to the root, contents).
pub fn codegen_files(ns: &[usize]) -> Result<Vec<(String, String)>, String> {
    let mut out = Vec::new();
    for &n in ns {
        if n == 0 {
            return Err("--torso: the model needs at least one torso element (got 0)".into());
        }
        let t0 = Instant::now();
        let k = occupant_gen::generate(n).map_err(|e| format!("generating n = {n}: {e}"))?;
        let dynamics = k
            .ops
            .iter()
            .find(|o| o.0 == "dynamics")
            .map(|o| o.2.total())
            .unwrap_or(0);
        eprintln!(
            "  n = {n}: {} ({} KiB, G + f_free {dynamics} ops, {:.0} ms)",
            k.path,
            k.contents.len() / 1024,
            t0.elapsed().as_secs_f64() * 1e3
        );
        out.push((k.path, k.contents));
    }
    let index = occupant_gen::kernels_mod(ns).map_err(|e| format!("kernel index: {e}"))?;
    out.push((occupant_gen::KERNELS_MOD_PATH.to_owned(), index));
    Ok(out)
}

fn generate(torso: &[usize], check: bool) -> Result<(), String> {
    let root = workspace_root();
    let mut ns = checked_in(&root);
    ns.extend(DEFAULT_TORSO);
    if !check {
        ns.extend(torso);
    }
    ns.sort_unstable();
    ns.dedup();
    let targets: Vec<usize> = if torso.is_empty() || check {
        ns.clone()
    } else {
        torso.to_vec()
    };
    let files = codegen_files(&ns)?;
    let mut stale = Vec::new();
    for (rel, contents) in files {
        let is_target = targets.iter().any(|n| rel == occupant_gen::kernel_path(*n))
            || rel == occupant_gen::KERNELS_MOD_PATH;
        if !is_target {
            continue;
        }
        let path = root.join(&rel);
        let current = std::fs::read_to_string(&path).ok();
        if current.as_deref() == Some(contents.as_str()) {
            continue;
        }
        if check {
            stale.push(rel);
        } else {
            if let Some(dir) = path.parent() {
                std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
            }
            std::fs::write(&path, contents).map_err(|e| format!("{}: {e}", path.display()))?;
            eprintln!("wrote {rel}");
        }
    }
    if stale.is_empty() {
        if check {
            eprintln!("generated files are fresh");
        }
        Ok(())
    } else {
        Err(format!(
            "generated files are stale: {}\nregenerate them with `cargo xtask gen` and commit the result",
            stale.join(", ")
        ))
    }
}

fn audit(n: usize, out: Option<PathBuf>) -> Result<(), String> {
    if n == 0 {
        return Err("--torso: the model needs at least one torso element (got 0)".into());
    }
    let model = occupant_gen::Model::new(n);
    let report =
        occupant_gen::audit::report(&model).map_err(|e| format!("audit of n = {n}: {e}"))?;
    let path = out.unwrap_or_else(|| workspace_root().join(format!("target/audit/torso{n}.md")));
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    std::fs::write(&path, report).map_err(|e| format!("{}: {e}", path.display()))?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Gen { torso, check } => generate(&torso, check),
        Command::Audit { torso, out } => audit(torso, out),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The freshness check as a test, so `cargo test` alone also catches stale kernels.
    #[test]
    fn checked_in_kernels_are_fresh() {
        let root = workspace_root();
        let ns = checked_in(&root);
        for n in DEFAULT_TORSO {
            assert!(
                ns.contains(&n),
                "kernel for n = {n} is not checked in: run `cargo xtask gen`"
            );
        }
        for (rel, contents) in codegen_files(&ns).expect("generation succeeds") {
            let current = std::fs::read_to_string(root.join(&rel)).unwrap_or_default();
            assert!(
                current == contents,
                "{rel} is stale: run `cargo xtask gen` and commit"
            );
        }
    }
}
