//! Locating a problem in TOML text: key paths, 1-based line and column of a byte
//! offset, and the smallest key or value whose span contains a span (serde's errors
//! carry spans; users want `file:line:col: key: reason`).

use std::ops::Range;

use toml::de::{DeTable, DeValue};

/// `path.key`, or `key` at the top level.
pub(crate) fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_owned()
    } else {
        format!("{path}.{key}")
    }
}

/// 1-based line and column of a byte offset.
pub(crate) fn location(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let col = before.get(line_start..).map_or(0, |s| s.chars().count()) + 1;
    (line, col)
}

/// The field named by serde's "missing field `x`" message.
pub(crate) fn missing_field(message: &str) -> Option<&str> {
    let rest = message.strip_prefix("missing field `")?;
    rest.split('`').next()
}

/// The key path of the smallest key or value whose span contains `span`.
pub(crate) fn key_at(root: &DeTable<'_>, span: &Range<usize>) -> String {
    let mut best: Option<(usize, String)> = None;
    walk_table(root, "", span, &mut best);
    best.map(|(_, p)| p).unwrap_or_default()
}

fn contains(outer: &Range<usize>, inner: &Range<usize>) -> bool {
    outer.start <= inner.start && inner.end <= outer.end && outer.start < outer.end
}

fn consider(
    best: &mut Option<(usize, String)>,
    node: &Range<usize>,
    target: &Range<usize>,
    path: &str,
) {
    if contains(node, target) {
        let len = node.end - node.start;
        if best.as_ref().is_none_or(|(l, _)| len <= *l) {
            *best = Some((len, path.to_owned()));
        }
    }
}

fn walk_table(
    t: &DeTable<'_>,
    path: &str,
    target: &Range<usize>,
    best: &mut Option<(usize, String)>,
) {
    for (k, v) in t.iter() {
        let p = join(path, k.get_ref());
        consider(best, &k.span(), target, &p);
        consider(best, &v.span(), target, &p);
        walk_value(v.get_ref(), &p, target, best);
    }
}

fn walk_value(
    v: &DeValue<'_>,
    path: &str,
    target: &Range<usize>,
    best: &mut Option<(usize, String)>,
) {
    match v {
        DeValue::Table(t) => walk_table(t, path, target, best),
        DeValue::Array(a) => {
            for (i, item) in a.iter().enumerate() {
                let p = format!("{path}[{i}]");
                consider(best, &item.span(), target, &p);
                walk_value(item.get_ref(), &p, target, best);
            }
        }
        _ => {}
    }
}
