//! No build step: the build-dependencies of this crate exist only to unify the features of
//! the proc-macro crates' `syn` (see Cargo.toml).
fn main() {}
