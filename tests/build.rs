//! Compiles the SymPy-generated C reference (KanesMethod + cse, n = 3; see
//! `xtask/sympy/vom_sympy.py`) with `-O2`, so that `benches/dynamics.rs` can time it
//! side by side with the generated Rust kernel. The library itself does not use it.
//!
//! The bench calls the C through raw pointers to fixed-size arrays; its `// SAFETY:`
//! argument rests on the C touching only `q[0..18]`, `qd[0..18]`, `p[0..25]`,
//! `G[0..324]` and `f[0..18]`. That is checked here, on the source text, so that a
//! regenerated file (another n, another layout) fails the build instead of
//! reading or writing out of bounds.

use std::fs;

const SRC: &str = "../xtask/sympy/out/sympy_vom3.c";

/// Array name and its length as the bench passes it.
const BUFFERS: [(&str, usize); 5] = [("q", 18), ("qd", 18), ("p", 25), ("G", 324), ("f", 18)];

/// Every literal index `name[k]` in `src`, where `name` is a whole identifier.
fn indices(src: &str, name: &str) -> Vec<usize> {
    let pat = format!("{name}[");
    src.match_indices(&pat)
        .filter(|(at, _)| {
            let before = src[..*at].chars().next_back();
            !before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_')
        })
        .map(|(at, _)| {
            let rest = &src[at + pat.len()..];
            let end = rest.find(']').expect("unterminated index");
            rest[..end]
                .trim()
                .parse::<usize>()
                .unwrap_or_else(|_| panic!("{SRC}: non-literal index {name}[{}]", &rest[..end]))
        })
        .collect()
}

fn main() {
    println!("cargo::rerun-if-changed={SRC}");
    let src = fs::read_to_string(SRC).unwrap_or_else(|e| panic!("reading {SRC}: {e}"));
    assert!(
        src.contains(
            "void sympy_vom(const double *q, const double *qd, const double *p, double *G, double *f)"
        ),
        "{SRC}: the signature of sympy_vom changed; update benches/dynamics.rs"
    );
    assert!(
        src.contains("#define SYMPY_VOM_N 18") && src.contains("#define SYMPY_VOM_NP 25"),
        "{SRC}: not the n = 3 model (N = 18, 25 parameters)"
    );
    for (name, len) in BUFFERS {
        let max = indices(&src, name).into_iter().max();
        assert!(
            max.is_some_and(|m| m < len),
            "{SRC}: {name}[{max:?}] outside the {len} entries the bench passes"
        );
    }
    for word in ["static", "malloc", "extern"] {
        assert!(!src.contains(word), "{SRC}: unexpected `{word}`");
    }
    cc::Build::new()
        .file(SRC)
        .opt_level(2)
        .compile("sympy_vom3");
    pinocchio_anchor();
}

/// Pinocchio's ABA for `benches/dynamics.rs` (`pinocchio_aba/*`), compiled only when
/// `OCCUPANT_PINOCCHIO_PREFIX` names a Pinocchio install (the cmeel prefix that
/// `xtask/pinocchio/run.sh --bench` sets up from PyPI), with the flags of the
/// stand-alone anchor (`-O3 -march=native`); the bench then has `cfg(pinocchio)`.
fn pinocchio_anchor() {
    const FFI: &str = "../xtask/pinocchio/aba_ffi.cpp";
    println!("cargo::rustc-check-cfg=cfg(pinocchio)");
    println!("cargo::rerun-if-env-changed=OCCUPANT_PINOCCHIO_PREFIX");
    println!("cargo::rerun-if-changed={FFI}");
    let Ok(prefix) = std::env::var("OCCUPANT_PINOCCHIO_PREFIX") else {
        return;
    };
    let eigen =
        std::env::var("EIGEN_INCLUDE").unwrap_or_else(|_| format!("{prefix}/include/eigen3"));
    cc::Build::new()
        .cpp(true)
        .file(FFI)
        .include(format!("{prefix}/include"))
        .include(eigen)
        .flag("-std=c++17")
        .flag("-march=native")
        .flag("-w")
        .define("NDEBUG", None)
        .define("BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", None)
        .define("BOOST_MPL_LIMIT_LIST_SIZE", "30")
        .define("BOOST_MPL_LIMIT_VECTOR_SIZE", "30")
        .opt_level(3)
        .compile("occupant_aba");
    println!("cargo::rustc-link-search=native={prefix}/lib");
    println!("cargo::rustc-link-lib=dylib=pinocchio_default");
    println!("cargo::rustc-link-arg-benches=-Wl,-rpath,{prefix}/lib");
    println!("cargo::rustc-cfg=pinocchio");
}
