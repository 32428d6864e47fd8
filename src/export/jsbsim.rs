//! The `<aerodynamics>` section of a JSBSim aircraft from a model file.
//!
//! Each coefficient is a JSBSim function of JSBSim's own properties, the model's
//! `C = C_ref + C_alpha (alpha - alpha_ref) + C_q (q^ - q^_ref) + C_alphadot (alpha_dot^ -
//! alpha_dot^_ref)` with `alpha = aero/alpha-rad`, `q^ = velocities/q-aero-rad_sec *
//! aero/ci2vel` and `alpha_dot^ = aero/alphadot-rad_sec * aero/ci2vel`
//! (`aero/ci2vel = cbar / (2 V)`):
//!
//! - `aero/coefficient/CL_total`, `aero/coefficient/CD_total`, `aero/coefficient/Cm_total`: the
//!   non-dimensional coefficients;
//! - axis `LIFT`: `aero/force/L_total = aero/qbar-psf * metrics/Sw-sqft * CL_total`;
//! - axis `DRAG`: `aero/force/D_total = aero/qbar-psf * metrics/Sw-sqft * CD_total`;
//! - axis `PITCH`: `aero/moment/m_total = aero/qbar-psf * metrics/Sw-sqft * metrics/cbarw-ft *
//!   Cm_total`.
//!
//! The second-rate terms (`alpha_ddot`, `q_dot`) are left out: JSBSim has no standard property
//! for them, so the section is the model with those two rates at their reference values. The
//! lag states of a model with a `[lag]` table are left out too (a comment in the file says
//! so): the functions are the Taylor derivatives, the lag model's quasi-steady limit. The
//! model's Cm is about its pivot, JSBSim's about the aerodynamic reference point: the
//! aircraft's `AERORP` must be at the pivot. The file states both in comments, with the
//! `<metrics>` the chord and span imply (a rectangular wing of the section, `S = c b`).

use std::fmt::Write;

use crate::output::xml;
use crate::rom::ModelFile;
use crate::sensitivity::{Coefficient, Parameter};

/// The wing the section is flown as: chord and span in feet, both positive and finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WingGeometry {
    chord_ft: f64,
    span_ft: f64,
}

impl WingGeometry {
    /// A rectangular wing of chord `chord_ft` and span `span_ft` (feet); an error names the
    /// value that is not positive and finite.
    pub fn new(chord_ft: f64, span_ft: f64) -> Result<Self, String> {
        for (name, value) in [("chord", chord_ft), ("span", span_ft)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(format!(
                    "the {name} must be a positive, finite length in feet, got {value}"
                ));
            }
        }
        Ok(Self { chord_ft, span_ft })
    }

    /// Chord, feet.
    pub fn chord_ft(&self) -> f64 {
        self.chord_ft
    }

    /// Wing area `S = c b`, square feet.
    pub fn area_sqft(&self) -> f64 {
        self.chord_ft * self.span_ft
    }
}

/// A number as XML text that reads back to the same `f64`: plain decimals for ordinary
/// magnitudes, exponent form for very small or large ones.
pub(crate) fn number(x: f64) -> String {
    if x == 0.0 || (1e-4..1e7).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// The JSBSim name of a coefficient's total: `CL`, `CD`, `Cm`.
fn jsbsim_name(c: Coefficient) -> &'static str {
    match c {
        Coefficient::Cl => "CL",
        Coefficient::Cd => "CD",
        Coefficient::Cm => "Cm",
    }
}

/// The `<aerodynamics>` element for `model` flown as the wing `wing`; `origin` names the model
/// file in the header comment.
pub fn aerodynamics_xml(model: &ModelFile, origin: &str, wing: WingGeometry) -> String {
    let p = &model.provenance;
    let v = &model.validity;
    let r = &model.reference;
    let reference = model.reference_state();
    let mut x = String::new();
    let _ = writeln!(x, "<?xml version=\"1.0\"?>");
    let header = format!(
        "JSBSim aerodynamics from the aerosens model {origin}\n     \
         (scenario {}, grid {} x {}, {}; aerosens {} commit {}, built {}).\n     \
         Valid for M = {}, alpha in [{}, {}] deg, pivot ({}, {}) chords.\n\n     \
         C = C_ref + C_alpha (alpha - alpha_ref) + C_q (q c/(2V) - q^_ref)\n         \
         + C_alphadot (alpha_dot c/(2V) - alpha_dot^_ref), per rad and per non-dimensional rate.\n     \
         Left out: the alpha_ddot and q_dot terms (JSBSim has no standard property for these\n     \
         rates); this is the model with both at their reference values. For reference:\n     \
         CL_alphaddot = {}, CL_qdot = {}, CD_alphaddot = {}, CD_qdot = {},\n     \
         Cm_alphaddot = {}, Cm_qdot = {}.\n\n     \
         Cm is about the pivot, positive nose up: put the aircraft's AERORP at the pivot.\n     \
         The coefficients are the section's; the aircraft's metrics must be those of the wing\n     \
         they were exported for:\n       \
         <wingarea unit=\"FT2\"> {} </wingarea>\n       \
         <wingspan unit=\"FT\"> {} </wingspan>\n       \
         <chord unit=\"FT\"> {} </chord>",
        p.scenario,
        p.ni,
        p.nj,
        p.source,
        p.code_version,
        p.git_commit,
        p.created_utc,
        v.mach,
        v.alpha_deg_range[0],
        v.alpha_deg_range[1],
        v.pivot[0],
        v.pivot[1],
        number(model.derivatives.cl[Parameter::AlphaDdot.index()]),
        number(model.derivatives.cl[Parameter::QDot.index()]),
        number(model.derivatives.cd[Parameter::AlphaDdot.index()]),
        number(model.derivatives.cd[Parameter::QDot.index()]),
        number(model.derivatives.cm[Parameter::AlphaDdot.index()]),
        number(model.derivatives.cm[Parameter::QDot.index()]),
        number(wing.area_sqft()),
        number(wing.span_ft),
        number(wing.chord_ft),
    );
    let _ = writeln!(x, "<!-- {} -->", xml::comment(&header));
    if let Some(lag) = &model.lag {
        let states: usize = model.lag_model().map_or(0, |m| m.state_count());
        let _ = writeln!(
            x,
            "<!-- Left out: the lag model of the [lag] table ({states} lag states, fitted over \
             k in [{}, {}]).\n     The functions below are its quasi-steady limit, the \
             Taylor derivatives of the\n     model file; JSBSim flies them without the \
             aerodynamic lags. -->",
            number(lag.k_range[0]),
            number(lag.k_range[1])
        );
    }
    let _ = writeln!(x, "<aerodynamics>");
    for c in Coefficient::ALL {
        let c_ref = match c {
            Coefficient::Cl => r.cl,
            Coefficient::Cd => r.cd,
            Coefficient::Cm => r.cm,
        };
        let d = |g: Parameter| number(model.derivatives.get(c, g));
        let g_ref = |g: Parameter| number(reference.parameters[g.index()]);
        let name = jsbsim_name(c);
        let _ = write!(
            x,
            r#"  <function name="aero/coefficient/{name}_total">
    <description>{name} of the aerosens model (non-dimensional)</description>
    <sum>
      <value>{c_ref}</value>
      <product>
        <value>{alpha}</value>
        <difference>
          <property>aero/alpha-rad</property>
          <value>{alpha_ref}</value>
        </difference>
      </product>
      <product>
        <value>{q}</value>
        <difference>
          <product>
            <property>velocities/q-aero-rad_sec</property>
            <property>aero/ci2vel</property>
          </product>
          <value>{q_ref}</value>
        </difference>
      </product>
      <product>
        <value>{alphadot}</value>
        <difference>
          <product>
            <property>aero/alphadot-rad_sec</property>
            <property>aero/ci2vel</property>
          </product>
          <value>{alphadot_ref}</value>
        </difference>
      </product>
    </sum>
  </function>
"#,
            c_ref = number(c_ref),
            alpha = d(Parameter::Alpha),
            alpha_ref = g_ref(Parameter::Alpha),
            q = d(Parameter::Q),
            q_ref = g_ref(Parameter::Q),
            alphadot = d(Parameter::AlphaDot),
            alphadot_ref = g_ref(Parameter::AlphaDot),
        );
    }
    x += &axes_xml();
    let _ = writeln!(x, "</aerodynamics>");
    x
}

/// The axes LIFT, DRAG and PITCH: `aero/qbar-psf * metrics/Sw-sqft` times
/// `aero/coefficient/CL_total`, `CD_total`, and `metrics/cbarw-ft * Cm_total`.
pub(crate) fn axes_xml() -> String {
    let mut out = String::new();
    let axes = [
        ("LIFT", "aero/force/L_total", "Lift, lbs", "CL", false),
        ("DRAG", "aero/force/D_total", "Drag, lbs", "CD", false),
        (
            "PITCH",
            "aero/moment/m_total",
            "Pitching moment about AERORP, ft lbs, nose up",
            "Cm",
            true,
        ),
    ];
    for (axis, function, description, coefficient, moment) in axes {
        let chord = if moment {
            "\n        <property>metrics/cbarw-ft</property>"
        } else {
            ""
        };
        let _ = write!(
            out,
            r#"  <axis name="{axis}">
    <function name="{function}">
      <description>{description}</description>
      <product>
        <property>aero/qbar-psf</property>
        <property>metrics/Sw-sqft</property>{chord}
        <property>aero/coefficient/{coefficient}_total</property>
      </product>
    </function>
  </axis>
"#
        );
    }
    out
}
