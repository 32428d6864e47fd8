//! O-grid generator. (Skeleton: filled in by the geometry work.)
