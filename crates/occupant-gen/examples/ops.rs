//! Print op counts of G + f_free, of the sparse solve and of the structured solve for n = 1..10, and the time
//! to generate each.
fn main() {
    for n in 1..=10 {
        let t0 = std::time::Instant::now();
        let m = occupant_gen::Model::new(n);
        let roots: Vec<_> = m.g_upper.iter().chain(&m.f_free).copied().collect();
        let raw: Vec<_> = m.g_upper_raw.iter().chain(&m.f_free_raw).copied().collect();
        let g_only = m.cx.ops_after_cse(&m.g_upper);
        let f_only = m.cx.ops_after_cse(&m.f_free);
        let after = m.cx.ops_after_cse(&roots);
        let with_params = m.cx.ops_after_cse(&raw);
        let derived = m.cx.ops_after_cse(&m.derived.definitions);
        let t1 = t0.elapsed();
        let file = occupant_gen::kernel_file::render(&m).unwrap();
        let solve = file.ops.iter().find(|o| o.0 == "solve").expect("solve");
        let structured = file
            .ops
            .iter()
            .find(|o| o.0 == "solve_structured")
            .expect("solve_structured");
        println!(
            "n={n}: G+f {} (G {} f {}) | with param work {} | derived {} ({} syms) | solve {} (dense LDLT {}, structured {}) | nodes {} | derive {:.3}s total {:.3}s | file {} KiB",
            after.total(),
            g_only.total(),
            f_only.total(),
            with_params.total(),
            derived.total(),
            m.derived.symbols.len(),
            solve.2.total(),
            solve.1.total(),
            structured.2.total(),
            m.cx.len(),
            t1.as_secs_f64(),
            t0.elapsed().as_secs_f64(),
            file.contents.len() / 1024
        );
    }
}
