//! The one table of an FMU's variables: the ABI looks values up in it and the model description
//! is generated from it, so the two cannot drift apart. The shared layer checks every get and set
//! against it (type, causality, variability, min/max) before a model sees the value.

use serde::Serialize;

/// The point motions every FMU of the loop exchanges ([U; U̇; Ü] at each point): name stem, unit, what.
pub const POINT_MOTIONS: [(&str, &str, &str); 3] = [
    ("point_displacement", "m", "displacement"),
    ("point_velocity", "m/s", "velocity"),
    ("point_acceleration", "m/s2", "acceleration"),
];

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
    /// A parameter that may change between communication steps (settable in step mode).
    Tunable,
    Continuous,
    /// An Integer or Boolean input or output (changes only at communication points).
    Discrete,
}

impl Variability {
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Continuous => "continuous",
            Variability::Discrete => "discrete",
        }
    }
}

/// The FMI base type of a variable. Values of every type travel through the model as f64 (an
/// Integer is exact in f64; a Boolean is 0 or 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
}

impl VarType {
    pub fn name(self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
        }
    }
}

/// One scalar variable. Value references are 1-based positions in the table (unique over all
/// types), so `index` in the XML and `valueReference` coincide.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub var_type: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub unit: &'static str,
    pub description: String,
    /// Start value (inputs and parameters; outputs are calculated and carry none).
    pub start: Option<f64>,
    /// Inclusive bounds as the XML states them; the shared layer refuses values outside.
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// Strictly > 0, which the XML's inclusive `min` cannot say: declared as min = POSITIVE_MIN, the
    /// description says "> 0", and the shared layer refuses 0 and below with "must be > 0".
    #[serde(skip)]
    pub positive: bool,
}

/// The declared min of a strictly positive variable: the smallest normal double (2.2e-308), so a master
/// sees the bound in the model description; 0, subnormals and negatives are refused.
pub const POSITIVE_MIN: f64 = f64::MIN_POSITIVE;

impl Variable {
    /// A fixed Real parameter with an inclusive min (its value reference is set when pushed).
    pub fn real_parameter(
        name: &str,
        variability: Variability,
        unit: &'static str,
        description: &str,
        start: f64,
        min: f64,
    ) -> Variable {
        Variable {
            name: name.into(),
            value_reference: 0,
            var_type: VarType::Real,
            causality: Causality::Parameter,
            variability,
            unit,
            description: description.into(),
            start: Some(start),
            min: Some(min),
            max: None,
            positive: false,
        }
    }

    /// A continuous Real input held over a communication step.
    pub fn real_input(name: &str, unit: &'static str, description: &str, start: f64) -> Variable {
        Variable {
            name: name.into(),
            value_reference: 0,
            var_type: VarType::Real,
            causality: Causality::Input,
            variability: Variability::Continuous,
            unit,
            description: description.into(),
            start: Some(start),
            min: None,
            max: None,
            positive: false,
        }
    }

    /// The same variable, strictly > 0 (declared min POSITIVE_MIN; the description must say "> 0").
    pub fn positive(mut self) -> Variable {
        self.positive = true;
        self.min = Some(POSITIVE_MIN);
        self
    }

    /// The same variable with an inclusive declared max.
    pub fn at_most(mut self, max: f64) -> Variable {
        self.max = Some(max);
        self
    }

    /// A fixed Integer parameter in [min, max].
    pub fn integer_parameter(name: &str, description: &str, start: i32, min: i32, max: i32) -> Variable {
        Variable {
            name: name.into(),
            value_reference: 0,
            var_type: VarType::Integer,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            unit: "",
            description: description.into(),
            start: Some(start as f64),
            min: Some(min as f64),
            max: Some(max as f64),
            positive: false,
        }
    }

    /// A fixed Boolean parameter (a switch).
    pub fn boolean_parameter(name: &str, description: &str, start: bool) -> Variable {
        Variable {
            name: name.into(),
            value_reference: 0,
            var_type: VarType::Boolean,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            unit: "",
            description: description.into(),
            start: Some(if start { 1.0 } else { 0.0 }),
            min: None,
            max: None,
            positive: false,
        }
    }

    /// Whether `value` may be stored, as a message naming the variable if not.
    pub fn check(&self, value: f64) -> Result<(), String> {
        let name = &self.name;
        let value = Short(value);
        let v = value.0;
        if !v.is_finite() {
            return Err(format!("{name} = {value}: values must be finite"));
        }
        if (self.positive || self.min == Some(POSITIVE_MIN)) && v < POSITIVE_MIN {
            return Err(format!("{name} = {value}: must be > 0"));
        }
        if let Some(lo) = self.min.filter(|lo| v < *lo) {
            return Err(format!("{name} = {value}: must be >= {} (the declared min)", Short(lo)));
        }
        if let Some(hi) = self.max.filter(|hi| v > *hi) {
            return Err(format!("{name} = {value}: must be <= {} (the declared max)", Short(hi)));
        }
        Ok(())
    }
}

/// A number in a message: as Display writes it, in exponent form when that would run to many digits
/// (1e300, not 301 digits).
struct Short(f64);

impl std::fmt::Display for Short {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let a = self.0.abs();
        if a != 0.0 && a.is_finite() && !(1e-5..1e16).contains(&a) {
            write!(f, "{:e}", self.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}

#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct VariableTable {
    pub variables: Vec<Variable>,
}

impl VariableTable {
    /// Append a Real variable; its value reference is its 1-based position.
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
        self.push_var(Variable {
            name: name.into(),
            value_reference: 0,
            var_type: VarType::Real,
            causality,
            variability,
            unit,
            description: description.into(),
            start,
            min,
            max: None,
            positive: false,
        })
    }

    /// Append any variable (its value reference is set here).
    pub fn push_var(&mut self, mut v: Variable) -> u32 {
        let vr = self.variables.len() as u32 + 1;
        v.value_reference = vr;
        self.variables.push(v);
        vr
    }

    pub fn get(&self, vr: u32) -> Option<&Variable> {
        if vr == 0 {
            return None;
        }
        self.variables.get(vr as usize - 1)
    }

    pub fn by_name(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    pub fn len(&self) -> usize {
        self.variables.len()
    }

    pub fn is_empty(&self) -> bool {
        self.variables.is_empty()
    }

    pub fn outputs(&self) -> impl Iterator<Item = &Variable> {
        self.variables.iter().filter(|v| v.causality == Causality::Output)
    }

    pub fn inputs(&self) -> impl Iterator<Item = &Variable> {
        self.variables.iter().filter(|v| v.causality == Causality::Input)
    }

    /// The value references of the variables whose name starts with `prefix` (e.g. "point_velocity[").
    pub fn refs_with_prefix(&self, prefix: &str) -> Vec<u32> {
        self.variables
            .iter()
            .filter(|v| v.name.starts_with(prefix))
            .map(|v| v.value_reference)
            .collect()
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
