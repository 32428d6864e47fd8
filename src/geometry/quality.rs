//! Grid-quality summary. (Skeleton: filled in by the geometry work.)
