//! Benchmarks for the read stage (filled in by the issue that builds it).

fn main() {}
