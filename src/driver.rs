//! Running a scenario. (Skeleton.)
