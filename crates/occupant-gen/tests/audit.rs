//! The audit report is deterministic (two independent derivations give the same bytes)
//! and labels every output: each entry of G's upper triangle and each f_free row (in
//! `dynamics` and again in the fused `dynamics_measures`), each joint-vector value,
//! each measure and its gradient entries, both solves' accelerations and pivots (the
//! sparse `solve` and `solve_structured`) and the structured solve's partial-velocity
//! blocks (in `dynamics` and `dynamics_measures`), by the names of the roadmap.

use occupant_gen::{Layout, Model, audit};

#[test]
fn audit_is_deterministic_and_labels_every_output() {
    for n in [1, 3] {
        let a = audit::report(&Model::new(n)).expect("report");
        let b = audit::report(&Model::new(n)).expect("report");
        assert!(a == b, "n = {n}: two derivations give different reports");
        let lay = Layout::new(n);
        let nq = lay.nq();
        let g_labels = a
            .lines()
            .filter(|l| l.trim_start().starts_with("// G["))
            .count();
        assert_eq!(
            g_labels,
            2 * nq * (nq + 1) / 2,
            "n = {n}: G entries labelled"
        );
        let f_labels = a
            .lines()
            .filter(|l| l.trim_start().starts_with("// f_free["))
            .count();
        assert_eq!(f_labels, 2 * nq, "n = {n}: f_free rows labelled");
        let count = |prefix: &str| {
            a.lines()
                .filter(|l| l.trim_start().starts_with(prefix))
                .count()
        };
        assert_eq!(
            count("// q̈["),
            2 * nq,
            "n = {n}: both solves' outputs labelled"
        );
        assert_eq!(
            count("// pivot "),
            2 * nq,
            "n = {n}: both solves' pivots labelled"
        );
        // 9n + 9 block entries: P_1..P_{n-1}, C_h, R, in both functions that write them.
        let p_blocks = a
            .lines()
            .filter(|l| {
                let rest = l.trim_start().strip_prefix("// P_");
                rest.is_some_and(|r| r.starts_with(|c: char| c.is_ascii_digit()))
            })
            .count();
        let blocks = p_blocks + count("// C_h[") + count("// R[");
        assert_eq!(blocks, 2 * (9 * n + 9), "n = {n}: solve blocks labelled");
        for name in ["neck_l", "neck_Sp", "psi_h_el"] {
            assert!(
                a.contains(&format!("// {name}\n")),
                "n = {n}: measure {name} labelled"
            );
            assert!(
                a.contains(&format!("// ∂ {name} / ∂ ")),
                "n = {n}: gradient of {name}"
            );
        }
        for c in lay.coordinates() {
            assert!(
                a.contains(&format!("// f_free[{}]", c.name)),
                "n = {n}: no f_free[{}]",
                c.name
            );
        }
        assert!(
            a.contains("// neck.D12"),
            "n = {n}: neck joint vector labelled"
        );
        assert!(
            a.contains("// § G: ∂²T/∂q̇_k∂q̇_l") && a.contains("// § f_free: "),
            "n = {n}: section labels of the function table"
        );
        for section in ["(5.1)", "(5.2)", "4.6.2", "4.6.45", "4.7.28", "4.3.6"] {
            assert!(a.contains(section), "n = {n}: provenance {section} missing");
        }
    }
}
