//! `cargo xtask`: project automation.
//!
//! - `cargo xtask gen --torso N` generates and writes only the kernel for N torso
//!   elements into `occupant-runtime`, with its identity-only twin (`kernels/identity/`,
//!   the same kernel without reference orientations, which runs until a body is
//!   re-anchored), and the two kernel indexes, which list every checked-in kernel;
//!   `cargo xtask gen` regenerates every checked-in kernel; `cargo xtask gen --check`
//!   generates each of them once and fails if any checked-in file differs from it (CI
//!   runs it).
//! - `cargo xtask audit --torso N [--out FILE]` writes the Markdown audit report of the
//!   generated equations (default `target/audit/torso{N}.md`).
//!
//! xtask owns the output paths (`occupant-gen` returns contents only). Generation and
//! checking make each file by the same functions ([`codegen_files`] for the test), so
//! the check tests exactly what generation writes. Files are written only when their
//! bytes differ.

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
        /// Torso counts to generate (repeatable), each with its identity-only twin;
        /// default: every checked-in kernel. With `--check`, the checked-in kernels to
        /// check.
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

/// Where the generated kernels live, relative to the workspace root.
const KERNELS_DIR: &str = "crates/occupant-runtime/src/kernels";

/// Path of the kernel for `n` torso elements, relative to the workspace root.
fn kernel_path(n: usize) -> String {
    format!("{KERNELS_DIR}/torso{n}.rs")
}

/// Path of the identity-only kernel for `n` torso elements.
fn identity_path(n: usize) -> String {
    format!("{KERNELS_DIR}/identity/torso{n}.rs")
}

/// Path of the generated kernel index, relative to the workspace root.
fn kernels_mod_path() -> String {
    format!("{KERNELS_DIR}/mod.rs")
}

/// Torso counts that have a kernel file checked in.
fn checked_in(root: &Path) -> Vec<usize> {
    let dir = root.join(KERNELS_DIR);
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

/// The kernel file for `n`: (path relative to the root, contents).
fn kernel_file(n: usize) -> Result<(String, String), String> {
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
    let path = kernel_path(n);
    eprintln!(
        "  n = {n}: {path} ({} KiB, G + f_free {dynamics} ops, {:.0} ms)",
        k.contents.len() / 1024,
        t0.elapsed().as_secs_f64() * 1e3
    );
    Ok((path, k.contents))
}

/// The identity-only kernel for `n`: (path relative to the root, contents).
fn identity_file(n: usize) -> Result<(String, String), String> {
    let t0 = Instant::now();
    let k = occupant_gen::generate_identity(n)
        .map_err(|e| format!("generating the identity-only n = {n}: {e}"))?;
    let path = identity_path(n);
    eprintln!(
        "  n = {n}, identity only: {path} ({} KiB, {:.0} ms)",
        k.contents.len() / 1024,
        t0.elapsed().as_secs_f64() * 1e3
    );
    Ok((path, k.contents))
}

/// The two kernel indexes listing the kernels `ns`: (path relative to the root,
/// contents).
fn index_files(ns: &[usize]) -> Result<[(String, String); 2], String> {
    let index = occupant_gen::kernels_mod(ns).map_err(|e| format!("kernel index: {e}"))?;
    let identity = occupant_gen::identity_kernels_mod(ns)
        .map_err(|e| format!("identity kernel index: {e}"))?;
    Ok([
        (kernels_mod_path(), index),
        (format!("{KERNELS_DIR}/identity/mod.rs"), identity),
    ])
}

/// The generated files for the kernels `ns` (each generated once, with its
/// identity-only twin) and the indexes listing `index`: (path relative to the root,
/// contents). The freshness test goes through it, as `generate` does file by file.
pub fn codegen_files(ns: &[usize], index: &[usize]) -> Result<Vec<(String, String)>, String> {
    let mut out = Vec::new();
    for &n in ns {
        out.push(kernel_file(n)?);
        out.push(identity_file(n)?);
    }
    out.extend(index_files(index)?);
    Ok(out)
}

/// Write `contents` to `rel` unless the file already holds exactly these bytes; with
/// `check`, record it as stale instead of writing.
fn sync(
    root: &Path,
    rel: &str,
    contents: &str,
    check: bool,
    stale: &mut Vec<String>,
) -> Result<(), String> {
    let path = root.join(rel);
    if std::fs::read_to_string(&path).ok().as_deref() == Some(contents) {
        return Ok(());
    }
    if check {
        stale.push(rel.to_owned());
        return Ok(());
    }
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    std::fs::write(&path, contents).map_err(|e| format!("{}: {e}", path.display()))?;
    eprintln!("wrote {rel}");
    Ok(())
}

/// `cargo xtask gen`: the kernels `torso` (default: every checked-in one) and the
/// index of every kernel that is or will be checked in, each generated once and
/// written (or, with `check`, compared) as soon as it is made.
fn generate(torso: &[usize], check: bool) -> Result<(), String> {
    let root = workspace_root();
    let mut listed = checked_in(&root);
    listed.extend(DEFAULT_TORSO);
    if !check {
        listed.extend(torso);
    }
    listed.sort_unstable();
    listed.dedup();
    let mut targets: Vec<usize> = if torso.is_empty() {
        listed.clone()
    } else {
        torso.to_vec()
    };
    targets.sort_unstable();
    targets.dedup();
    if check && let Some(n) = targets.iter().find(|n| !listed.contains(n)) {
        return Err(format!(
            "--check --torso {n}: no kernel for n = {n} is checked in"
        ));
    }
    let mut stale = Vec::new();
    for &n in &targets {
        for (rel, contents) in [kernel_file(n)?, identity_file(n)?] {
            sync(&root, &rel, &contents, check, &mut stale)?;
        }
    }
    for (rel, contents) in index_files(&listed)? {
        sync(&root, &rel, &contents, check, &mut stale)?;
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
        for (rel, contents) in codegen_files(&ns, &ns).expect("generation succeeds") {
            let current = std::fs::read_to_string(root.join(&rel)).unwrap_or_default();
            assert!(
                current == contents,
                "{rel} is stale: run `cargo xtask gen` and commit"
            );
        }
    }
}
