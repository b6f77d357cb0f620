//! DwtSystem.ssp (SSP 1.0): SystemStructure.ssd at the root and the three FMUs of the loop under
//! resources/, wired as DwtLoop wires them inside. Every component input is connected (fmpy's SSP
//! runner reuses another input's source for an unconnected one), so DwtAero's flow_velocity is not a
//! connector: a master sets it as a start value. No ssd:SimulationInformation (SSP 1.1).

use crate::pipeline::fmu_family::Connection;
use serde::Serialize;

#[derive(Serialize)]
#[serde(rename = "ssd:SystemStructureDescription")]
struct Ssd {
    #[serde(rename = "@xmlns:ssd")]
    xmlns_ssd: &'static str,
    #[serde(rename = "@xmlns:ssc")]
    xmlns_ssc: &'static str,
    #[serde(rename = "@version")]
    version: &'static str,
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "ssd:System")]
    system: System,
    #[serde(rename = "ssd:DefaultExperiment")]
    default_experiment: DefaultExperiment,
}

#[derive(Serialize)]
struct System {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@description")]
    description: String,
    #[serde(rename = "ssd:Elements")]
    elements: Elements,
    #[serde(rename = "ssd:Connections")]
    connections: Connections,
}

#[derive(Serialize)]
struct Elements {
    #[serde(rename = "ssd:Component")]
    components: Vec<Component>,
}

#[derive(Serialize)]
struct Component {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@type")]
    kind: &'static str,
    #[serde(rename = "@source")]
    source: String,
    #[serde(rename = "ssd:Connectors")]
    connectors: Connectors,
}

#[derive(Serialize)]
struct Connectors {
    #[serde(rename = "ssd:Connector")]
    connectors: Vec<Connector>,
}

#[derive(Serialize)]
struct Connector {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@kind")]
    kind: &'static str,
    #[serde(rename = "ssc:Real")]
    real: RealType,
}

#[derive(Serialize)]
struct RealType {
    #[serde(rename = "@unit")]
    unit: String,
}

#[derive(Serialize)]
struct Connections {
    #[serde(rename = "ssd:Connection")]
    connections: Vec<Conn>,
}

#[derive(Serialize)]
struct Conn {
    #[serde(rename = "@startElement")]
    start_element: String,
    #[serde(rename = "@startConnector")]
    start_connector: String,
    #[serde(rename = "@endElement")]
    end_element: String,
    #[serde(rename = "@endConnector")]
    end_connector: String,
}

#[derive(Serialize)]
struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    start: f64,
    #[serde(rename = "@stopTime")]
    stop: f64,
}

fn unit_of(var: &str) -> &'static str {
    if var.starts_with("point_displacement") {
        "m"
    } else if var.starts_with("point_velocity") {
        "m/s"
    } else if var.starts_with("point_acceleration") {
        "m/s2"
    } else if var.starts_with("amplifier_voltage") {
        "V"
    } else {
        "N"
    }
}

/// The SystemStructure.ssd text of the wiring `connections` between `components` (in this order).
pub fn system_structure(name: &str, components: &[&str], connections: &[Connection]) -> String {
    let components = components
        .iter()
        .map(|c| {
            let mut connectors: Vec<Connector> = Vec::new();
            for (from, out, to, inp) in connections {
                if from == c && !connectors.iter().any(|k| k.name == *out && k.kind == "output") {
                    connectors.push(Connector {
                        name: out.clone(),
                        kind: "output",
                        real: RealType {
                            unit: unit_of(out).into(),
                        },
                    });
                }
                if to == c {
                    connectors.push(Connector {
                        name: inp.clone(),
                        kind: "input",
                        real: RealType {
                            unit: unit_of(inp).into(),
                        },
                    });
                }
            }
            Component {
                name: c.to_string(),
                kind: "application/x-fmu-sharedlibrary",
                source: format!("resources/{c}.fmu"),
                connectors: Connectors { connectors },
            }
        })
        .collect();
    let ssd = Ssd {
        xmlns_ssd: "http://ssp-standard.org/SSP1/SystemStructureDescription",
        xmlns_ssc: "http://ssp-standard.org/SSP1/SystemStructureCommon",
        version: "1.0",
        name: name.to_string(),
        system: System {
            name: name.to_string(),
            description: "The DWT loop as three FMUs: rig (exciters on the structure), aero (estimator, minimum-state aerodynamics, force mapping) and H-infinity force controller; set DwtAero.flow_velocity as a start value".into(),
            elements: Elements { components },
            connections: Connections {
                connections: connections
                    .iter()
                    .map(|(a, x, b, y)| Conn {
                        start_element: a.clone(),
                        start_connector: x.clone(),
                        end_element: b.clone(),
                        end_connector: y.clone(),
                    })
                    .collect(),
            },
        },
        default_experiment: DefaultExperiment { start: 0.0, stop: 2.0 },
    };
    let mut body = String::new();
    let mut ser = quick_xml::se::Serializer::new(&mut body);
    ser.indent(' ', 2);
    ssd.serialize(ser).expect("the system structure always serialises");
    format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n")
}
