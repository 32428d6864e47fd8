//! PNG charts. (Skeleton: filled in by the output work.)
