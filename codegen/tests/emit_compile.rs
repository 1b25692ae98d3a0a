//! Emitted Rust against the engine's tape evaluator: kernels are emitted, compiled with
//! `rustc -O`, run on fixed inputs, and their outputs must be bit-identical to
//! `Tape::eval` (the emitter is designed to compute exactly what the evaluator computes:
//! same operations, same association, same `powi` expansion). Also: emission is
//! deterministic (byte-identical files from fresh contexts), a golden file pins the
//! formatting of a small kernel, and emission errors are reported as documented.

mod common;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use codegen::emit::{EmitOptions, emit_function, emit_function_with, format_file};
use codegen::{Context, EmitError, ExprId, Function, Input, Output, Tape};
use common::{NVARS, build, symbols};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// A kernel to emit, compile and compare.
struct Kernel {
    function: Function,
}

impl Kernel {
    fn roots(&self) -> Vec<ExprId> {
        self.function
            .outputs
            .iter()
            .flat_map(|o| o.exprs.iter().copied())
            .collect()
    }
    fn input_len(&self) -> usize {
        self.function.inputs.iter().map(|i| i.symbols.len()).sum()
    }
}

fn function(
    name: &str,
    inputs: Vec<(&str, Vec<ExprId>)>,
    outputs: Vec<(&str, Vec<ExprId>)>,
) -> Function {
    Function {
        name: name.to_owned(),
        doc: vec![format!("Test kernel `{name}`.")],
        inputs: inputs
            .into_iter()
            .map(|(n, s)| Input {
                name: n.to_owned(),
                symbols: s,
            })
            .collect(),
        outputs: outputs
            .into_iter()
            .map(|(n, e)| Output::new(n, &e))
            .collect(),
    }
}

/// Random expressions (fixed seed) with their gradients and Hessian upper triangles.
fn random_kernels(cx: &mut Context, count: usize) -> Vec<Kernel> {
    let xs = symbols(cx);
    let mut runner = TestRunner::new_with_rng(
        Config::default(),
        TestRng::deterministic_rng(RngAlgorithm::ChaCha),
    );
    let strategy = common::ast(6);
    (0..count)
        .map(|k| {
            let ast = strategy.new_tree(&mut runner).expect("generate").current();
            let f = build(cx, &ast, &xs);
            let g = cx.gradient(f, &xs);
            let h = cx.hessian(f, &xs);
            let mut upper = Vec::new();
            for i in 0..NVARS {
                upper.extend_from_slice(&h[i][i..]);
            }
            Kernel {
                function: function(
                    &format!("random_{k}"),
                    vec![("x", xs.clone())],
                    vec![("value", vec![f]), ("grad", g), ("hess", upper)],
                ),
            }
        })
        .collect()
}

/// One kernel using every node kind, negative literals, `atan2`, `acos`, powers
/// 2, 3, -1, -2, 5, -3 of non-trivial operands, and two input and output arrays.
fn hand_kernel(cx: &mut Context) -> Kernel {
    let a = cx.symbol("a");
    let b = cx.symbol("b");
    let c = cx.symbol("c");
    let m = cx.symbol("mass");
    let len = cx.symbol("len");
    let ab = cx.add(a, b);
    let bc = cx.sub(b, c);
    let sa = cx.sin(a);
    let cb = cx.cos(b);
    let mut outs = Vec::new();
    // Powers of compound operands.
    for n in [2, 3, -1, -2, 5, -3] {
        let base = cx.add(ab, cb);
        outs.push(cx.powi(base, n));
        outs.push(cx.powi(sa, n));
    }
    // Negative literals as coefficients, addends and atan2 / receiver arguments.
    let k = cx.scale(-2.5, a);
    outs.push(k);
    let minus_three = cx.constant(-3.0);
    outs.push(cx.add(bc, minus_three));
    let minus_one = cx.constant(-1.0);
    outs.push(cx.atan2(a, minus_one));
    let mb = cx.neg(b);
    outs.push(cx.atan2(mb, c));
    let mc = cx.neg(c);
    outs.push(cx.atan2(sa, mc));
    // acos and sqrt of compound and negated operands.
    let half = cx.scale(0.25, sa);
    outs.push(cx.acos(half));
    let mh = cx.neg(half);
    outs.push(cx.acos(mh));
    let a2 = cx.square(a);
    let one = cx.one();
    let r = cx.add(a2, one);
    outs.push(cx.sqrt(r));
    let s = cx.sin(r);
    let ms = cx.neg(s);
    outs.push(cx.sqrt(ms));
    // Association and precedence: a - (b - c), (a + b) - c, a / (b * c), (a / b) * c,
    // a * (b / c), -(a + b), (a + b) (b - c), sin(a) / (b - c) + ...
    let t = cx.sub(a, bc);
    outs.push(t);
    let t = cx.sub(ab, c);
    outs.push(t);
    let bcm = cx.mul(b, c);
    outs.push(cx.div(a, bcm));
    let adb = cx.div(a, b);
    outs.push(cx.mul(adb, c));
    let bdc = cx.div(b, c);
    outs.push(cx.mul(a, bdc));
    let nab = cx.neg(ab);
    outs.push(nab);
    let p = cx.mul(ab, bc);
    outs.push(p);
    let q = cx.div(sa, bc);
    let w = cx.add(a, q);
    let w = cx.add(b, w); // b + (a + q): right-nested sum keeps its parentheses
    outs.push(w);
    let nsa = cx.neg(sa);
    outs.push(cx.mul(nsa, cb));
    let ncb = cx.neg(cb);
    outs.push(cx.div(ncb, c));
    // Parameters in a second input array, used by a second output array.
    let ml = cx.mul(m, len);
    let e = cx.mul(ml, cb);
    let kin = cx.mul(m, a2);
    let kin = cx.scale(0.5, kin);
    let energy = cx.sub(kin, e);
    let de = cx.diff(energy, b);
    let dde = cx.diff(de, a);
    let v = cx.direction(&[(a, b), (b, c)]);
    let rate = cx.tangent(energy, v);
    Kernel {
        function: function(
            "hand",
            vec![("q", vec![a, b, c]), ("p", vec![m, len])],
            vec![("out", outs), ("energy", vec![energy, de, dde, rate])],
        ),
    }
}

/// A constant-only kernel: non-foldable literals as receivers and operands.
fn literal_kernel(cx: &mut Context) -> Kernel {
    let x = cx.symbol("u");
    let zero = cx.zero();
    let two = cx.constant(2.0);
    let minus_two = cx.constant(-2.0);
    let one = cx.one();
    let outs = vec![
        cx.sqrt(minus_two),
        cx.acos(two),
        cx.div(one, zero),
        cx.div(zero, zero),
        cx.powi(zero, -3),
        cx.powi(zero, -2),
        cx.powi(zero, -1),
        cx.atan2(x, minus_two),
        cx.atan2(minus_two, x),
        cx.mul(x, minus_two),
        cx.sub(minus_two, x),
    ];
    Kernel {
        function: function("literals", vec![("u", vec![x])], vec![("out", outs)]),
    }
}

/// The full set of kernels of the compile test, built in `cx`.
fn all_kernels(cx: &mut Context) -> Vec<Kernel> {
    let mut ks = random_kernels(cx, 20);
    ks.push(hand_kernel(cx));
    ks.push(literal_kernel(cx));
    ks
}

fn emit_file(cx: &Context, kernels: &[Kernel]) -> String {
    emit_file_with(cx, kernels, &EmitOptions::default())
}

fn emit_file_with(cx: &Context, kernels: &[Kernel], options: &EmitOptions) -> String {
    let mut items = proc_macro2::TokenStream::new();
    for k in kernels {
        // The compute order names outputs; keep the names this kernel has.
        let options = EmitOptions {
            compute_order: options
                .compute_order
                .iter()
                .filter(|n| k.function.outputs.iter().any(|o| &o.name == *n))
                .cloned()
                .collect(),
            ..options.clone()
        };
        let e = emit_function_with(cx, &k.function, &options).expect("emission");
        let roots = k.roots();
        assert_eq!(e.ops_before_cse, cx.ops_before_cse(&roots));
        assert_eq!(e.ops_after_cse, cx.ops_after_cse(&roots));
        items.extend(e.tokens);
    }
    format_file(
        &["Kernels generated by the `emit_compile` test.".to_owned()],
        items,
    )
    .expect("format")
}

/// The driver: for each stdin line `name hex…`, call kernel `name` on the inputs
/// (concatenated argument arrays) and print the outputs' bit patterns.
fn driver(kernels: &[Kernel]) -> String {
    let mut arms = String::new();
    for k in kernels {
        let f = &k.function;
        let mut call = Vec::new();
        let mut body = String::new();
        let mut offset = 0;
        for i in &f.inputs {
            let n = i.symbols.len();
            writeln!(
                body,
                "let {}: [f64; {n}] = v[{offset}..{}].try_into().unwrap();",
                i.name,
                offset + n
            )
            .unwrap();
            call.push(format!("&{}", i.name));
            offset += n;
        }
        for o in &f.outputs {
            writeln!(body, "let mut {}= [0.0f64; {}];", o.name, o.exprs.len()).unwrap();
            call.push(format!("&mut {}", o.name));
        }
        writeln!(body, "kernels::{}({});", f.name, call.join(", ")).unwrap();
        for o in &f.outputs {
            writeln!(body, "res.extend_from_slice(&{});", o.name).unwrap();
        }
        writeln!(arms, "\"{}\" => {{ {body} }}", f.name).unwrap();
    }
    format!(
        r#"mod kernels;
use std::io::BufRead;
fn main() {{
    for line in std::io::stdin().lock().lines() {{
        let line = line.unwrap();
        let mut it = line.split_whitespace();
        let name = it.next().unwrap();
        let v: Vec<f64> = it.map(|h| f64::from_bits(u64::from_str_radix(h, 16).unwrap())).collect();
        let mut res: Vec<f64> = Vec::new();
        match name {{
            {arms}
            _ => panic!("unknown kernel {{name}}"),
        }}
        let hex: Vec<String> = res.iter().map(|x| format!("{{:016x}}", x.to_bits())).collect();
        println!("{{}}", hex.join(" "));
    }}
}}
"#
    )
}

fn work_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// Compile `main.rs` in `dir` with `rustc -O`; returns the binary and rustc's stderr.
fn compile(dir: &Path) -> (PathBuf, String) {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".to_owned());
    let bin = dir.join(if cfg!(windows) {
        "kernels.exe"
    } else {
        "kernels"
    });
    let out = Command::new(&rustc)
        .args(["--edition", "2024", "-O", "--crate-name", "kernels", "-o"])
        .arg(&bin)
        .arg(dir.join("main.rs"))
        .output()
        .unwrap_or_else(|e| panic!("cannot run {rustc}: {e}"));
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        out.status.success(),
        "rustc failed on {}:\n{stderr}",
        dir.display()
    );
    (bin, stderr)
}

/// xorshift64*, for fixed test inputs.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let r = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        // Uniform in [-2, 2).
        (r >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
    }
}

#[test]
fn emitted_kernels_compute_what_the_tape_computes() {
    compiled_matches_tape(&EmitOptions::default(), "", "emit_compile");
}

/// With a `sincos` path, sine/cosine pairs are written as one call, and with an
/// `atan2` path every `atan2` is a call `at2(y, x)`; with a `sincos` that is
/// `(x.sin(), x.cos())` and an `at2` that is `y.atan2(x)` the results stay
/// bit-identical to the tape.
#[test]
fn sincos_pairs_compute_what_the_tape_computes() {
    let options = EmitOptions {
        sincos: Some("sc".to_owned()),
        atan2: Some("at2".to_owned()),
        compute_order: ["hess", "value", "grad"].map(String::from).to_vec(),
        bare: false,
    };
    let prelude = "/// sin and cos together.\npub fn sc(x: f64) -> (f64, f64) {\n    (x.sin(), x.cos())\n}\n\
                   /// atan2 as a function.\npub fn at2(y: f64, x: f64) -> f64 {\n    y.atan2(x)\n}\n";
    let file = compiled_matches_tape(&options, prelude, "emit_compile_sincos");
    assert!(
        file.contains("= sc("),
        "no sine/cosine pair was written as one call"
    );
    assert!(file.contains("at2("), "no atan2 was written as a call");
}

/// Emit every test kernel with `options` (plus `prelude` items), compile, run and
/// compare with the tape bit for bit; returns the emitted file.
fn compiled_matches_tape(options: &EmitOptions, prelude: &str, dir_name: &str) -> String {
    let mut cx = Context::new();
    let kernels = all_kernels(&mut cx);
    let file = emit_file_with(&cx, &kernels, options);
    let dir = work_dir(dir_name);
    std::fs::write(dir.join("kernels.rs"), format!("{file}{prelude}")).unwrap();
    std::fs::write(dir.join("main.rs"), driver(&kernels)).unwrap();
    let (bin, stderr) = compile(&dir);
    assert!(
        !stderr.contains("warning"),
        "emitted code compiles with warnings:\n{stderr}"
    );

    // Inputs: a few random points per kernel (plus exact zeros and integers).
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut lines = Vec::new();
    let mut expected = Vec::new();
    for k in &kernels {
        let tape = Tape::new(&cx, &k.roots());
        let slots: Vec<ExprId> = k
            .function
            .inputs
            .iter()
            .flat_map(|i| i.symbols.iter().copied())
            .collect();
        for case in 0..6 {
            let vals: Vec<f64> = (0..k.input_len())
                .map(|_| match case {
                    0 => 0.0,
                    1 => 1.0,
                    _ => rng.next(),
                })
                .collect();
            let mut syms = vec![f64::NAN; cx.symbol_count()];
            for (&s, &v) in slots.iter().zip(&vals) {
                syms[cx.as_symbol(s).unwrap().index()] = v;
            }
            expected.push((k.function.name.clone(), vals.clone(), tape.eval(&syms)));
            let hex: Vec<String> = vals
                .iter()
                .map(|v| format!("{:016x}", v.to_bits()))
                .collect();
            lines.push(format!("{} {}", k.function.name, hex.join(" ")));
        }
    }
    let mut child = Command::new(&bin)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("run kernels");
    {
        use std::io::Write as _;
        let mut stdin = child.stdin.take().unwrap();
        stdin.write_all(lines.join("\n").as_bytes()).unwrap();
        stdin.write_all(b"\n").unwrap();
    }
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "kernel binary failed");
    let stdout = String::from_utf8(out.stdout).unwrap();
    let got: Vec<&str> = stdout.lines().collect();
    assert_eq!(got.len(), expected.len());

    let (mut compared, mut finite) = (0usize, 0usize);
    for (line, (name, vals, want)) in got.iter().zip(&expected) {
        let have: Vec<f64> = line
            .split_whitespace()
            .map(|h| f64::from_bits(u64::from_str_radix(h, 16).unwrap()))
            .collect();
        assert_eq!(have.len(), want.len(), "{name}: output count");
        for (k, (&h, &w)) in have.iter().zip(want).enumerate() {
            // Bit-identical, NaN matching NaN (its payload is not part of the contract).
            assert!(
                h.to_bits() == w.to_bits() || (h.is_nan() && w.is_nan()),
                "{name} output {k} at {vals:?}: compiled {h:e} ({:016x}) vs tape {w:e} ({:016x})",
                h.to_bits(),
                w.to_bits()
            );
            compared += 1;
            finite += usize::from(w.is_finite());
        }
    }
    eprintln!("{compared} outputs compared bit for bit, {finite} of them finite");
    // The comparison must mostly be on real numbers, not NaN against NaN.
    assert!(
        finite * 2 > compared,
        "only {finite} of {compared} outputs finite"
    );
    file
}

#[test]
fn emission_is_deterministic() {
    let emit = || {
        let mut cx = Context::new();
        let kernels = all_kernels(&mut cx);
        emit_file(&cx, &kernels)
    };
    let (a, b) = (emit(), emit());
    assert!(a == b, "two emissions of the same expressions differ");
    // Note: determinism is per construction history. A context that built unrelated
    // nodes first may order commutative operands differently (`1.0 + x0` instead of
    // `x0 + 1.0`: operands are ordered by node id), which is equivalent code.
}

/// The small kernel of the golden file: `f = x sin y + atan2(y, x) - 2.5 x³` with its
/// gradient, in `q: &[f64; 2]`.
fn small_kernel_file() -> String {
    let mut cx = Context::new();
    let x = cx.symbol("x");
    let y = cx.symbol("y");
    let sy = cx.sin(y);
    let a = cx.mul(x, sy);
    let b = cx.atan2(y, x);
    let x3 = cx.powi(x, 3);
    let c = cx.scale(-2.5, x3);
    let s = cx.add(a, b);
    let f = cx.add(s, c);
    let g = cx.gradient(f, &[x, y]);
    let k = Kernel {
        function: function(
            "small",
            vec![("q", vec![x, y])],
            vec![("f", vec![f]), ("grad", g)],
        ),
    };
    emit_file(&cx, &[k])
}

#[test]
fn small_kernel_matches_golden_file() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/small_kernel/expected.rs");
    let actual = small_kernel_file();
    if std::env::var("UPDATE_EXPECT").as_deref() == Ok("1") {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &actual).unwrap();
        eprintln!("updated {}", path.display());
        return;
    }
    let expected = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        expected == actual,
        "emitted small kernel differs from {}; if the change is intended, rerun with \
         UPDATE_EXPECT=1 to update it.\n--- expected\n{expected}\n--- actual\n{actual}",
        path.display()
    );
}

#[test]
fn symbol_without_input_is_an_error() {
    let mut cx = Context::new();
    let x = cx.symbol("x");
    let y = cx.symbol("y");
    let f = cx.mul(x, y);
    let func = function("f", vec![("q", vec![x])], vec![("out", vec![f])]);
    match emit_function(&cx, &func) {
        Err(e) => assert_eq!(
            e,
            EmitError::SymbolNotInput {
                function: "f".to_owned(),
                symbol: "y".to_owned()
            }
        ),
        Ok(_) => panic!("y is carried by no input, emission must fail"),
    }
    // With y provided it emits.
    let func = function("f", vec![("q", vec![x, y])], vec![("out", vec![f])]);
    assert!(emit_function(&cx, &func).is_ok());
}

#[test]
fn invalid_names_are_errors() {
    let mut cx = Context::new();
    let x = cx.symbol("x");
    let f = cx.sin(x);
    let z = cx.symbol("not ok");
    let g = cx.sin(z);
    let ok = |name: &str, input: &str, output: &str| {
        emit_function(
            &cx,
            &function(name, vec![(input, vec![x])], vec![(output, vec![f])]),
        )
    };
    for bad in ["1bad", "has space", "fn", "a-b", ""] {
        assert_eq!(
            ok(bad, "q", "out").err(),
            Some(EmitError::InvalidIdent(bad.to_owned())),
            "function name {bad:?}"
        );
        assert_eq!(
            ok("f", bad, "out").err(),
            Some(EmitError::InvalidIdent(bad.to_owned())),
            "input name {bad:?}"
        );
        assert_eq!(
            ok("f", "q", bad).err(),
            Some(EmitError::InvalidIdent(bad.to_owned())),
            "output name {bad:?}"
        );
    }
    // A symbol whose name is not an identifier fails when it is loaded.
    let e = emit_function(
        &cx,
        &function("g", vec![("q", vec![z])], vec![("out", vec![g])]),
    );
    assert_eq!(e.err(), Some(EmitError::InvalidIdent("not ok".to_owned())));
    assert!(ok("f", "q", "out").is_ok());
}

#[test]
fn other_input_errors() {
    let mut cx = Context::new();
    let x = cx.symbol("x");
    let f = cx.sin(x);
    let dup = function(
        "f",
        vec![("q", vec![x]), ("p", vec![x])],
        vec![("out", vec![f])],
    );
    assert_eq!(
        emit_function(&cx, &dup).err(),
        Some(EmitError::DuplicateInput {
            function: "f".to_owned(),
            symbol: "x".to_owned()
        })
    );
    let not_sym = function("f", vec![("q", vec![f])], vec![("out", vec![f])]);
    assert_eq!(
        emit_function(&cx, &not_sym).err(),
        Some(EmitError::NotASymbol {
            function: "f".to_owned(),
            input: "q".to_owned()
        })
    );
}

/// Section labels become comment lines before the first statement of each output
/// group in compute order (a temporary belongs to the first output that uses it),
/// and the function's statements are otherwise exactly those `format_file` prints.
#[test]
fn section_comments_go_before_each_output_group() {
    let mut cx = Context::new();
    let x = cx.symbol("x");
    let y = cx.symbol("y");
    let s = cx.sin(x);
    let a = cx.mul(s, y);
    let b = cx.add(a, x);
    let c = cx.mul(s, x);
    let func = Function {
        name: "f".to_owned(),
        doc: vec!["Sections.".to_owned()],
        inputs: vec![Input {
            name: "q".to_owned(),
            symbols: vec![x, y],
        }],
        outputs: vec![
            Output::new("first", &[b]).with_section("first: sin x y + x"),
            Output::new("second", &[c, a]).with_section("second: x sin x and sin x y"),
        ],
    };
    let options = EmitOptions {
        compute_order: vec!["second".to_owned()],
        ..EmitOptions::default()
    };
    let e = emit_function_with(&cx, &func, &options).expect("emission");
    let text = codegen::emit::format_function(&e, &e.sections).expect("format");
    let plain = format_file(&[], e.tokens.clone()).expect("format");
    let without: String = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("// "))
        .map(|l| format!("{l}\n"))
        .collect();
    assert_eq!(without, plain, "comments aside, the function is unchanged");
    let lines: Vec<&str> = text.lines().map(str::trim).collect();
    let second = lines
        .iter()
        .position(|l| *l == "// second: x sin x and sin x y")
        .expect("second's label");
    let first = lines
        .iter()
        .position(|l| *l == "// first: sin x y + x")
        .expect("first's label");
    assert!(second < first, "compute order puts `second` first:\n{text}");
    assert!(
        lines[second + 1].starts_with("let "),
        "the label precedes the group's first temporary:\n{text}"
    );
    assert!(
        lines[first + 1].starts_with("first[0]"),
        "`first` needs no new temporary:\n{text}"
    );
    // A compute-order name that is no output is an error.
    let bad = EmitOptions {
        compute_order: vec!["third".to_owned()],
        ..EmitOptions::default()
    };
    assert!(matches!(
        emit_function_with(&cx, &func, &bad),
        Err(EmitError::UnknownOutput { .. })
    ));
}
