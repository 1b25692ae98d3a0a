//! Writing one expression node as Rust tokens: operator precedence and operand
//! position decide the parentheses (floating-point `+` and `*` are not associative,
//! so `a + (b + c)` keeps its parentheses), literals are printed in shortest
//! round-trip form.

use std::collections::HashMap;

use proc_macro2::{Ident, Literal, TokenStream};
use quote::quote;

use crate::expr::{Context, ExprId, Node};
use crate::schedule::{Binding, Schedule};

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
pub(super) enum Prec {
    Sum = 1,
    Product = 2,
    Unary = 3,
    Atom = 4,
}

pub(super) struct Writer<'a> {
    pub(super) ctx: &'a Context,
    pub(super) schedule: &'a Schedule,
    pub(super) pos: HashMap<ExprId, usize>,
    pub(super) names: HashMap<ExprId, Ident>,
    /// `EmitOptions::atan2`, parsed.
    pub(super) atan2: Option<syn::Path>,
}

impl Writer<'_> {
    fn binding(&self, e: ExprId) -> Binding {
        self.schedule.bindings[self.pos[&e]]
    }

    /// The expression for node `e` as written at its use, with its precedence.
    pub(super) fn expr(&self, e: ExprId) -> (TokenStream, Prec) {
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
    pub(super) fn operand(&self, e: ExprId, min: Prec) -> TokenStream {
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
    pub(super) fn definition(&self, e: ExprId) -> (TokenStream, Prec) {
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
