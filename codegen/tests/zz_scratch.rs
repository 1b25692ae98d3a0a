mod common;
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::TestRunner;
fn count(a: &common::Ast) -> usize { let s = format!("{a:?}"); s.matches('(').count() }
#[test]
fn sizes() {
    let mut r = TestRunner::deterministic();
    let s = common::ast(6);
    let mut v: Vec<usize> = (0..1000).map(|_| count(&s.new_tree(&mut r).unwrap().current())).collect();
    v.sort();
    eprintln!("median {} p90 {} max {} mean {}", v[500], v[900], v[999], v.iter().sum::<usize>() as f64/1000.0);
}
