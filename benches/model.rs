//! Benchmark placeholder.
mod common;
fn main() {}
