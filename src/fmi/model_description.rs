//! modelDescription.xml generated from the variable table (serde + quick-xml), in the XSD's
//! child order: CoSimulation, UnitDefinitions, LogCategories, DefaultExperiment, ModelVariables,
//! ModelStructure. No generation date, so the checked-in file is reproducible.

use super::model::Capabilities;
use super::units::base_exponents;
use super::variables::{Causality, VarType, VariableTable};
use serde::Serialize;

/// Everything the XML says about one FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct FmuInterface {
    pub model_identifier: String,
    pub description: String,
    pub guid: String,
    pub variables: VariableTable,
    /// For each output in table order, the inputs it depends on directly.
    pub dependencies: Vec<Vec<u32>>,
    pub capabilities: Capabilities,
    pub default_step_s: f64,
    pub default_stop_s: f64,
}

pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    (
        "logStatusError",
        "Errors: a call failed; the message says which value and why",
    ),
    ("logStatusWarning", "Warnings"),
    (
        "logStatusDiscard",
        "Discarded calls: a status this FMU cannot report (steps run synchronously)",
    ),
    (
        "logStatusFatal",
        "Fatal: an internal error; the instance accepts only fmi2FreeInstance afterwards",
    ),
    ("logCalls", "Each FMI call (debug logging)"),
];

#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
struct Md {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'static str,
    #[serde(rename = "@modelName")]
    model_name: String,
    #[serde(rename = "@guid")]
    guid: String,
    #[serde(rename = "@description")]
    description: String,
    #[serde(rename = "@generationTool")]
    generation_tool: String,
    #[serde(rename = "@variableNamingConvention")]
    naming: &'static str,
    #[serde(rename = "@numberOfEventIndicators")]
    event_indicators: u32,
    #[serde(rename = "CoSimulation")]
    co_simulation: CoSim,
    #[serde(rename = "UnitDefinitions")]
    unit_definitions: UnitDefs,
    #[serde(rename = "LogCategories")]
    log_categories: LogCats,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperiment,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    model_structure: ModelStructure,
}

#[derive(Serialize)]
struct CoSim {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: String,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    variable_step: bool,
    #[serde(rename = "@canInterpolateInputs")]
    interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: u32,
    #[serde(rename = "@canRunAsynchronuously")]
    asynchronous: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    no_memory_functions: bool,
    #[serde(rename = "@canGetAndSetFMUstate")]
    get_set_state: bool,
    #[serde(rename = "@canSerializeFMUstate")]
    serialize_state: bool,
    #[serde(rename = "@providesDirectionalDerivative")]
    directional_derivative: bool,
}

#[derive(Serialize)]
struct UnitDefs {
    #[serde(rename = "Unit")]
    units: Vec<Unit>,
}

#[derive(Serialize)]
struct Unit {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "BaseUnit")]
    base: BaseUnit,
}

#[derive(Serialize)]
struct BaseUnit {
    #[serde(rename = "@kg", skip_serializing_if = "Option::is_none")]
    kg: Option<i32>,
    #[serde(rename = "@m", skip_serializing_if = "Option::is_none")]
    m: Option<i32>,
    #[serde(rename = "@s", skip_serializing_if = "Option::is_none")]
    s: Option<i32>,
    #[serde(rename = "@A", skip_serializing_if = "Option::is_none")]
    a: Option<i32>,
}

#[derive(Serialize)]
struct LogCats {
    #[serde(rename = "Category")]
    categories: Vec<Category>,
}

#[derive(Serialize)]
struct Category {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@description")]
    description: String,
}

#[derive(Serialize)]
struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    start: f64,
    #[serde(rename = "@stopTime")]
    stop: f64,
    #[serde(rename = "@stepSize")]
    step: f64,
}

#[derive(Serialize)]
struct ModelVariables {
    #[serde(rename = "ScalarVariable")]
    variables: Vec<ScalarVariable>,
}

#[derive(Serialize)]
struct ScalarVariable {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@description")]
    description: String,
    #[serde(rename = "@causality")]
    causality: &'static str,
    #[serde(rename = "@variability")]
    variability: &'static str,
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
    initial: Option<&'static str>,
    #[serde(rename = "Real", skip_serializing_if = "Option::is_none")]
    real: Option<Real>,
    #[serde(rename = "Integer", skip_serializing_if = "Option::is_none")]
    integer: Option<Integer>,
    #[serde(rename = "Boolean", skip_serializing_if = "Option::is_none")]
    boolean: Option<Boolean>,
}

#[derive(Serialize)]
struct Real {
    #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
    unit: Option<String>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<String>,
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    min: Option<String>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    max: Option<String>,
}

/// An xs:double as Display writes it (shortest round trip), in exponent form outside [1e-5, 1e16) where
/// Display would write hundreds of digits (the smallest normal double of a "> 0" min).
fn xml_double(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && a.is_finite() && !(1e-5..1e16).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

#[derive(Serialize)]
struct Integer {
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<i64>,
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    min: Option<i64>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    max: Option<i64>,
}

#[derive(Serialize)]
struct Boolean {
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<bool>,
}

#[derive(Serialize)]
struct ModelStructure {
    #[serde(rename = "Outputs")]
    outputs: Unknowns,
    #[serde(rename = "InitialUnknowns")]
    initial_unknowns: Unknowns,
}

#[derive(Serialize)]
struct Unknowns {
    #[serde(rename = "Unknown")]
    unknowns: Vec<Unknown>,
}

#[derive(Serialize)]
struct Unknown {
    #[serde(rename = "@index")]
    index: u32,
    /// The inputs (indices) this output depends on directly; empty: none. Absent (initial
    /// unknowns): it may depend on every known, which is the honest statement at initialization.
    #[serde(rename = "@dependencies", skip_serializing_if = "Option::is_none")]
    dependencies: Option<String>,
    #[serde(rename = "@dependenciesKind", skip_serializing_if = "Option::is_none")]
    dependencies_kind: Option<String>,
}

fn nz(v: i32) -> Option<i32> {
    (v != 0).then_some(v)
}

/// The XML text of an interface.
pub fn to_xml(fi: &FmuInterface) -> String {
    let units = fi
        .variables
        .units()
        .into_iter()
        .map(|u| {
            let e = base_exponents(u).unwrap_or([0; 4]);
            Unit {
                name: u.to_string(),
                base: BaseUnit {
                    kg: nz(e[0]),
                    m: nz(e[1]),
                    s: nz(e[2]),
                    a: nz(e[3]),
                },
            }
        })
        .collect();
    let variables = fi
        .variables
        .variables
        .iter()
        .map(|v| ScalarVariable {
            name: v.name.clone(),
            value_reference: v.value_reference,
            description: v.description.clone(),
            causality: v.causality.as_str(),
            variability: v.variability.as_str(),
            initial: match v.causality {
                Causality::Parameter => Some("exact"),
                _ => None,
            },
            real: (v.var_type == VarType::Real).then(|| Real {
                unit: (!v.unit.is_empty()).then(|| v.unit.to_string()),
                start: v.start.map(xml_double),
                min: v.min.map(xml_double),
                max: v.max.map(xml_double),
            }),
            integer: (v.var_type == VarType::Integer).then(|| Integer {
                start: v.start.map(|x| x as i64),
                min: v.min.map(|x| x as i64),
                max: v.max.map(|x| x as i64),
            }),
            boolean: (v.var_type == VarType::Boolean).then(|| Boolean {
                start: v.start.map(|x| x != 0.0),
            }),
        })
        .collect();
    // <Outputs>: every output with exactly the inputs it feeds through from (the model says which);
    // <InitialUnknowns>: the same outputs, free to depend on any known during initialization.
    let outputs: Vec<Unknown> = fi
        .variables
        .outputs()
        .enumerate()
        .map(|(k, v)| {
            let deps = fi.dependencies.get(k).cloned().unwrap_or_default();
            let list: Vec<String> = deps.iter().map(|d| d.to_string()).collect();
            Unknown {
                index: v.value_reference,
                dependencies_kind: (!deps.is_empty()).then(|| vec!["dependent"; deps.len()].join(" ")),
                dependencies: Some(list.join(" ")),
            }
        })
        .collect();
    let initial: Vec<Unknown> = fi
        .variables
        .outputs()
        .map(|v| Unknown {
            index: v.value_reference,
            dependencies: None,
            dependencies_kind: None,
        })
        .collect();
    let md = Md {
        fmi_version: "2.0",
        model_name: fi.model_identifier.clone(),
        guid: fi.guid.clone(),
        description: fi.description.clone(),
        generation_tool: format!("dwt-flutter {}", env!("CARGO_PKG_VERSION")),
        naming: "structured",
        event_indicators: 0,
        co_simulation: CoSim {
            model_identifier: fi.model_identifier.clone(),
            needs_execution_tool: false,
            variable_step: fi.capabilities.variable_step,
            interpolate_inputs: false,
            max_output_derivative_order: 0,
            asynchronous: false,
            once_per_process: false,
            no_memory_functions: true,
            get_set_state: fi.capabilities.can_get_set_state,
            serialize_state: fi.capabilities.can_serialize_state,
            directional_derivative: false,
        },
        unit_definitions: UnitDefs { units },
        log_categories: LogCats {
            categories: LOG_CATEGORIES
                .iter()
                .map(|(n, d)| Category {
                    name: n.to_string(),
                    description: d.to_string(),
                })
                .collect(),
        },
        default_experiment: DefaultExperiment {
            start: 0.0,
            stop: fi.default_stop_s,
            step: fi.default_step_s,
        },
        model_variables: ModelVariables { variables },
        model_structure: ModelStructure {
            outputs: Unknowns { unknowns: outputs },
            initial_unknowns: Unknowns { unknowns: initial },
        },
    };
    let mut body = String::new();
    let mut ser = quick_xml::se::Serializer::new(&mut body);
    ser.indent(' ', 2);
    md.serialize(ser).expect("the model description always serialises");
    format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n")
}

#[cfg(test)]
mod tests {
    use super::LOG_CATEGORIES;
    use crate::fmi::instance::{log_category, LOG_CALLS};
    use crate::fmi::types::Status;

    #[test]
    fn every_category_the_fmu_logs_with_is_declared() {
        let declared: Vec<&str> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
        // Instance::log is called with these statuses (OK messages go to logCalls only).
        for s in [Status::Warning, Status::Discard, Status::Error, Status::Fatal] {
            assert!(declared.contains(&log_category(s)), "{} not declared", log_category(s));
        }
        assert!(declared.contains(&LOG_CALLS));
    }
}
