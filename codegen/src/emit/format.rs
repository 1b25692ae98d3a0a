//! Formatting through `syn` and `prettyplease`, and comment lines placed at statement
//! boundaries.
//!
//! `prettyplease` prints no ordinary comments (they are not in the syntax tree), so
//! [`format_function`] formats the function, then formats its statements again in
//! runs that each begin at a comment's statement index (each run as the body of a
//! throw-away top-level function, so at the same indentation and width), and checks
//! that the runs, concatenated, are exactly the formatted function's body: statements
//! in a block are printed independently, line by line. The comments go between the
//! runs. The placement is by statement index, known to the emitter, never by
//! searching the emitted text; a formatter that printed statements differently in
//! context would make the check fail (an error, not a misplaced comment).

use proc_macro2::TokenStream;
use quote::quote;

use super::{EmitError, EmittedFunction};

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

/// Format items (no inner doc). Items are printed one after another, so the
/// formatted items of one file are the concatenation of their formatted parts.
pub fn format_items(items: TokenStream) -> Result<String, EmitError> {
    format_file(&[], items)
}

/// The formatted function `f` with comment lines: `(statement index, text)` puts
/// `// text` (at the body's indentation) before statement `index` of
/// [`EmittedFunction::statements`]; several at one index appear in the order given,
/// indices are taken in increasing order, and one past the last statement is ignored.
pub fn format_function(
    f: &EmittedFunction,
    comments: &[(usize, String)],
) -> Result<String, EmitError> {
    let whole = format_items(f.tokens.clone())?;
    let count = f.statements.len();
    let mut starts: Vec<usize> = comments
        .iter()
        .map(|c| c.0)
        .filter(|&i| i < count)
        .collect();
    if count == 0 || starts.is_empty() {
        return Ok(whole);
    }
    starts.push(0);
    starts.sort_unstable();
    starts.dedup();
    let mut runs: Vec<(usize, String)> = Vec::with_capacity(starts.len());
    for (r, &start) in starts.iter().enumerate() {
        let end = starts.get(r + 1).copied().unwrap_or(count);
        runs.push((start, format_run(f, start, end)?));
    }
    let body: String = runs.iter().map(|(_, text)| text.as_str()).collect();
    let suffix = format!("{body}}}\n");
    let Some(head) = whole.strip_suffix(&suffix) else {
        return Err(EmitError::Format(
            "a function's statements formatted alone differ from its formatted body".into(),
        ));
    };
    let mut out = head.to_owned();
    for (start, text) in &runs {
        let indent: String = text.chars().take_while(|c| *c == ' ').collect();
        for (_, text) in comments.iter().filter(|c| c.0 == *start) {
            for l in wrap(text, COMMENT_WIDTH.saturating_sub(indent.len() + 3)) {
                out.push_str(format!("{indent}// {l}").trim_end());
                out.push('\n');
            }
        }
        out.push_str(text);
    }
    out.push_str("}\n");
    Ok(out)
}

/// Comment lines are wrapped to this many columns (indentation included).
const COMMENT_WIDTH: usize = 96;

/// `text` in lines of at most `width` characters where spaces allow (a longer word
/// stays whole), breaking at its own newlines too.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    for para in text.lines() {
        let mut line = String::new();
        for word in para.split(' ').filter(|w| !w.is_empty()) {
            if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
                lines.push(std::mem::take(&mut line));
            }
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(word);
        }
        lines.push(line);
    }
    lines
}

/// Statements `start..end` of `f` as `prettyplease` prints them in a function body:
/// whole lines, each ending in a newline.
fn format_run(f: &EmittedFunction, start: usize, end: usize) -> Result<String, EmitError> {
    let stmts = f.statements[start..end].iter().map(|s| &s.tokens);
    let text = format_items(quote! { fn run() { #(#stmts)* } })?;
    let inner = text
        .strip_prefix("fn run() {\n")
        .and_then(|t| t.strip_suffix("}\n"))
        .ok_or_else(|| EmitError::Format(format!("unexpected run layout: {text}")))?;
    Ok(inner.to_owned())
}
