//! The plan of one function body: which argument slot carries each input symbol,
//! which sine/cosine pairs share one `sincos` call, in which order the outputs are
//! computed, the statement sequence (with where each output's group begins), and the
//! names of inputs and temporaries.

use std::collections::{HashMap, HashSet};

use proc_macro2::{Ident, Literal, TokenStream};
use quote::quote;

use super::{EmitError, Function, ident};
use crate::expr::{Context, ExprId, Node, SymId};
use crate::schedule::{Binding, Schedule};

/// One statement of an emitted function body (after the input loads).
pub(super) enum Statement {
    /// `let name = definition;` (or the `sincos` pair statement).
    Let(ExprId),
    /// `output[k] = expression;` for output argument `.0`, slot `.1`.
    Write(usize, usize, ExprId),
}

/// The statements after the loads, and where each output's group begins.
pub(super) struct Sequence {
    /// Statements in body order.
    pub(super) statements: Vec<Statement>,
    /// `(statement index, output index)`: the first statement of each output's group
    /// (its first `let` or write), in compute order; outputs with no statements are
    /// absent.
    pub(super) group_starts: Vec<(usize, usize)>,
}

/// Input slot `(argument, index)` of every input symbol, checking that each slot holds
/// a distinct symbol and that argument names are identifiers.
pub(super) fn input_slots(
    ctx: &Context,
    f: &Function,
) -> Result<HashMap<SymId, (usize, usize)>, EmitError> {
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
    Ok(slot_of)
}

/// sin/cos pairs of one argument: both bound as `let`s, written once at the first of
/// the two. Returns each member's partner.
pub(super) fn pair_sincos(
    ctx: &Context,
    schedule: &mut Schedule,
    pos: &HashMap<ExprId, usize>,
) -> HashMap<ExprId, ExprId> {
    let mut partner: HashMap<ExprId, ExprId> = HashMap::new();
    for &e in &schedule.order {
        if let Node::Sin(a) = ctx.node(e)
            && let Some(c) = ctx.find(&Node::Cos(a))
            && pos.contains_key(&c)
        {
            schedule.bindings[pos[&e]] = Binding::Let;
            schedule.bindings[pos[&c]] = Binding::Let;
            partner.insert(e, c);
            partner.insert(c, e);
        }
    }
    partner
}

/// Output indices in compute order: the outputs named in `names` first, then the
/// others in signature order. A name that is no output of `f` is an error.
pub(super) fn output_order(f: &Function, names: &[String]) -> Result<Vec<usize>, EmitError> {
    let mut order: Vec<usize> = Vec::new();
    for name in names {
        let i = f
            .outputs
            .iter()
            .position(|o| &o.name == name)
            .ok_or_else(|| EmitError::UnknownOutput {
                function: f.name.clone(),
                output: name.clone(),
            })?;
        if !order.contains(&i) {
            order.push(i);
        }
    }
    for i in 0..f.outputs.len() {
        if !order.contains(&i) {
            order.push(i);
        }
    }
    Ok(order)
}

/// Statement order: output by output, each preceded by the `let`s it still needs
/// (depth-first, operands in order). Temporaries are then consumed soon after they
/// are made, which keeps few values live at once (fewer register spills than
/// computing every `let` before the first output).
pub(super) fn sequence(
    ctx: &Context,
    f: &Function,
    order: &[usize],
    is_let: impl Fn(ExprId) -> bool,
    sincos_partner: &HashMap<ExprId, ExprId>,
) -> Sequence {
    let mut statements: Vec<Statement> = Vec::new();
    let mut group_starts = Vec::new();
    let mut done: HashSet<ExprId> = HashSet::new();
    for &ai in order {
        let start = statements.len();
        for (k, &root) in f.outputs[ai].exprs.iter().enumerate() {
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
                    statements.push(Statement::Let(e));
                }
            }
            statements.push(Statement::Write(ai, k, root));
        }
        if statements.len() > start {
            group_starts.push((start, ai));
        }
    }
    Sequence {
        statements,
        group_starts,
    }
}

/// Names of inputs and temporaries, and the loads of the inputs used.
pub(super) struct Names {
    /// The name of every input and `let` node.
    pub(super) names: HashMap<ExprId, Ident>,
    /// `let name = arg[slot];` for each input symbol used, with `(argument, slot)`.
    pub(super) loads: Vec<(TokenStream, usize, usize)>,
    /// Which input arguments any load reads.
    pub(super) used_inputs: Vec<bool>,
}

/// A name not yet taken: `wanted`, or `wanted_2`, `wanted_3`, ….
fn fresh(wanted: String, taken: &mut HashSet<String>) -> Result<Ident, EmitError> {
    let mut name = wanted.clone();
    let mut extra = 1;
    while !taken.insert(name.clone()) {
        extra += 1;
        name = format!("{wanted}_{extra}");
    }
    ident(&name)
}

/// Names: inputs keep their symbol names; temporaries are named after their origin
/// where that is obvious (`s_q4 = q4.sin()`), numbered in statement order otherwise.
pub(super) fn names(
    ctx: &Context,
    f: &Function,
    schedule: &Schedule,
    slot_of: &HashMap<SymId, (usize, usize)>,
    sequence: &[Statement],
    sincos_partner: &HashMap<ExprId, ExprId>,
) -> Result<Names, EmitError> {
    let mut taken: HashSet<String> = f
        .inputs
        .iter()
        .map(|i| i.name.clone())
        .chain(f.outputs.iter().map(|o| o.name.clone()))
        .collect();
    let mut names: HashMap<ExprId, Ident> = HashMap::new();
    let mut loads = Vec::new();
    let mut used_inputs = vec![false; f.inputs.len()];
    for (k, &e) in schedule.order.iter().enumerate() {
        if let (Binding::Input, Node::Sym(s)) = (schedule.bindings[k], ctx.node(e)) {
            let id = fresh(ctx.symbol_name(s).to_owned(), &mut taken)?;
            let &(ai, slot) = slot_of.get(&s).ok_or_else(|| EmitError::SymbolNotInput {
                function: f.name.clone(),
                symbol: ctx.symbol_name(s).to_owned(),
            })?;
            used_inputs[ai] = true;
            let arg = ident(&f.inputs[ai].name)?;
            let lit = Literal::usize_unsuffixed(slot);
            loads.push((quote!(let #id = #arg[#lit];), ai, slot));
            names.insert(e, id);
        }
    }
    let mut counter = 0usize;
    for st in sequence {
        let Statement::Let(e) = *st else { continue };
        for e in std::iter::once(e).chain(sincos_partner.get(&e).copied()) {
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
    }
    Ok(Names {
        names,
        loads,
        used_inputs,
    })
}
