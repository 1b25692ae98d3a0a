//! The kernel file is rendered from the function table: every function of the table
//! is in the file, every function body opens its output groups with the section
//! comment of the table, and rendering twice gives the same bytes.

use occupant_gen::{FunctionTable, Model, kernel_file};

#[test]
fn every_function_has_its_section_comments() {
    let m = Model::new(1);
    let a = kernel_file::render(&m).expect("render").contents;
    let b = kernel_file::render(&Model::new(1))
        .expect("render")
        .contents;
    assert!(a == b, "two renders differ");
    assert!(
        a.contains(
            "//! forward, Y right, Z down; SI units; inertial 3-2-1 Euler angles per body, measured\n"
        ),
        "header"
    );
    assert!(!a.contains("MODEL.md") && !a.contains("../") && !a.contains("JOINT_COLUMNS"));
    let table = FunctionTable::new(&m);
    for spec in &table.functions {
        let name = &spec.function.name;
        let start = a
            .find(&format!("pub fn {name}("))
            .unwrap_or_else(|| panic!("`{name}` is not in the file"));
        let end = start + a[start..].find("\n}\n").expect("function end");
        let body = &a[start..end];
        assert!(
            body.contains("\n    // "),
            "`{name}` has no section comment"
        );
        for o in &spec.function.outputs {
            let label = o
                .section
                .as_deref()
                .expect("every output has a section label");
            let first_word = label.split(' ').next().unwrap();
            assert!(
                body.contains(&format!("    // {first_word}")),
                "`{name}`: no section comment for `{}`",
                o.name
            );
        }
    }
}
