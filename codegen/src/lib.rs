//! `codegen`: a general symbolic expression engine that emits flat Rust.
//!
//! It knows nothing of occupants or mechanics. The pipeline is
//!
//! 1. **build** expressions in a [`Context`]: a hash-consed DAG (identical
//!    subexpressions are one node) whose smart constructors simplify as they build
//!    ([`build`]);
//! 2. **differentiate** exactly and memoised, including directional derivatives along
//!    a tangent (`d/dt` along `qdot`) ([`diff`]);
//! 3. **schedule** the outputs into a flat list of `let` statements (CSE made explicit)
//!    and **count** operations before and after sharing ([`schedule`], [`ops`]);
//! 4. **emit** formatted, deterministic Rust through `quote` → `syn` → `prettyplease`
//!    ([`emit`]);
//! 5. or **evaluate** numerically with a [`Tape`] ([`eval`]), the engine's own truth for
//!    tests and a fallback for kernels that were not generated.
//!
//! ```
//! use codegen::Context;
//! let mut cx = Context::new();
//! let x = cx.symbol("x");
//! let s = cx.sin(x);
//! let f = cx.mul(x, s); // x sin x
//! let df = cx.diff(f, x); // sin x + x cos x
//! let v = cx.eval(&[df], &[0.5]);
//! assert!((v[0] - (0.5f64.sin() + 0.5 * 0.5f64.cos())).abs() < 1e-15);
//! ```

pub mod build;
pub mod diff;
pub mod emit;
pub mod eval;
pub mod expr;
pub mod hoist;
pub mod ops;
pub mod schedule;

pub use diff::DirId;
pub use emit::{EmitError, EmittedFunction, Function, Input, Output};
pub use eval::Tape;
pub use expr::{Context, ExprId, Node, SymId};
pub use hoist::Hoisted;
pub use ops::OpCounts;
pub use schedule::Schedule;
