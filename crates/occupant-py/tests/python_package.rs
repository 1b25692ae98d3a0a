//! The Python package, built and tested from the repository's own files inside
//! `cargo test`: a venv under target/ with `crates/occupant-py/requirements.txt`
//! (exact versions; kept between runs, rebuilt when the file changes), the extension
//! built into it by `maturin develop` (in this build's target folder and profile, so
//! only the PyO3 crates and this one are compiled again), then pytest on
//! `crates/occupant-py/tests/python/`, which compares the package with the `occupant`
//! binary (built here if this test runs alone) bit for bit and runs a study on a
//! `dask.distributed` LocalCluster. Fails with pytest's output.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// This build's profile folder (`target/debug` or `target/release`) and whether it is
/// a release build: the test executable lives in its `deps/`.
fn profile_dir() -> (PathBuf, bool) {
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().and_then(Path::parent).unwrap().to_path_buf();
    let release = dir.file_name().is_some_and(|n| n == "release");
    (dir, release)
}

fn run(what: &str, cmd: &mut Command) -> String {
    let started = Instant::now();
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("{what}: cannot start: {e}"));
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{what} failed:\n{text}");
    eprintln!("{what}: {:.1} s", started.elapsed().as_secs_f64());
    text
}

/// The venv with the pinned requirements (made once per requirements file).
fn venv() -> PathBuf {
    let req = root().join("crates/occupant-py/requirements.txt");
    let venv = Path::new(env!("CARGO_TARGET_TMPDIR")).join("py-venv");
    let stamp = venv.join("requirements.txt");
    let wanted = std::fs::read_to_string(&req).unwrap();
    if std::fs::read_to_string(&stamp).ok().as_deref() != Some(wanted.as_str()) {
        let _ = std::fs::remove_dir_all(&venv);
        run(
            "python3 -m venv",
            Command::new("python3").args(["-m", "venv"]).arg(&venv),
        );
        run(
            "pip install -r crates/occupant-py/requirements.txt",
            Command::new(venv.join("bin/pip"))
                .args(["install", "--disable-pip-version-check", "-q", "-r"])
                .arg(&req),
        );
        std::fs::write(&stamp, wanted).unwrap();
    }
    venv
}

#[test]
fn python_package_builds_and_its_tests_pass() {
    let venv = venv();
    let (profile, release) = profile_dir();
    let target = profile.parent().unwrap().to_path_buf();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let release_flag: &[&str] = if release { &["--release"] } else { &[] };
    // The binary the tests compare with (already built under `cargo test --workspace`).
    run(
        "cargo build --bin occupant",
        Command::new(&cargo)
            .args([
                "build",
                "--locked",
                "-p",
                "occupant-runtime",
                "--bin",
                "occupant",
            ])
            .args(release_flag)
            .env("CARGO_TARGET_DIR", &target)
            .current_dir(root()),
    );
    let path = format!(
        "{}:{}",
        venv.join("bin").display(),
        std::env::var("PATH").unwrap_or_default()
    );
    run(
        "maturin develop",
        Command::new(venv.join("bin/maturin"))
            .args(["develop", "--locked", "-m", "crates/occupant-py/Cargo.toml"])
            .args(release_flag)
            .env("VIRTUAL_ENV", &venv)
            .env("PATH", &path)
            .env("CARGO", &cargo)
            .env("CARGO_TARGET_DIR", &target)
            .current_dir(root()),
    );
    let out = run(
        "pytest crates/occupant-py/tests/python",
        Command::new(venv.join("bin/python"))
            .args([
                "-m",
                "pytest",
                "-q",
                "-rfEs",
                "-s",
                "-p",
                "no:cacheprovider",
            ])
            .arg("crates/occupant-py/tests/python")
            .env("OCCUPANT_BIN", profile.join("occupant"))
            .env("OCCUPANT_REPO", root())
            .env("PATH", &path)
            .current_dir(root()),
    );
    eprintln!("{out}");
}
