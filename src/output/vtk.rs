//! VTK structured-grid files. (Skeleton: filled in by the output work.)
