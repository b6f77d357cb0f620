//! The one table of an FMU's variables: the ABI looks values up in it and the model description
//! is generated from it, so the two cannot drift apart.

use serde::Serialize;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "camelCase")]
pub enum Causality {
    Parameter,
    Input,
    Output,
}

impl Causality {
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "camelCase")]
pub enum Variability {
    Fixed,
    Tunable,
    Continuous,
}

impl Variability {
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Continuous => "continuous",
        }
    }
}

/// One Real scalar variable. Value references are 1-based positions in the table, so
/// `index` in the XML and `valueReference` coincide.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RealVariable {
    pub name: String,
    pub value_reference: u32,
    pub causality: Causality,
    pub variability: Variability,
    pub unit: &'static str,
    pub description: String,
    /// Start value (inputs and parameters; outputs are calculated and carry none).
    pub start: Option<f64>,
    pub min: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct VariableTable {
    pub variables: Vec<RealVariable>,
}

impl VariableTable {
    /// Append a variable; its value reference is its 1-based position.
    #[allow(clippy::too_many_arguments)] // one argument per XML attribute reads best at the call sites
    pub fn push(
        &mut self,
        name: impl Into<String>,
        causality: Causality,
        variability: Variability,
        unit: &'static str,
        description: impl Into<String>,
        start: Option<f64>,
        min: Option<f64>,
    ) -> u32 {
        let vr = self.variables.len() as u32 + 1;
        self.variables.push(RealVariable {
            name: name.into(),
            value_reference: vr,
            causality,
            variability,
            unit,
            description: description.into(),
            start,
            min,
        });
        vr
    }

    pub fn get(&self, vr: u32) -> Option<&RealVariable> {
        if vr == 0 {
            return None;
        }
        self.variables.get(vr as usize - 1)
    }

    pub fn by_name(&self, name: &str) -> Option<&RealVariable> {
        self.variables.iter().find(|v| v.name == name)
    }

    pub fn len(&self) -> usize {
        self.variables.len()
    }

    pub fn is_empty(&self) -> bool {
        self.variables.is_empty()
    }

    pub fn outputs(&self) -> impl Iterator<Item = &RealVariable> {
        self.variables.iter().filter(|v| v.causality == Causality::Output)
    }

    /// The units the table uses, in first-use order.
    pub fn units(&self) -> Vec<&'static str> {
        let mut u: Vec<&'static str> = Vec::new();
        for v in &self.variables {
            if !v.unit.is_empty() && !u.contains(&v.unit) {
                u.push(v.unit);
            }
        }
        u
    }
}
