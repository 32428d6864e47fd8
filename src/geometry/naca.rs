//! NACA four-digit symmetric sections. (Skeleton: filled in by the geometry work.)
