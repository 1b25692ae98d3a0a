//! Emission of flat, unrolled Rust through a syntax tree.
//!
//! Code is built as tokens with `quote`, parsed back by `syn` (so a malformed
//! expression is an error here, not a silent miscompile) and printed by
//! `prettyplease`. Parentheses are inserted from operator precedence *and* operand
//! position: floating-point `+` and `*` are not associative, so `a + (b + c)` keeps its
//! parentheses and the emitted code computes exactly what the DAG evaluator computes.
//! Everything is ordered by node id or by the caller's order, never by hash order, so
//! the same expressions give byte-identical files on every machine.

use std::collections::{HashMap, HashSet};
use std::fmt;

use proc_macro2::{Ident, Literal, TokenStream};
use quote::quote;

use crate::expr::{Context, ExprId, Node, SymId};
use crate::ops::OpCounts;
use crate::schedule::{Binding, Schedule};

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
    /// The generated tokens did not parse as a Rust file (a bug in the emitter).
    Parse(String),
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
            EmitError::Parse(e) => write!(f, "emitted code does not parse: {e}"),
        }
    }
}

impl std::error::Error for EmitError {}

/// An identifier, validated.
pub fn ident(name: &str) -> Result<Ident, EmitError> {
    syn::parse_str::<Ident>(name).map_err(|_| EmitError::InvalidIdent(name.to_owned()))
}

/// A float literal token for a non-negative finite value, in shortest round-trip form.
fn float_literal(v: f64, suffixed: bool) -> TokenStream {
    debug_assert!(v.is_finite() && v >= 0.0);
    let mut s = format!("{v:?}");
    if !s.contains(['.', 'e']) {
        s.push_str(".0");
    }
    if suffixed {
        s.push_str("_f64");
    }
    let lit: Literal = s.parse().expect("float literal");
    quote!(#lit)
}

/// Precedence of an emitted expression (higher binds tighter).
#[derive(Clone, Copy, PartialEq, PartialOrd, Debug)]
enum Prec {
    Sum = 1,
    Product = 2,
    Unary = 3,
    Atom = 4,
}

struct Writer<'a> {
    ctx: &'a Context,
    schedule: &'a Schedule,
    pos: HashMap<ExprId, usize>,
    names: HashMap<ExprId, Ident>,
    /// `EmitOptions::atan2`, parsed.
    atan2: Option<syn::Path>,
}

impl Writer<'_> {
    fn binding(&self, e: ExprId) -> Binding {
        self.schedule.bindings[self.pos[&e]]
    }

    /// The expression for node `e` as written at its use, with its precedence.
    fn expr(&self, e: ExprId) -> (TokenStream, Prec) {
        match self.binding(e) {
            Binding::Literal => {
                let v = self.ctx.as_const(e).expect("literal");
                if v < 0.0 {
                    let l = float_literal(-v, false);
                    (quote!(-#l), Prec::Unary)
                } else {
                    (float_literal(v, false), Prec::Atom)
                }
            }
            Binding::Input | Binding::Let => {
                let n = &self.names[&e];
                (quote!(#n), Prec::Atom)
            }
            Binding::Inline => self.definition(e),
        }
    }

    /// An operand, parenthesised when its precedence is below `min`.
    fn operand(&self, e: ExprId, min: Prec) -> TokenStream {
        let (t, p) = self.expr(e);
        if p < min { quote!((#t)) } else { t }
    }

    /// A method receiver: an atom; literals get a type suffix (`2.0_f64.sqrt()`).
    fn receiver(&self, e: ExprId) -> TokenStream {
        if let Some(v) = self.ctx.as_const(e) {
            let l = float_literal(v.abs(), true);
            return if v < 0.0 { quote!((-#l)) } else { l };
        }
        self.operand(e, Prec::Atom)
    }

    /// The defining expression of an operation node.
    fn definition(&self, e: ExprId) -> (TokenStream, Prec) {
        use Prec::*;
        match self.ctx.node(e) {
            Node::Const(_) | Node::Sym(_) => self.expr(e),
            Node::Add(a, b) => {
                let (a, b) = (self.operand(a, Sum), self.operand(b, Product));
                (quote!(#a + #b), Sum)
            }
            Node::Sub(a, b) => {
                let (a, b) = (self.operand(a, Sum), self.operand(b, Product));
                (quote!(#a - #b), Sum)
            }
            Node::Mul(a, b) => {
                let (a, b) = (self.operand(a, Product), self.operand(b, Unary));
                (quote!(#a * #b), Product)
            }
            Node::Div(a, b) => {
                let (a, b) = (self.operand(a, Product), self.operand(b, Unary));
                (quote!(#a / #b), Product)
            }
            Node::Neg(a) => {
                let a = self.operand(a, Unary);
                (quote!(-#a), Unary)
            }
            Node::Powi(a, n) => {
                let x = self.operand(a, Unary);
                match n {
                    2 => (quote!(#x * #x), Product),
                    3 => (quote!(#x * #x * #x), Product),
                    -1 => (quote!(1.0 / #x), Product),
                    -2 => (quote!(1.0 / (#x * #x)), Product),
                    _ => {
                        let r = self.receiver(a);
                        let n = Literal::i32_unsuffixed(n);
                        (quote!(#r.powi(#n)), Atom)
                    }
                }
            }
            Node::Sin(a) => {
                let r = self.receiver(a);
                (quote!(#r.sin()), Atom)
            }
            Node::Cos(a) => {
                let r = self.receiver(a);
                (quote!(#r.cos()), Atom)
            }
            Node::Sqrt(a) => {
                let r = self.receiver(a);
                (quote!(#r.sqrt()), Atom)
            }
            Node::Acos(a) => {
                let r = self.receiver(a);
                (quote!(#r.acos()), Atom)
            }
            Node::Atan2(y, x) => match &self.atan2 {
                Some(path) => {
                    let (y, x) = (self.operand(y, Sum), self.operand(x, Sum));
                    (quote!(#path(#y, #x)), Atom)
                }
                None => {
                    let r = self.receiver(y);
                    let x = self.operand(x, Sum);
                    (quote!(#r.atan2(#x)), Atom)
                }
            },
        }
    }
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
    /// The order in which output arguments are computed, as indices into
    /// [`Function::outputs`] (the signature keeps its order); unlisted outputs follow in
    /// their own order, out-of-range indices are ignored. Which order spills fewer
    /// registers depends on the function; measure.
    pub compute_order: Vec<usize>,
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
    let mut slot_of: HashMap<SymId, (usize, usize)> = HashMap::new();
    for (ai, input) in f.inputs.iter().enumerate() {
        ident(&input.name)?;
        for (k, &s) in input.symbols.iter().enumerate() {
            let sym = ctx.as_symbol(s).ok_or_else(|| EmitError::NotASymbol {
                function: f.name.clone(),
                input: input.name.clone(),
            })?;
            if slot_of.insert(sym, (ai, k)).is_some() {
                return Err(EmitError::DuplicateInput {
                    function: f.name.clone(),
                    symbol: ctx.symbol_name(sym).to_owned(),
                });
            }
        }
    }
    let roots: Vec<ExprId> = f
        .outputs
        .iter()
        .flat_map(|o| o.exprs.iter().copied())
        .collect();
    let mut schedule = Schedule::new(ctx, &roots);
    let pos: HashMap<ExprId, usize> = schedule
        .order
        .iter()
        .enumerate()
        .map(|(k, &e)| (e, k))
        .collect();
    // sin/cos pairs of one argument: both bound, written once at the first of the two.
    let mut sincos_partner: HashMap<ExprId, ExprId> = HashMap::new();
    if options.sincos.is_some() {
        for &e in &schedule.order {
            if let Node::Sin(a) = ctx.node(e)
                && let Some(c) = ctx.find(&Node::Cos(a))
                && pos.contains_key(&c)
            {
                schedule.bindings[pos[&e]] = Binding::Let;
                schedule.bindings[pos[&c]] = Binding::Let;
                sincos_partner.insert(e, c);
                sincos_partner.insert(c, e);
            }
        }
    }

    // Statement order: output by output, each preceded by the `let`s it still needs
    // (depth-first, operands in order). Temporaries are then consumed soon after they
    // are made, which keeps few values live at once (fewer register spills than
    // computing every `let` before the first output).
    let is_let = |e: ExprId| schedule.bindings[pos[&e]] == Binding::Let;
    let mut sequence: Vec<Statement> = Vec::new();
    let mut done: HashSet<ExprId> = HashSet::new();
    // Listed outputs first (indices out of range ignored), then any not listed.
    let mut compute_order: Vec<usize> = Vec::new();
    for i in options
        .compute_order
        .iter()
        .copied()
        .chain(0..f.outputs.len())
    {
        if i < f.outputs.len() && !compute_order.contains(&i) {
            compute_order.push(i);
        }
    }
    for ai in compute_order {
        let o = &f.outputs[ai];
        for (k, &root) in o.exprs.iter().enumerate() {
            let mut stack = vec![(root, false)];
            while let Some((e, expanded)) = stack.pop() {
                if done.contains(&e) {
                    continue;
                }
                if !expanded {
                    stack.push((e, true));
                    let kids: Vec<ExprId> = ctx.node(e).children().collect();
                    for c in kids.into_iter().rev() {
                        if !done.contains(&c) {
                            stack.push((c, false));
                        }
                    }
                    continue;
                }
                done.insert(e);
                if is_let(e) {
                    // A sin/cos pair is one statement, written where the first of the two is
                    // needed (both have the same operand, which is already computed).
                    if let Some(&partner) = sincos_partner.get(&e) {
                        done.insert(partner);
                    }
                    sequence.push(Statement::Let(e));
                }
            }
            sequence.push(Statement::Write(ai, k, root));
        }
    }

    // Names: inputs keep their symbol names; temporaries are named after their origin
    // where that is obvious (`s_q4 = q4.sin()`), numbered in statement order otherwise.
    let mut taken: HashSet<String> = f
        .inputs
        .iter()
        .map(|i| i.name.clone())
        .chain(f.outputs.iter().map(|o| o.name.clone()))
        .collect();
    let mut names: HashMap<ExprId, Ident> = HashMap::new();
    let mut loads = Vec::new();
    let mut used_inputs = vec![false; f.inputs.len()];
    let mut counter = 0usize;
    let fresh = |wanted: String, taken: &mut HashSet<String>| -> Result<Ident, EmitError> {
        let mut name = wanted.clone();
        let mut extra = 1;
        while !taken.insert(name.clone()) {
            extra += 1;
            name = format!("{wanted}_{extra}");
        }
        ident(&name)
    };
    for (k, &e) in schedule.order.iter().enumerate() {
        if let (Binding::Input, Node::Sym(s)) = (schedule.bindings[k], ctx.node(e)) {
            let id = fresh(ctx.symbol_name(s).to_owned(), &mut taken)?;
            let &(ai, slot) = slot_of.get(&s).ok_or_else(|| EmitError::SymbolNotInput {
                function: f.name.clone(),
                symbol: ctx.symbol_name(s).to_owned(),
            })?;
            used_inputs[ai] = true;
            let arg = ident(&f.inputs[ai].name)?;
            let slot = Literal::usize_unsuffixed(slot);
            loads.push(quote!(let #id = #arg[#slot];));
            names.insert(e, id);
        }
    }
    let let_nodes: Vec<ExprId> = sequence
        .iter()
        .flat_map(|st| match *st {
            Statement::Let(e) => {
                let mut v = vec![e];
                v.extend(sincos_partner.get(&e).copied());
                v
            }
            Statement::Write(..) => Vec::new(),
        })
        .collect();
    for e in let_nodes {
        let wanted = match ctx.node(e) {
            Node::Sin(a) if ctx.as_symbol(a).is_some() => {
                format!("s_{}", ctx.symbol_name(ctx.as_symbol(a).expect("symbol")))
            }
            Node::Cos(a) if ctx.as_symbol(a).is_some() => {
                format!("c_{}", ctx.symbol_name(ctx.as_symbol(a).expect("symbol")))
            }
            _ => {
                counter += 1;
                format!("t{counter}")
            }
        };
        let id = fresh(wanted, &mut taken)?;
        names.insert(e, id);
    }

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
    let out_args: Vec<Ident> = f
        .outputs
        .iter()
        .map(|o| ident(&o.name))
        .collect::<Result<_, _>>()?;
    let mut body = Vec::new();
    for st in &sequence {
        match *st {
            Statement::Let(e) => {
                let n = &writer.names[&e];
                if let (Some(&other), Some(path)) =
                    (sincos_partner.get(&e), options.sincos.as_deref())
                {
                    let (Node::Sin(a) | Node::Cos(a)) = ctx.node(e) else {
                        unreachable!("sincos partners are sines and cosines")
                    };
                    let m = &writer.names[&other];
                    let (s, c) = if matches!(ctx.node(e), Node::Sin(_)) {
                        (n, m)
                    } else {
                        (m, n)
                    };
                    let path: syn::Path = syn::parse_str(path)
                        .map_err(|_| EmitError::InvalidIdent(path.to_owned()))?;
                    let arg = writer.operand(a, Prec::Sum);
                    body.push(quote!(let (#s, #c) = #path(#arg);));
                } else {
                    let (def, _) = writer.definition(e);
                    body.push(quote!(let #n = #def;));
                }
            }
            Statement::Write(ai, k, e) => {
                let arg = &out_args[ai];
                let (v, _) = writer.expr(e);
                let k = Literal::usize_unsuffixed(k);
                body.push(quote!(#arg[#k] = #v;));
            }
        }
    }

    let ops_before_cse = ctx.ops_before_cse(&roots);
    let ops_after_cse = ctx.ops_after_cse(&roots);
    let let_count = schedule.let_count();
    let mut doc: Vec<String> = f.doc.clone();
    if !doc.is_empty() {
        doc.push(String::new());
    }
    doc.extend(ops_doc(&ops_before_cse, &ops_after_cse, let_count));
    let doc = doc.iter().map(|l| format!(" {l}").trim_end().to_owned());

    let mut params = Vec::new();
    for (i, used) in f.inputs.iter().zip(&used_inputs) {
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
    let tokens = quote! {
        #(#[doc = #doc])*
        pub fn #fname(#(#params),*) {
            #(#loads)*
            #(#body)*
        }
    };
    Ok(EmittedFunction {
        tokens,
        ops_before_cse,
        ops_after_cse,
        lets: let_count,
    })
}

/// One statement of an emitted function body.
enum Statement {
    /// `let name = definition;` (or the `sincos` pair statement).
    Let(ExprId),
    /// `output[k] = expression;` for output argument `.0`, slot `.1`.
    Write(usize, usize, ExprId),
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

/// Format a whole file: inner doc lines (`//!`) first, then the items, through
/// `syn` and `prettyplease`. Deterministic: the same tokens give the same bytes.
pub fn format_file(inner_doc: &[String], items: TokenStream) -> Result<String, EmitError> {
    let doc = inner_doc
        .iter()
        .map(|l| format!(" {l}").trim_end().to_owned());
    let tokens = quote! {
        #(#![doc = #doc])*
        #items
    };
    let file: syn::File = syn::parse2(tokens).map_err(|e| EmitError::Parse(e.to_string()))?;
    Ok(prettyplease::unparse(&file))
}
