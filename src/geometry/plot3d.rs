//! Plot3D grid files. (Skeleton: filled in by the geometry work.)
