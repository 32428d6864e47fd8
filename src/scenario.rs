//! Scenario files. (Skeleton: filled in by the scenario work.)
