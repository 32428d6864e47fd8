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
//! for them, so the section is the model with those two rates at their reference values.
//!
//! The lag model of a model file with a `[lag]` table goes into JSBSim as well: its state
//! `x_j' = -b_j x_j + r_j u'` (`rom::lag`) is `(r_j / b_j)` times the first-order lag
//! `b_j / (s + b_j)` of the input's rate `u'`, and in time that is JSBSim's `<lag_filter>`
//! `C1 / (s + C1)` with `C1 = 2 V b_j / c`, a property computed every frame from the airspeed
//! (JSBSim filters accept a property as a coefficient). The filters live in a `<system>` file
//! the aircraft includes beside its aerodynamics; the functions then use the lag model's
//! `a0` and `a1`, its static remainder `c2 u^2 + c3 u^3` if it has one, and add `(r_j / b_j)`
//! times each filter's output. With `RomKind::Taylor`
//! the functions are the Taylor derivatives (the lag model's quasi-steady limit) and the file
//! says the lags are left out. The model's Cm is about its pivot, JSBSim's about the aerodynamic reference point: the
//! aircraft's `AERORP` must be at the pivot. The file states both in comments, with the
//! `<metrics>` the chord and span imply (a rectangular wing of the section, `S = c b`).

use std::fmt::Write;

use crate::output::xml;
use crate::rom::{LagInput, LagModel, ModelFile, RomKind};
use crate::sensitivity::{Coefficient, Parameter};

/// The largest chord or span accepted, feet: a tenth again beyond any aircraft built (the
/// largest span flown is about 385 ft); `--chord-ft 1e300` wrote `inf` into the wing area.
const MAX_LENGTH_FT: f64 = 1e4;

/// The wing the section is flown as: chord and span in feet, in (0, [`MAX_LENGTH_FT`]].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WingGeometry {
    chord_ft: f64,
    span_ft: f64,
}

impl WingGeometry {
    /// A rectangular wing of chord `chord_ft` and span `span_ft` (feet); an error names the
    /// option and its range.
    pub fn new(chord_ft: f64, span_ft: f64) -> Result<Self, String> {
        for (name, value) in [("chord", chord_ft), ("span", span_ft)] {
            if !(value > 0.0 && value <= MAX_LENGTH_FT) {
                return Err(format!(
                    "--{name}-ft {value:?}: the {name} must be a length in feet in (0, \
                     {MAX_LENGTH_FT}]"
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

/// What an export writes: the `<aerodynamics>` element and, for the lag model, the
/// `<system>` that carries its lag states.
#[derive(Debug, Clone, PartialEq)]
pub struct JsbsimExport {
    /// The `<aerodynamics>` element.
    pub aerodynamics: String,
    /// The `<system>` of lag filters, for [`RomKind::Lag`].
    pub system: Option<String>,
}

/// A term `value * (expression)` of a coefficient's sum.
fn term(value: f64, expression: &str) -> String {
    format!(
        "      <product>\n        <value>{}</value>\n{expression}      </product>\n",
        number(value)
    )
}

/// `property - reference`, as the inner part of a [`term`].
fn deviation(property: &str, reference: f64) -> String {
    format!(
        "        <difference>\n          {property}\n          <value>{}</value>\n        \
         </difference>\n",
        number(reference)
    )
}

/// `<property>a</property>` times `<property>b</property>`.
fn product_of(a: &str, b: &str) -> String {
    format!("<product><property>{a}</property><property>{b}</property></product>")
}

/// The property of the lag filter of root `j` of coefficient `c`'s function of input `u`.
fn lag_property(c: Coefficient, u: LagInput, j: usize) -> String {
    format!("aero/lag/{}-{}-{j}", jsbsim_name(c), u.name())
}

/// The filters' inputs, the rates `u'` of the lag model (`d/ds`, `s = 2 V t / c`):
/// `alpha_dot c/(2V)` and `q_dot (c/(2V))^2`, the rate of `q^` at constant speed as in the
/// model's own kinematics.
const ALPHA_RATE: &str = "aero/lag/alpha-rate";
const Q_RATE: &str = "aero/lag/q-rate";
/// The effective angle of the static remainder ([`LagRom::coefficients`](crate::rom::LagRom::coefficients)).
const EFFECTIVE_ALPHA: &str = "aero/aerosens/alpha-effective-rad";

/// The `<aerodynamics>` element for `model` flown as the wing `wing`, as the quasi-steady
/// Taylor model or as the lag model (`kind`); `origin` names the model file in the header
/// comment and `system_file` the file name (without `.xml`) of the lag system the aircraft
/// must include. An error when the lag model is asked for and the model has none.
pub fn aerodynamics_xml(
    model: &ModelFile,
    origin: &str,
    wing: WingGeometry,
    kind: RomKind,
    system_file: &str,
) -> Result<JsbsimExport, String> {
    let lag = match kind {
        RomKind::Taylor => None,
        RomKind::Lag => Some(model.lag_model().ok_or_else(|| {
            format!("{origin} has no [lag] table: export it with --rom-kind taylor")
        })?),
    };
    let p = &model.provenance;
    let v = &model.validity;
    let r = &model.reference;
    let reference = model.reference_state();
    let mut x = String::new();
    let _ = writeln!(x, "<?xml version=\"1.0\"?>");
    let left_out = |c: Coefficient| match &lag {
        Some(lag) => [
            lag.function(c, LagInput::Alpha).a2,
            lag.function(c, LagInput::Q).a1,
        ],
        None => [
            model.derivatives.get(c, Parameter::AlphaDdot),
            model.derivatives.get(c, Parameter::QDot),
        ],
    };
    let [cl, cd, cm] = Coefficient::ALL.map(|c| left_out(c).map(number));
    let form = match &lag {
        Some(_) => format!(
            "The lag model: C = C_ref + a0 (alpha - alpha_ref) + a1 alpha_dot c/(2V)\n         \
             + sum_j (r_j / b_j) L_j(alpha') + a0_q (q c/(2V) - q^_ref)\n         \
             + sum_j (r_j / b_j) L_j(q^') + c2 u_e^2 + c3 u_e^3, the last two the static \
             remainder\n     of the steady curve (0 without one) in the effective angle u_e = \
             (the linear CL terms) / CL_alpha,\n     {EFFECTIVE_ALPHA};     L_j a first-order lag of root b_j in s = 2 V t / c, the lag \
             filter C1 / (s + C1), C1 = 2 V b_j / c,\n     of the system {system_file}.xml: \
             the aircraft must include it, <system file=\"{system_file}\"/>.\n     Left out: \
             the alpha_ddot term a2 and the q_dot term a1_q (JSBSim has no standard\n     \
             property for these rates). For reference"
        ),
        None => "C = C_ref + C_alpha (alpha - alpha_ref) + C_q (q c/(2V) - q^_ref)\n         \
                 + C_alphadot (alpha_dot c/(2V) - alpha_dot^_ref), per rad and per \
                 non-dimensional rate.\n     Left out: the alpha_ddot and q_dot terms (JSBSim \
                 has no standard property for these\n     rates); this is the model with both \
                 at their reference values. For reference"
            .to_string(),
    };
    let header = format!(
        "JSBSim aerodynamics from the aerosens model {origin}\n     \
         (scenario {}, grid {} x {}, {}; aerosens {} commit {}, built {}).\n     \
         Valid for M = {}, alpha in [{}, {}] deg, pivot ({}, {}) chords.\n\n     \
         {form}:\n     \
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
        cl[0],
        cl[1],
        cd[0],
        cd[1],
        cm[0],
        cm[1],
        number(wing.area_sqft()),
        number(wing.span_ft),
        number(wing.chord_ft),
    );
    let _ = writeln!(x, "<!-- {} -->", xml::comment(&header));
    if let (Some(section), None) = (&model.lag, &lag) {
        let states: usize = model.lag_model().map_or(0, |m| m.state_count());
        let _ = writeln!(
            x,
            "<!-- Left out: the lag model of the [lag] table ({states} lag states, fitted over \
             k in [{}, {}]).\n     The functions below are its quasi-steady limit, the \
             Taylor derivatives of the\n     model file; JSBSim flies them without the \
             aerodynamic lags. -->",
            number(section.k_range[0]),
            number(section.k_range[1])
        );
    }
    let _ = writeln!(x, "<aerodynamics>");
    let g_ref = |g: Parameter| reference.parameters[g.index()];
    let alpha = deviation(
        "<property>aero/alpha-rad</property>",
        g_ref(Parameter::Alpha),
    );
    let q_hat = deviation(
        &product_of("velocities/q-aero-rad_sec", "aero/ci2vel"),
        g_ref(Parameter::Q),
    );
    let alpha_dot_hat = deviation(
        &product_of("aero/alphadot-rad_sec", "aero/ci2vel"),
        g_ref(Parameter::AlphaDot),
    );
    let linear_terms = |c: Coefficient, lag: &LagModel| {
        let (fa, fq) = (
            lag.function(c, LagInput::Alpha),
            lag.function(c, LagInput::Q),
        );
        let mut terms = term(fa.a0, &alpha) + &term(fq.a0, &q_hat) + &term(fa.a1, &alpha_dot_hat);
        for (u, f) in [(LagInput::Alpha, fa), (LagInput::Q, fq)] {
            for (j, (b, r)) in f.poles.iter().zip(&f.residues).enumerate() {
                let filter = format!("        <property>{}</property>\n", lag_property(c, u, j));
                terms += &term(r / b, &filter);
            }
        }
        terms
    };
    let curved = lag
        .as_ref()
        .filter(|lag| lag.static_remainder != [[0.0; 2]; 3]);
    if let Some(lag) = curved {
        let lift_slope = lag.function(Coefficient::Cl, LagInput::Alpha).a0;
        let _ = write!(
            x,
            "  <function name=\"{EFFECTIVE_ALPHA}\">\n    <description>the effective angle \
             u_e of the static remainder, the linear CL terms over CL_alpha (rad)</description>\n    \
             <product>\n      <value>{}</value>\n      <sum>\n{}      </sum>\n    </product>\n  \
             </function>\n",
            number(1.0 / lift_slope),
            linear_terms(Coefficient::Cl, lag)
        );
    }
    let effective = format!("        <property>{EFFECTIVE_ALPHA}</property>\n");
    for c in Coefficient::ALL {
        let c_ref = match c {
            Coefficient::Cl => r.cl,
            Coefficient::Cd => r.cd,
            Coefficient::Cm => r.cm,
        };
        let name = jsbsim_name(c);
        let mut terms = String::new();
        match &lag {
            None => {
                let d = |g: Parameter| model.derivatives.get(c, g);
                terms += &term(d(Parameter::Alpha), &alpha);
                terms += &term(d(Parameter::Q), &q_hat);
                terms += &term(d(Parameter::AlphaDot), &alpha_dot_hat);
            }
            Some(lag) => {
                terms += &linear_terms(c, lag);
                let ci = Coefficient::ALL
                    .iter()
                    .position(|&x| x == c)
                    .expect("listed");
                for (power, coefficient) in [
                    (2, lag.static_remainder[ci][0]),
                    (3, lag.static_remainder[ci][1]),
                ] {
                    if coefficient != 0.0 {
                        let expression = format!(
                            "        <pow>\n{effective}        <value>{power}</value>\n        </pow>\n"
                        );
                        terms += &term(coefficient, &expression);
                    }
                }
            }
        }
        let _ = write!(
            x,
            "  <function name=\"aero/coefficient/{name}_total\">\n    <description>{name} of \
             the aerosens model (non-dimensional)</description>\n    <sum>\n      \
             <value>{}</value>\n{terms}    </sum>\n  </function>\n",
            number(c_ref)
        );
    }
    x += &axes_xml();
    let _ = writeln!(x, "</aerodynamics>");
    let system = lag.as_ref().map(|lag| lag_system_xml(lag, origin, wing));
    Ok(JsbsimExport {
        aerodynamics: x,
        system,
    })
}

/// The `<system>` of the lag model's states: the inputs' rates, then per root of every
/// function a `<lag_filter>` whose `C1 = 2 V b_j / c` follows the airspeed. The filters start
/// at 0, which is the lag model at rest ([`LagRom::at_rest`](crate::rom::LagRom::at_rest)).
fn lag_system_xml(lag: &LagModel, origin: &str, wing: WingGeometry) -> String {
    let mut x = String::new();
    let _ = writeln!(x, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        x,
        "<!-- {} -->",
        xml::comment(&format!(
            "The lag states of the aerosens lag model {origin}, for its JSBSim aerodynamics.\n     \
             Each filter is the lag b_j / (s + b_j) in s = 2 V t / c of an input's rate, \
             with C1 = 2 V b_j / c\n     (chord {} ft).",
            number(wing.chord_ft)
        ))
    );
    let _ = writeln!(x, "<system name=\"aerosens-lags\">");
    let _ = writeln!(x, "  <channel name=\"aerodynamic lags\">");
    for (rate, expression) in [
        (
            ALPHA_RATE,
            product_of("aero/alphadot-rad_sec", "aero/ci2vel"),
        ),
        (
            Q_RATE,
            "<product><property>accelerations/qdot-rad_sec2</property>\
             <property>aero/ci2vel</property><property>aero/ci2vel</property></product>"
                .to_string(),
        ),
    ] {
        let _ = writeln!(
            x,
            "    <fcs_function name=\"{rate}\">\n      <function>{expression}</function>\n    \
             </fcs_function>"
        );
    }
    for c in Coefficient::ALL {
        for u in LagInput::ALL {
            let input = match u {
                LagInput::Alpha => ALPHA_RATE,
                LagInput::Q => Q_RATE,
            };
            for (j, b) in lag.function(c, u).poles.iter().enumerate() {
                let filter = lag_property(c, u, j);
                let _ = writeln!(
                    x,
                    "    <fcs_function name=\"{filter}-c1\">\n      <function><product>\
                     <value>{}</value><property>velocities/vt-fps</property></product>\
                     </function>\n    </fcs_function>\n    <lag_filter name=\"{filter}\">\n      \
                     <input>{input}</input>\n      <c1>{filter}-c1</c1>\n    </lag_filter>",
                    number(2.0 * b / wing.chord_ft)
                );
            }
        }
    }
    let _ = writeln!(x, "  </channel>");
    let _ = writeln!(x, "</system>");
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
