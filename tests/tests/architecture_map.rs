//! The newcomer test: ARCHITECTURE.md's map from the seed's equations to the code
//! resolves. Every `path` or `path::item` in backticks in the section "Where each
//! equation lives" must name a file (or folder) of the repository, and each `item` an
//! item (`fn`, `struct`, `enum`, `trait`, `const`, `static`, `mod`, `type`) defined
//! in that file. A renamed or moved piece of the model fails here until the map is
//! updated.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace root")
        .to_path_buf()
}

/// The section's text, from its heading to the next `## ` heading.
fn section(doc: &str, heading: &str) -> String {
    let start = doc
        .find(heading)
        .unwrap_or_else(|| panic!("ARCHITECTURE.md has a section {heading:?}"));
    let rest = &doc[start + heading.len()..];
    let end = rest.find("\n## ").unwrap_or(rest.len());
    rest[..end].to_owned()
}

/// Backticked spans that look like repository paths (contain a `/`).
fn references(text: &str) -> Vec<String> {
    text.split('`')
        .skip(1)
        .step_by(2)
        .filter(|s| s.contains('/') && !s.contains(' '))
        .map(str::to_owned)
        .collect()
}

fn defines(source: &str, item: &str) -> bool {
    const KINDS: [&str; 8] = [
        "fn", "struct", "enum", "trait", "const", "static", "mod", "type",
    ];
    source.lines().any(|line| {
        let words: Vec<&str> = line
            .split(|c: char| !(c.is_alphanumeric() || c == '_'))
            .filter(|w| !w.is_empty())
            .collect();
        words
            .windows(2)
            .any(|w| KINDS.contains(&w[0]) && w[1] == item)
    })
}

#[test]
fn every_equation_group_names_a_file_and_item_that_exist() {
    let doc = std::fs::read_to_string(root().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let map = section(&doc, "## Where each equation lives");
    let refs = references(&map);
    assert!(
        refs.len() >= 20,
        "the map names the file of every equation group ({} references found)",
        refs.len()
    );
    let mut missing = Vec::new();
    for r in &refs {
        let (path, item) = match r.split_once("::") {
            Some((p, i)) => (p, Some(i)),
            None => (r.as_str(), None),
        };
        let file = root().join(path);
        if !file.exists() {
            missing.push(format!("{r}: no file {path}"));
            continue;
        }
        if let Some(item) = item {
            let source = std::fs::read_to_string(&file).expect("readable");
            if !defines(&source, item) {
                missing.push(format!("{r}: {path} defines no `{item}`"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "unresolved names:\n{}",
        missing.join("\n")
    );
}

#[test]
fn the_map_covers_every_group_of_the_seeds_equations() {
    let doc = std::fs::read_to_string(root().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let map = section(&doc, "## Where each equation lives").to_lowercase();
    for group in [
        "kinetic energy",
        "mass matrix",
        "generalized bending angle",
        "heading",
        "twist",
        "elastic",
        "neck length",
        "joint stop",
        "muscle",
        "solve",
        "dormand",
        "hamming",
        "impact",
        "forcing",
    ] {
        assert!(map.contains(group), "the map names the file for {group:?}");
    }
}
