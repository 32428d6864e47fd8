//! What several test files share.

/// Overrides that put a scenario on the coarse O-grid of the tests: 48 x 16 cells, far field at
/// 20 chords, a uniform wall spacing of 0.0125 chords.
pub const COARSE_GRID: [&str; 6] = [
    "grid.ni=48",
    "grid.nj=16",
    "grid.wall_spacing=0.0125",
    "grid.leading_edge_spacing=0.0125",
    "grid.trailing_edge_spacing=0.0125",
    "grid.far_field_radius=20",
];
