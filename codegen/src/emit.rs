//! Emission of flat, unrolled Rust through a syntax tree.
//!
//! Code is built as tokens with `quote`, parsed back by `syn` (so a malformed
//! expression is an error here, not a silent miscompile) and printed by
//! `prettyplease`. Parentheses are inserted from operator precedence *and* operand
//! position: floating-point `+` and `*` are not associative, so `a + (b + c)` keeps its
//! parentheses and the emitted code computes exactly what the DAG evaluator computes.
//! Everything is ordered by node id or by the caller's order, never by hash order, so
//! the same expressions give byte-identical files on every machine.
//!
//! Parts: `plan` (input slots, `sincos` pairs, compute order by output name, the
//! statement sequence with where each output's group begins, names), `writer` (one
//! node as tokens), `format` (files, items, and [`format_function`], which places
//! comment lines at statement boundaries). An emitted function is returned as data
//! too: its statements with what each does ([`StatementKind`]) and the statement
//! index at which each labelled output group begins ([`EmittedFunction::sections`]),
//! so callers annotate by structure, never by reading the emitted text.

mod format;
mod plan;
mod writer;

use std::collections::HashMap;
use std::fmt;

use proc_macro2::{Ident, Literal, TokenStream};
use quote::quote;

use crate::expr::{Context, ExprId, Node};
use crate::ops::OpCounts;
use crate::schedule::{Binding, Schedule};
use plan::Statement;
use writer::{Prec, Writer};

pub use format::{format_file, format_function, format_items};

/// A read-only input argument: `name: &[f64; symbols.len()]`, whose element `i` is the
/// value of symbol `symbols[i]`.
#[derive(Clone, Debug)]
pub struct Input {
    /// Argument name (a Rust identifier).
    pub name: String,
    /// The symbols it carries, in slot order.
    pub symbols: Vec<ExprId>,
}

/// An output argument: `name: &mut [f64; exprs.len()]`, element `k` set to `exprs[k]`.
#[derive(Clone, Debug)]
pub struct Output {
    /// Argument name (a Rust identifier).
    pub name: String,
    /// The expressions written, in slot order.
    pub exprs: Vec<ExprId>,
    /// What this output is, for a comment line before the first statement of its group
    /// (its first `let` or write in compute order): [`EmittedFunction::sections`].
    pub section: Option<String>,
}

impl Output {
    /// An output without a section label.
    pub fn new(name: &str, exprs: &[ExprId]) -> Self {
        Output {
            name: name.to_owned(),
            exprs: exprs.to_vec(),
            section: None,
        }
    }

    /// The same output with a section label.
    pub fn with_section(self, label: &str) -> Self {
        Output {
            section: Some(label.to_owned()),
            ..self
        }
    }
}

/// One emitted function.
#[derive(Clone, Debug)]
pub struct Function {
    /// Function name (a Rust identifier).
    pub name: String,
    /// Doc comment lines (without the `///`).
    pub doc: Vec<String>,
    /// Input arguments, in signature order.
    pub inputs: Vec<Input>,
    /// Output arguments, after the inputs.
    pub outputs: Vec<Output>,
}

/// What emitting a function produced and cost.
#[derive(Clone, Debug)]
pub struct EmittedFunction {
    /// The function item.
    pub tokens: TokenStream,
    /// Operations of the outputs written as trees.
    pub ops_before_cse: OpCounts,
    /// Operations the emitted code executes.
    pub ops_after_cse: OpCounts,
    /// Number of `let` statements for operations (inputs loads excluded).
    pub lets: usize,
    /// The body's statements in order (input loads first), as data: what each is and
    /// its tokens. [`format_function`] places comment lines by these indices.
    pub statements: Vec<EmittedStatement>,
    /// `(statement index, label)`: where each output group with an
    /// [`Output::section`] begins, in body order.
    pub sections: Vec<(usize, String)>,
}

/// What one body statement does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StatementKind {
    /// `let name = input[slot];` for input argument `input`.
    Load {
        /// Index into [`Function::inputs`].
        input: usize,
        /// Slot within it.
        slot: usize,
    },
    /// A CSE temporary (`let`, or a `sincos` pair).
    Let,
    /// `output[slot] = …;` for output argument `output`.
    Write {
        /// Index into [`Function::outputs`].
        output: usize,
        /// Slot within it.
        slot: usize,
    },
}

/// One statement of an emitted function body.
#[derive(Clone, Debug)]
pub struct EmittedStatement {
    /// What it does.
    pub kind: StatementKind,
    /// The statement's tokens.
    pub tokens: TokenStream,
}

/// Why emission failed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum EmitError {
    /// A name that is not a Rust identifier.
    InvalidIdent(String),
    /// An output depends on a symbol that no input of the function carries.
    SymbolNotInput {
        /// The function.
        function: String,
        /// The symbol's name.
        symbol: String,
    },
    /// A symbol appears in two input slots.
    DuplicateInput {
        /// The function.
        function: String,
        /// The symbol's name.
        symbol: String,
    },
    /// An input slot holds something other than a symbol.
    NotASymbol {
        /// The function.
        function: String,
        /// The argument.
        input: String,
    },
    /// A compute-order name that is no output of the function.
    UnknownOutput {
        /// The function.
        function: String,
        /// The name.
        output: String,
    },
    /// The generated tokens did not parse as a Rust file (a bug in the emitter).
    Parse(String),
    /// A function's statements formatted alone differ from the formatted function, so
    /// comment lines cannot be placed at statement boundaries (a formatter change).
    Format(String),
}

impl fmt::Display for EmitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EmitError::InvalidIdent(n) => write!(f, "`{n}` is not a valid Rust identifier"),
            EmitError::SymbolNotInput { function, symbol } => write!(
                f,
                "function `{function}` uses symbol `{symbol}`, which none of its inputs carries"
            ),
            EmitError::DuplicateInput { function, symbol } => {
                write!(
                    f,
                    "function `{function}` takes symbol `{symbol}` in two input slots"
                )
            }
            EmitError::NotASymbol { function, input } => write!(
                f,
                "input `{input}` of function `{function}` holds an expression that is not a symbol"
            ),
            EmitError::UnknownOutput { function, output } => write!(
                f,
                "compute order of function `{function}` names `{output}`, which is none of its outputs"
            ),
            EmitError::Parse(e) => write!(f, "emitted code does not parse: {e}"),
            EmitError::Format(e) => write!(f, "cannot place comments: {e}"),
        }
    }
}

impl std::error::Error for EmitError {}

/// An identifier, validated.
pub fn ident(name: &str) -> Result<Ident, EmitError> {
    syn::parse_str::<Ident>(name).map_err(|_| EmitError::InvalidIdent(name.to_owned()))
}

/// Choices of how to write the code (not what it computes).
#[derive(Clone, Debug, Default)]
pub struct EmitOptions {
    /// A path to a function `fn(f64) -> (f64, f64)` returning `(sin x, cos x)`, used
    /// wherever both the sine and the cosine of one argument are needed
    /// (`let (s_x, c_x) = path(x);`). `None` writes `x.sin()` and `x.cos()`, which
    /// the tape evaluator matches bit for bit. An inlinable pure-Rust `sincos` (such
    /// as `libm::sincos`) avoids two opaque libm calls, each of which forces every
    /// live floating-point register to be spilled.
    pub sincos: Option<String>,
    /// A path to a function `fn(f64, f64) -> f64` computing `atan2(y, x)`, written
    /// `path(y, x)` instead of `y.atan2(x)` (`None`: the standard library's, which the
    /// tape evaluator matches bit for bit).
    pub atan2: Option<String>,
    /// The order in which output arguments are computed, by [`Output::name`] (the
    /// signature keeps its order); unlisted outputs follow in signature order, and a
    /// name that is no output is an error. Which order spills fewer registers depends
    /// on the function; measure.
    pub compute_order: Vec<String>,
    /// Emit the function without its doc comment and op-count trailer (for reports
    /// that show bodies next to their own description).
    pub bare: bool,
}

/// Emit one function with default options (see [`emit_function_with`]).
pub fn emit_function(ctx: &Context, f: &Function) -> Result<EmittedFunction, EmitError> {
    emit_function_with(ctx, f, &EmitOptions::default())
}

/// Emit one function: loads of the inputs it uses, the scheduled `let`s, the output
/// writes, and a doc trailer with its operation counts.
pub fn emit_function_with(
    ctx: &Context,
    f: &Function,
    options: &EmitOptions,
) -> Result<EmittedFunction, EmitError> {
    let fname = ident(&f.name)?;
    let slot_of = plan::input_slots(ctx, f)?;
    let roots: Vec<ExprId> = f
        .outputs
        .iter()
        .flat_map(|o| o.exprs.iter().copied())
        .collect();
    let Prepared {
        schedule,
        pos,
        sincos_partner,
        seq,
    } = prepare(ctx, f, options, &roots)?;
    let plan::Names {
        names,
        loads,
        used_inputs,
    } = plan::names(
        ctx,
        f,
        &schedule,
        &slot_of,
        &seq.statements,
        &sincos_partner,
    )?;
    let atan2 = match &options.atan2 {
        Some(p) => {
            Some(syn::parse_str::<syn::Path>(p).map_err(|_| EmitError::InvalidIdent(p.clone()))?)
        }
        None => None,
    };
    let writer = Writer {
        ctx,
        schedule: &schedule,
        pos,
        names,
        atan2,
    };
    let (statements, body_start) =
        body_statements(&writer, f, loads, &seq, options, &sincos_partner)?;
    let sections = seq
        .group_starts
        .iter()
        .filter_map(|&(k, ai)| {
            let label = f.outputs[ai].section.clone()?;
            Some((body_start + k, label))
        })
        .collect();

    let ops_before_cse = ctx.ops_before_cse(&roots);
    let ops_after_cse = ctx.ops_after_cse(&roots);
    let let_count = schedule.let_count();
    let doc = doc_lines(f, options, &ops_before_cse, &ops_after_cse, let_count);
    let params = signature(f, &used_inputs)?;
    let body = statements.iter().map(|s| &s.tokens);
    let tokens = quote! {
        #(#[doc = #doc])*
        pub fn #fname(#(#params),*) {
            #(#body)*
        }
    };
    Ok(EmittedFunction {
        tokens,
        ops_before_cse,
        ops_after_cse,
        lets: let_count,
        statements,
        sections,
    })
}

/// The schedule of a function's outputs, the position of each node in it, the
/// `sincos` pairs and the statement sequence.
struct Prepared {
    schedule: Schedule,
    pos: HashMap<ExprId, usize>,
    sincos_partner: HashMap<ExprId, ExprId>,
    seq: plan::Sequence,
}

fn prepare(
    ctx: &Context,
    f: &Function,
    options: &EmitOptions,
    roots: &[ExprId],
) -> Result<Prepared, EmitError> {
    let mut schedule = Schedule::new(ctx, roots);
    let pos: HashMap<ExprId, usize> = schedule
        .order
        .iter()
        .enumerate()
        .map(|(k, &e)| (e, k))
        .collect();
    let sincos_partner = if options.sincos.is_some() {
        plan::pair_sincos(ctx, &mut schedule, &pos)
    } else {
        HashMap::new()
    };
    let order = plan::output_order(f, &options.compute_order)?;
    let is_let = |e: ExprId| schedule.bindings[pos[&e]] == Binding::Let;
    let seq = plan::sequence(ctx, f, &order, is_let, &sincos_partner);
    Ok(Prepared {
        schedule,
        pos,
        sincos_partner,
        seq,
    })
}

/// The input loads, then the body statements of `seq`; and where the body begins.
fn body_statements(
    writer: &Writer<'_>,
    f: &Function,
    loads: Vec<(TokenStream, usize, usize)>,
    seq: &plan::Sequence,
    options: &EmitOptions,
    sincos_partner: &HashMap<ExprId, ExprId>,
) -> Result<(Vec<EmittedStatement>, usize), EmitError> {
    let mut statements: Vec<EmittedStatement> = loads
        .into_iter()
        .map(|(tokens, input, slot)| EmittedStatement {
            kind: StatementKind::Load { input, slot },
            tokens,
        })
        .collect();
    let body_start = statements.len();
    for st in &seq.statements {
        statements.push(write_statement(
            writer,
            f,
            st,
            options.sincos.as_deref(),
            sincos_partner,
        )?);
    }
    Ok((statements, body_start))
}

/// The doc lines of the emitted function: its doc and the op-count trailer (none
/// when `bare`), each with the leading space of `/// text`.
fn doc_lines(
    f: &Function,
    options: &EmitOptions,
    before: &OpCounts,
    after: &OpCounts,
    lets: usize,
) -> Vec<String> {
    let mut doc: Vec<String> = Vec::new();
    if !options.bare {
        doc.extend(f.doc.iter().cloned());
        if !doc.is_empty() {
            doc.push(String::new());
        }
        doc.extend(ops_doc(before, after, lets));
    }
    doc.iter()
        .map(|l| format!(" {l}").trim_end().to_owned())
        .collect()
}

/// The parameters: inputs (`&[f64; N]`, `_`-prefixed when unused), then outputs.
fn signature(f: &Function, used_inputs: &[bool]) -> Result<Vec<TokenStream>, EmitError> {
    let mut params = Vec::new();
    for (i, used) in f.inputs.iter().zip(used_inputs) {
        // An input none of whose symbols is used keeps its place in the signature.
        let n = if *used {
            ident(&i.name)?
        } else {
            ident(&format!("_{}", i.name))?
        };
        let len = Literal::usize_unsuffixed(i.symbols.len());
        params.push(quote!(#n: &[f64; #len]));
    }
    for o in &f.outputs {
        let n = ident(&o.name)?;
        let len = Literal::usize_unsuffixed(o.exprs.len());
        params.push(quote!(#n: &mut [f64; #len]));
    }
    Ok(params)
}

/// One body statement as tokens: a `let` (a `sincos` pair as one call) or a write.
fn write_statement(
    writer: &Writer<'_>,
    f: &Function,
    st: &Statement,
    sincos: Option<&str>,
    sincos_partner: &HashMap<ExprId, ExprId>,
) -> Result<EmittedStatement, EmitError> {
    let ctx = writer.ctx;
    let (kind, tokens) = match *st {
        Statement::Let(e) => {
            let n = &writer.names[&e];
            let tokens = if let (Some(&other), Some(path)) = (sincos_partner.get(&e), sincos) {
                let (Node::Sin(a) | Node::Cos(a)) = ctx.node(e) else {
                    unreachable!("sincos partners are sines and cosines")
                };
                let m = &writer.names[&other];
                let (s, c) = if matches!(ctx.node(e), Node::Sin(_)) {
                    (n, m)
                } else {
                    (m, n)
                };
                let path: syn::Path =
                    syn::parse_str(path).map_err(|_| EmitError::InvalidIdent(path.to_owned()))?;
                let arg = writer.operand(a, Prec::Sum);
                quote!(let (#s, #c) = #path(#arg);)
            } else {
                let (def, _) = writer.definition(e);
                quote!(let #n = #def;)
            };
            (StatementKind::Let, tokens)
        }
        Statement::Write(ai, k, e) => {
            let arg = ident(&f.outputs[ai].name)?;
            let (v, _) = writer.expr(e);
            let lit = Literal::usize_unsuffixed(k);
            (
                StatementKind::Write {
                    output: ai,
                    slot: k,
                },
                quote!(#arg[#lit] = #v;),
            )
        }
    };
    Ok(EmittedStatement { kind, tokens })
}

/// The doc trailer of an emitted function (as SD/FAST ends each routine).
pub fn ops_doc(before: &OpCounts, after: &OpCounts, lets: usize) -> Vec<String> {
    let mut doc = vec!["# Operation counts".to_owned(), String::new()];
    doc.extend(ops_table(before, after));
    doc.push(String::new());
    doc.push(format!("{lets} `let` statements."));
    doc
}

/// The Markdown table of op counts before and after CSE (header, rule, two rows).
pub fn ops_table(before: &OpCounts, after: &OpCounts) -> Vec<String> {
    let row = |label: &str, c: &OpCounts| {
        format!(
            "| {label} | {} | {} | {} | {} | {} | {} | {} |",
            c.add,
            c.mul,
            c.div,
            c.neg,
            c.trig,
            c.sqrt,
            c.total()
        )
    };
    vec![
        "| | add | mul | div | neg | trig | sqrt | total |".to_owned(),
        "|---|---|---|---|---|---|---|---|".to_owned(),
        row("before CSE", before),
        row("after CSE", after),
    ]
}

/// A `pub const NAME: TYPE = TYPE { add: …, mul: …, … };` item holding op counts as
/// data, for a caller-defined struct `TYPE` with the fields of [`OpCounts`].
pub fn ops_const(name: &str, type_path: &str, c: &OpCounts) -> Result<TokenStream, EmitError> {
    let n = ident(name)?;
    let ty: syn::Path =
        syn::parse_str(type_path).map_err(|_| EmitError::InvalidIdent(type_path.to_owned()))?;
    let f = |v: u64| Literal::u64_unsuffixed(v);
    let (add, mul, div, neg, trig, sqrt) =
        (f(c.add), f(c.mul), f(c.div), f(c.neg), f(c.trig), f(c.sqrt));
    Ok(quote! {
        pub const #n: #ty = #ty { add: #add, mul: #mul, div: #div, neg: #neg, trig: #trig, sqrt: #sqrt };
    })
}
