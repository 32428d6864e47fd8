//! `modelDescription.xml` (FMI 2.0 Co-Simulation) written from the variable table
//! ([`super::variables`]) and the start values of the packaged resources.

use super::MODEL_IDENTIFIER;
use super::resources::Resources;
use super::variables::{Role, Setting, variables};
use crate::output::xml::escape;

/// The `<DefaultExperiment>` of the scenario's own run, where it has one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    /// The scenario's time step, `c / a_inf`.
    pub step_size: f64,
    /// Its end time.
    pub stop_time: f64,
}

/// The model description of an FMU holding `resources`.
pub fn model_description(resources: &Resources, experiment: Option<DefaultExperiment>) -> String {
    let settings = resources.settings();
    let inputs = resources.start_inputs();
    let scenario = &resources.scenario;
    let mut xml = String::new();
    let mut line = |text: String| {
        xml.push_str(&text);
        xml.push('\n');
    };
    line(r#"<?xml version="1.0" encoding="UTF-8"?>"#.into());
    line(format!(
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{}" description="{}" generationTool="aerosens {}" variableNamingConvention="flat" numberOfEventIndicators="0">"#,
        escape(&scenario.case.name),
        escape(&resources.guid),
        escape(&format!(
            "aerodynamics of an airfoil section from the Euler equations and their \
             sensitivities: {}",
            scenario.case.description
        )),
        env!("CARGO_PKG_VERSION"),
    ));
    line(format!(
        r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="false" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#
    ));
    line("  <LogCategories>".into());
    line(r#"    <Category name="logStatusError" description="errors"/>"#.into());
    line(r#"    <Category name="logAll" description="progress of the CFD"/>"#.into());
    line("  </LogCategories>".into());
    if let Some(e) = experiment {
        line(format!(
            r#"  <DefaultExperiment startTime="0" stopTime="{}" stepSize="{}"/>"#,
            e.stop_time, e.step_size
        ));
    }
    line("  <ModelVariables>".into());
    let mut outputs = vec![];
    for (index, v) in variables().iter().enumerate() {
        let (causality, variability, start) = match v.role {
            Role::Setting(s) => (
                "parameter",
                "fixed",
                Some(match s {
                    Setting::Fidelity => settings.fidelity.name().to_owned(),
                    Setting::RigidBodyInputs => settings.rigid_body_inputs.to_string(),
                    Setting::StepsPerCommunicationStep => {
                        settings.steps_per_communication_step.to_string()
                    }
                    Setting::InnerIterations => settings.inner_iterations.to_string(),
                    Setting::InnerDropOrders => settings.inner_drop_orders.to_string(),
                    Setting::Threads => settings.threads.to_string(),
                }),
            ),
            Role::Input(i) => ("input", "continuous", Some(inputs[i.index()].to_string())),
            Role::Output(_) => {
                outputs.push(index + 1);
                ("output", "continuous", None)
            }
        };
        let initial = if matches!(v.role, Role::Output(_)) {
            r#" initial="calculated""#
        } else {
            ""
        };
        line(format!(
            r#"    <ScalarVariable name="{}" valueReference="{}" description="{}" causality="{causality}" variability="{variability}"{initial}>"#,
            escape(&v.name),
            v.value_reference,
            escape(&v.description),
        ));
        let start = start.map_or_else(String::new, |s| format!(r#" start="{}""#, escape(&s)));
        line(format!("      <{}{start}/>", v.base_type.element()));
        line("    </ScalarVariable>".into());
    }
    line("  </ModelVariables>".into());
    line("  <ModelStructure>".into());
    line("    <Outputs>".into());
    for &i in &outputs {
        line(format!(r#"      <Unknown index="{i}"/>"#));
    }
    line("    </Outputs>".into());
    line("    <InitialUnknowns>".into());
    for &i in &outputs {
        line(format!(r#"      <Unknown index="{i}"/>"#));
    }
    line("    </InitialUnknowns>".into());
    line("  </ModelStructure>".into());
    line("</fmiModelDescription>".into());
    xml
}
