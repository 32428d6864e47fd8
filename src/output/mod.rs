//! Outputs in the formats users already open: CSV, VTK (ParaView), PNG, JSON, XML text; the
//! per-cycle analysis of periodic histories ([`cycles`]) for the JSON summary; the lock that
//! keeps a second run out of a results folder ([`lock`]); and the rule every `--out` path
//! follows ([`out_path`]).

pub mod cycles;
pub mod error;
pub mod lock;
pub mod out_path;
pub mod plots;
pub mod summary;
pub mod vtk;
pub mod xml;

pub use error::OutputError;

/// `value` spelled as in TOML (`nan`, `inf`, `-inf` for the non-finite ones; exponent form
/// below 1e-4 and from 1e6 in magnitude, so `1e300` does not print three hundred digits).
pub fn toml_float(value: f64) -> String {
    if value.is_nan() {
        "nan".to_owned()
    } else if value.is_infinite() {
        if value > 0.0 { "inf" } else { "-inf" }.to_owned()
    } else if value != 0.0 && !(1e-4..1e6).contains(&value.abs()) {
        format!("{value:e}")
    } else {
        value.to_string()
    }
}
