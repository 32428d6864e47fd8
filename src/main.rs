//! Command-line interface. (Skeleton: filled in by the scenario work.)

fn main() {}
