//! A model's variable table as its build.rs generates it from modelDescription.xml (see
//! `fmi_export::build`): what the layer checks every get and set against before the model sees
//! them.

/// The FMI 2.0 value types (FMI 3.0 adds its own with its face).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Real,
    Integer,
    Boolean,
    /// Declared by no variable yet; the fmi2Get/SetString calls check against it.
    String,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Input,
    Parameter,
    CalculatedParameter,
    Output,
    /// Model Exchange: the derivative of a continuous state (the only local variables).
    Local,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

#[derive(Clone, Copy, Debug)]
pub struct Variable {
    pub name: &'static str,
    pub vr: u32,
    pub kind: Kind,
    pub causality: Causality,
    pub variability: Variability,
    /// The start value (Integer and Boolean as numbers); inputs and parameters only.
    pub start: Option<f64>,
    /// The unit and the description as the XML writes them ("" where it has none).
    pub unit: &'static str,
    pub description: &'static str,
}

impl Variable {
    /// How messages name a variable.
    pub fn describe(&self) -> String {
        format!("`{}` (value reference {})", self.name, self.vr)
    }
}

/// What modelDescription.xml says, as far as the layer needs it.
#[derive(Debug)]
pub struct Description {
    pub guid: &'static str,
    pub model_identifier: &'static str,
    /// At most 64 (the layer keeps them as bits).
    pub log_categories: &'static [&'static str],
    pub default_stop_time: Option<f64>,
    pub default_step_size: Option<f64>,
    pub default_tolerance: Option<f64>,
    /// In the order of the XML (ScalarVariable index − 1).
    pub variables: &'static [Variable],
    /// A dense table from value reference to row of `variables` (`u16::MAX`: no variable).
    pub row_of_vr: &'static [u16],
    /// The XML declares `<ModelExchange>` (the layer then instantiates that type too).
    pub model_exchange: bool,
    /// Model Exchange: the number of continuous states (of derivatives in the ModelStructure).
    pub continuous_states: usize,
    /// Model Exchange: numberOfEventIndicators.
    pub event_indicators: usize,
}

impl Description {
    /// The variable with value reference `vr`.
    pub fn by_vr(&self, vr: u32) -> Option<&'static Variable> {
        let row = *self.row_of_vr.get(vr as usize)?;
        self.variables.get(row as usize)
    }

    pub fn of(&self, causality: Causality) -> impl Iterator<Item = &'static Variable> {
        self.variables.iter().filter(move |v| v.causality == causality)
    }

    /// The bit of a log category, if the XML declares it.
    pub fn category_bit(&self, category: &str) -> Option<u64> {
        self.log_categories.iter().position(|c| *c == category).map(|i| 1 << i)
    }

    /// The bits of every declared category.
    pub fn all_categories(&self) -> u64 {
        // At most 64 categories: the build helper refuses more.
        match self.log_categories.len() {
            0 => 0,
            n => u64::MAX >> (64 - n),
        }
    }
}

/// `a == b` in a const context: the generated tables are bound to a model's own names by
/// const evaluation, so a name the model does not know fails the build.
pub const fn same(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// The index of `name` in `names`, in a const context (`None` if absent).
pub const fn position(names: &[&str], name: &str) -> Option<usize> {
    let mut i = 0;
    while i < names.len() {
        if same(names[i], name) {
            return Some(i);
        }
        i += 1;
    }
    None
}
