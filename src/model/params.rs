//! Parameters: the physical data of docs/model.md §4 and the quantities derived from them.
//!
//! The calibrated defaults come from `data/paper-params.json` (docs/model.md §4 says what was
//! calibrated and why); every derived quantity is computed here from physical data,
//! with its formula beside it, never typed in.

/// Number of distortion orders carried by the friction model (n = 1..=N_ORDERS).
pub const N_ORDERS: usize = 5;

const PAPER_PARAMS_JSON: &str = include_str!("../../data/paper-params.json");

/// How the shaft's backlash enters the equations of motion (docs/model.md §2).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ClearanceModel {
    /// Method B: discontinuous g/h, switched at located events (the default).
    #[default]
    Exact = 1,
    /// Method A: tanh-smoothed g1/h1 with regularizing factor `s`.
    Tanh = 2,
    /// Quasi-linear model: no clearance, g ≡ 1, h(δ) = δ.
    None = 3,
}

impl ClearanceModel {
    pub fn from_code(code: i64) -> Option<Self> {
        match code {
            1 => Some(Self::Exact),
            2 => Some(Self::Tanh),
            3 => Some(Self::None),
            _ => None,
        }
    }
    pub fn code(self) -> i64 {
        self as i64
    }
    pub fn label(self) -> &'static str {
        match self {
            Self::Exact => "exact events (method B)",
            Self::Tanh => "tanh smoothing (method A)",
            Self::None => "no clearance (quasi-linear)",
        }
    }
}

/// A parameter that was rejected, with the reason.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("parameter `{name}`: {problem}")]
pub struct ParamError {
    pub name: String,
    pub problem: ParamProblem,
}

/// Why a parameter value was rejected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ParamProblem {
    #[error("unknown parameter name")]
    UnknownName,
    #[error("value {0} is not a finite number")]
    NotFinite(f64),
    #[error("must be > 0 (got {0})")]
    NotPositive(f64),
    #[error("must be >= 0 (got {0})")]
    Negative(f64),
    #[error("an amplitude must be >= 0 (got {0}); shift its phase by π instead")]
    NegativeAmplitude(f64),
    #[error("must be in {1} (got {0})")]
    OutOfRange(f64, Validity),
    #[error("must be an integer: 1 exact events, 2 tanh, 3 none")]
    ClearanceNotInteger,
    #[error("{0} is not 1 (exact), 2 (tanh) or 3 (none)")]
    UnknownClearance(f64),
    /// A condition stated in words (the closed form's inputs, which are no `Params`).
    #[error("{0}")]
    Requirement(&'static str),
    /// The check across parameters at initialization: the distortions of both pad sides
    /// together must stay below the rotor's thickness.
    #[error("the thickness variations sum(X) + sum(Xp) = {total} m must stay below rotor_thickness = {thickness} m")]
    ThickerThanTheRotor { total: f64, thickness: f64 },
}

impl ParamError {
    pub fn new(name: &str, problem: ParamProblem) -> ParamError {
        ParamError { name: name.to_string(), problem }
    }
}

/// The model's free parameters. Each field's name, unit, valid range and meaning is its row of
/// [`PARAMETERS`] (the names of the FMU and of `--set`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Params {
    pub shaft_length: f64,
    pub shaft_radius: f64,
    pub g_shaft: f64,
    pub rotor_radius: f64,
    pub rotor_thickness: f64,
    pub rho_rotor: f64,
    pub inertia_ratio: f64,
    pub zeta1: f64,
    pub f_pad: f64,
    pub zeta_pad: f64,
    pub mu: f64,
    pub r_eff: f64,
    pub piston_radius: f64,
    pub b: f64,
    pub omega0: f64,
    pub clearance: ClearanceModel,
    pub s: f64,
    pub p_nom: f64,
    pub td: f64,
    /// Finger-side distortion amplitudes X_n and phases φ_n, n = 1..5.
    pub x: [f64; N_ORDERS],
    pub phi: [f64; N_ORDERS],
    /// Piston-side distortion amplitudes and phases (zero in the calibrated set).
    pub xp: [f64; N_ORDERS],
    pub phip: [f64; N_ORDERS],
}

/// One end of a [`Validity`] range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    Unbounded,
    Inclusive(f64),
    Exclusive(f64),
}

/// The values a parameter may physically take; [`Params::set`] refuses the others.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Validity {
    pub min: Bound,
    pub max: Bound,
}

impl Validity {
    pub const ANY: Validity = Validity { min: Bound::Unbounded, max: Bound::Unbounded };
    pub const POSITIVE: Validity = Validity { min: Bound::Exclusive(0.0), max: Bound::Unbounded };
    pub const NON_NEGATIVE: Validity = Validity { min: Bound::Inclusive(0.0), max: Bound::Unbounded };
    /// An angle in [0, π): the backlash half-width (half a turn or more is no backlash).
    pub const BELOW_HALF_A_TURN: Validity =
        Validity { min: Bound::Inclusive(0.0), max: Bound::Exclusive(std::f64::consts::PI) };

    /// Whether `value` lies in the range (a NaN lies in none).
    pub fn contains(&self, value: f64) -> bool {
        let above = match self.min {
            Bound::Unbounded => !value.is_nan(),
            Bound::Inclusive(min) => value >= min,
            Bound::Exclusive(min) => value > min,
        };
        let below = match self.max {
            Bound::Unbounded => !value.is_nan(),
            Bound::Inclusive(max) => value <= max,
            Bound::Exclusive(max) => value < max,
        };
        above && below
    }

    /// Why `value` is out of the range, if it is (`amplitude`: say how to flip its sign).
    fn problem(&self, value: f64, amplitude: bool) -> Option<ParamProblem> {
        if self.contains(value) {
            return None;
        }
        Some(match (self.min, self.max) {
            (Bound::Exclusive(0.0), Bound::Unbounded) => ParamProblem::NotPositive(value),
            (Bound::Inclusive(0.0), Bound::Unbounded) if amplitude => ParamProblem::NegativeAmplitude(value),
            (Bound::Inclusive(0.0), Bound::Unbounded) => ParamProblem::Negative(value),
            _ => ParamProblem::OutOfRange(value, *self),
        })
    }
}

impl std::fmt::Display for Validity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let min = match self.min {
            Bound::Unbounded => "(-inf".to_string(),
            Bound::Inclusive(v) => format!("[{v}"),
            Bound::Exclusive(v) => format!("({v}"),
        };
        let max = match self.max {
            Bound::Unbounded => "inf)".to_string(),
            Bound::Inclusive(v) => format!("{v}]"),
            Bound::Exclusive(v) => format!("{v})"),
        };
        write!(f, "{min}, {max}")
    }
}

/// The default bracket a fit searches a parameter in (validity ranges are far too wide).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FitRange {
    /// [lo·v, hi·v] about the paper's value v.
    Relative(f64, f64),
    /// [lo, hi] whatever the paper's value.
    Absolute(f64, f64),
}

/// What kind of quantity a row of [`PARAMETERS`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamKind {
    /// A real parameter of [`Params`].
    Continuous,
    /// A distortion amplitude: continuous, and a negative one is a phase shifted by π.
    Amplitude,
    /// `clearance_model`: the integer code of a [`ClearanceModel`].
    ClearanceCode,
    /// An input of [`Inputs`](super::Inputs) (an FMU input), not a parameter.
    Input,
}

/// An input a co-simulation drives, by its row of [`PARAMETERS`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputSlot {
    Pressure,
    ExternalTorque,
}

impl InputSlot {
    pub fn get(self, inputs: &super::Inputs) -> f64 {
        match self {
            InputSlot::Pressure => inputs.p_r,
            InputSlot::ExternalTorque => inputs.t_ext,
        }
    }
    pub fn set(self, inputs: &mut super::Inputs, value: f64) {
        match self {
            InputSlot::Pressure => inputs.p_r = value,
            InputSlot::ExternalTorque => inputs.t_ext = value,
        }
    }
}

/// Where a row's value lives in the parameter set `S`.
pub(crate) enum Access<S> {
    Field(fn(&S) -> &f64, fn(&mut S) -> &mut f64),
    Clearance,
    Input(InputSlot),
}

/// Where a row's calibrated value comes from in `data/paper-params.json`.
#[derive(Clone, Copy)]
pub(crate) enum FromPaper {
    /// The key of the row's name.
    Same,
    /// Another key.
    Key(&'static str),
    /// A key in degrees (the row in radians).
    Degrees(&'static str),
    /// A key in rev/min (the row in rad/s).
    Rpm(&'static str),
    /// Element `i` (from 0) of an array.
    Element(&'static str, usize),
    /// A key times the paper's Trf, once the others are set.
    TimesTrf(&'static str),
    /// Not in the file: this value.
    Fixed(f64),
    /// Not in the file: computed by the parameter set's own constructor.
    Computed,
}

/// One parameter (or input): everything that is known of it, in one place.
pub struct ParamSpec<S: 'static = Params> {
    pub name: &'static str,
    /// The unit as modelDescription.xml writes it ("" for a ratio).
    pub unit: &'static str,
    pub kind: ParamKind,
    pub validity: Validity,
    /// The default bracket of `brake-corner fit` (None: not fitted).
    pub fit: Option<FitRange>,
    /// The description (modelDescription.xml's, word for word).
    pub doc: &'static str,
    pub(crate) paper: FromPaper,
    pub(crate) access: Access<S>,
}

impl<S> ParamSpec<S> {
    pub fn is_input(&self) -> bool {
        self.kind == ParamKind::Input
    }

    pub fn is_continuous(&self) -> bool {
        matches!(self.kind, ParamKind::Continuous | ParamKind::Amplitude)
    }

    pub fn input_slot(&self) -> Option<InputSlot> {
        match self.access {
            Access::Input(slot) => Some(slot),
            _ => None,
        }
    }

    /// The fit bracket about the value `paper` (ordered low to high).
    pub fn fit_bounds(&self, paper: f64) -> Option<(f64, f64)> {
        self.fit.map(|range| match range {
            FitRange::Relative(lo, hi) => {
                let (a, b) = (lo * paper, hi * paper);
                (a.min(b), a.max(b))
            }
            FitRange::Absolute(lo, hi) => (lo, hi),
        })
    }

    /// The value in `set`, if the row is a field of it.
    pub fn value_in(&self, set: &S) -> Option<f64> {
        match self.access {
            Access::Field(get, _) => Some(*get(set)),
            _ => None,
        }
    }

    /// Sets the row's field in `set`, checked; a rejected value leaves `set` as it was.
    pub fn set_in(&self, set: &mut S, value: f64) -> Result<(), ParamError> {
        let Access::Field(_, slot) = self.access else {
            return Err(ParamError::new(self.name, ParamProblem::UnknownName));
        };
        self.check(value)?;
        *slot(set) = value;
        Ok(())
    }

    /// Checks `value` against the row's validity, naming the row.
    pub fn check(&self, value: f64) -> Result<(), ParamError> {
        let problem = if value.is_finite() {
            self.validity.problem(value, self.kind == ParamKind::Amplitude)
        } else {
            Some(ParamProblem::NotFinite(value))
        };
        problem.map_or(Ok(()), |problem| Err(ParamError::new(self.name, problem)))
    }
}

/// The row of `name` in `table`.
pub(crate) fn row_of<S>(table: &'static [ParamSpec<S>], name: &str) -> Option<&'static ParamSpec<S>> {
    table.iter().find(|row| row.name == name)
}

/// Sets the field of `name` in `set`, checked; a rejected value leaves `set` as it was.
pub(crate) fn set_field<S>(
    table: &'static [ParamSpec<S>],
    set: &mut S,
    name: &str,
    value: f64,
) -> Result<(), ParamError> {
    row_of(table, name).ok_or_else(|| ParamError::new(name, ParamProblem::UnknownName))?.set_in(set, value)
}

/// Checks every field of `set`; the first bad one is named.
pub(crate) fn validate_fields<S>(table: &'static [ParamSpec<S>], set: &S) -> Result<(), ParamError> {
    table.iter().try_for_each(|row| row.value_in(set).map_or(Ok(()), |value| row.check(value)))
}

/// A parameter's row in [`PARAMETERS`], found once (the FMU binds its variables to these while
/// compiling) instead of by name on every call.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParamId(u16);

impl ParamId {
    /// The row of `name`.
    pub fn of(name: &str) -> Option<ParamId> {
        PARAMETERS.iter().position(|row| row.name == name).and_then(ParamId::at)
    }

    /// Row `index` of [`PARAMETERS`] (for a const search by name, as the FMU's).
    pub const fn at(index: usize) -> Option<ParamId> {
        if index < PARAMETERS.len() {
            Some(ParamId(index as u16))
        } else {
            None
        }
    }

    pub fn spec(self) -> &'static ParamSpec {
        &PARAMETERS[self.0 as usize]
    }

    pub const fn kind(self) -> ParamKind {
        PARAMETERS[self.0 as usize].kind
    }

    /// The input of an input's row.
    pub const fn input_slot(self) -> Option<InputSlot> {
        match PARAMETERS[self.0 as usize].access {
            Access::Input(slot) => Some(slot),
            _ => None,
        }
    }
}

/// A field of [`Params`] (or of another parameter set) as a row's accessor pair.
macro_rules! field {
    ($($path:tt)+) => {
        Access::Field(|p| &p.$($path)+, |p| &mut p.$($path)+)
    };
}
pub(crate) use field;

macro_rules! row {
    ($name:literal, $unit:literal, $kind:ident, $validity:ident, $fit:expr, $paper:expr, $access:expr, $doc:literal) => {
        ParamSpec {
            name: $name,
            unit: $unit,
            kind: ParamKind::$kind,
            validity: Validity::$validity,
            fit: $fit,
            doc: $doc,
            paper: $paper,
            access: $access,
        }
    };
}
pub(crate) use row;

/// The five rows of a distortion series, n = 1..=5: `name[n]`, the field's element n − 1, and
/// the description `doc` n `suffix`.
macro_rules! series {
    ($name:literal, $field:ident, $unit:literal, $kind:ident, $validity:ident, $fit:expr, $paper:tt, $doc:literal, $suffix:literal) => {
        series!(@ $name, $field, $unit, $kind, $validity, $fit, $paper, $doc, $suffix; 0 "1", 1 "2", 2 "3", 3 "4", 4 "5")
    };
    (@ $name:literal, $field:ident, $unit:literal, $kind:ident, $validity:ident, $fit:expr, $paper:tt, $doc:literal, $suffix:literal; $($i:literal $n:literal),+) => {
        [$(ParamSpec {
            name: concat!($name, "[", $n, "]"),
            unit: $unit,
            kind: ParamKind::$kind,
            validity: Validity::$validity,
            fit: $fit,
            doc: concat!($doc, $n, $suffix),
            paper: series!(% $paper $name $i),
            access: Access::Field(|p| &p.$field[$i], |p| &mut p.$field[$i]),
        }),+]
    };
    (% from_file $name:literal $i:literal) => { FromPaper::Element($name, $i) };
    (% zero $name:literal $i:literal) => { FromPaper::Fixed(0.0) };
}

use FitRange::{Absolute, Relative};

/// Half and twice the paper's value: the fit bracket of a parameter that physics does not bound closer.
const HALF_TO_TWICE: Option<FitRange> = Some(Relative(0.5, 2.0));
/// A phase: the whole turn.
const WHOLE_TURN: Option<FitRange> = Some(Absolute(0.0, std::f64::consts::TAU));

const SCALARS: [ParamSpec; 19] = {
    use FromPaper::{Degrees, Fixed, Key, Rpm, Same, TimesTrf};
    #[rustfmt::skip]
    let rows: [ParamSpec; 19] = [
        row!("shaft_length", "m", Continuous, POSITIVE, HALF_TO_TWICE, Same, field!(shaft_length), "shaft length"),
        row!("shaft_radius", "m", Continuous, POSITIVE, HALF_TO_TWICE, Same, field!(shaft_radius), "shaft radius"),
        row!("G_shaft", "Pa", Continuous, POSITIVE, HALF_TO_TWICE, Same, field!(g_shaft), "shear modulus of the shaft"),
        row!("rotor_radius", "m", Continuous, POSITIVE, HALF_TO_TWICE, Same, field!(rotor_radius), "rotor radius (solid disc)"),
        row!("rotor_thickness", "m", Continuous, POSITIVE, HALF_TO_TWICE, Same, field!(rotor_thickness), "rotor thickness"),
        row!("rho_rotor", "kg/m3", Continuous, POSITIVE, HALF_TO_TWICE, Same, field!(rho_rotor), "rotor density"),
        row!("inertia_ratio", "", Continuous, POSITIVE, HALF_TO_TWICE, Same, field!(inertia_ratio), "flywheel to rotor inertia ratio I2/I1"),
        row!("zeta1", "", Continuous, NON_NEGATIVE, HALF_TO_TWICE, Same, field!(zeta1), "shaft damping ratio"),
        row!("f_pad", "Hz", Continuous, POSITIVE, HALF_TO_TWICE, Same, field!(f_pad), "pad contact natural frequency with the rotor mass"),
        row!("zeta_pad", "", Continuous, NON_NEGATIVE, HALF_TO_TWICE, Same, field!(zeta_pad), "pad contact damping ratio"),
        row!("mu", "", Continuous, NON_NEGATIVE, HALF_TO_TWICE, Same, field!(mu), "friction coefficient"),
        row!("R", "m", Continuous, POSITIVE, HALF_TO_TWICE, Same, field!(r_eff), "effective friction radius (a gain on p_r*A)"),
        row!("piston_radius", "m", Continuous, POSITIVE, HALF_TO_TWICE, Same, field!(piston_radius), "caliper piston radius"),
        row!("b", "rad", Continuous, BELOW_HALF_A_TURN, HALF_TO_TWICE, Degrees("backlash_deg"), field!(b), "backlash half-width of the constant-velocity joint"),
        row!("Omega0", "rad/s", Continuous, NON_NEGATIVE, HALF_TO_TWICE, Rpm("Omega0_rpm"), field!(omega0), "initial speed of rotor and flywheel"),
        row!("clearance_model", "", ClearanceCode, ANY, None, Fixed(1.0), Access::Clearance, "how the backlash enters: 1 exact events (method B), 2 tanh smoothing (method A), 3 no clearance (quasi-linear)"),
        // s only sharpens method A's tanh: a fit would chase the smoothing, not the physics.
        row!("s", "1/rad", Continuous, POSITIVE, None, Fixed(1e6), field!(s), "tanh regularizing factor of method A (clearance_model = 2)"),
        row!("p_nom", "Pa", Continuous, POSITIVE, HALF_TO_TWICE, Key("pr"), field!(p_nom), "nominal pressure that defines the normalizing torque Tr"),
        row!("Td", "N.m", Continuous, NON_NEGATIVE, HALF_TO_TWICE, TimesTrf("Td_ratio"), field!(td), "Coulomb drag torque on the flywheel"),
    ];
    rows
};

/// Piston-side amplitudes (zero in the paper): up to about the largest calibrated finger-side one.
const PISTON_AMPLITUDES: Option<FitRange> = Some(Absolute(0.0, 4e-6));

const X: [ParamSpec; N_ORDERS] = series!(
    "X",
    x,
    "m",
    Amplitude,
    NON_NEGATIVE,
    HALF_TO_TWICE,
    from_file,
    "combined distortion amplitude of order ",
    " (finger side)"
);
const PHI: [ParamSpec; N_ORDERS] = series!(
    "phi",
    phi,
    "rad",
    Continuous,
    ANY,
    WHOLE_TURN,
    from_file,
    "combined distortion phase of order ",
    " (finger side)"
);
const XP: [ParamSpec; N_ORDERS] = series!(
    "Xp",
    xp,
    "m",
    Amplitude,
    NON_NEGATIVE,
    PISTON_AMPLITUDES,
    zero,
    "piston-side distortion amplitude of order ",
    ""
);
const PHIP: [ParamSpec; N_ORDERS] =
    series!("phip", phip, "rad", Continuous, ANY, WHOLE_TURN, zero, "piston-side distortion phase of order ", "");

#[rustfmt::skip]
const INPUTS: [ParamSpec; 2] = [
    // p_r's default is p_nom as set (Settings::inputs), not a number of the file.
    row!("p_r", "Pa", Input, NON_NEGATIVE, None, FromPaper::Computed, Access::Input(InputSlot::Pressure), "actuation pressure of the caliper piston"),
    row!("T_ext", "N.m", Input, ANY, None, FromPaper::Fixed(0.0), Access::Input(InputSlot::ExternalTorque), "external torque on the flywheel, positive along the rotation (a vehicle model driving or loading the corner)"),
];

const ALL: [ParamSpec; SCALARS.len() + 4 * N_ORDERS + INPUTS.len()] = {
    let parts: [&[ParamSpec]; 6] = [&SCALARS, &X, &PHI, &XP, &PHIP, &INPUTS];
    let mut all = [SCALARS[0]; SCALARS.len() + 4 * N_ORDERS + INPUTS.len()];
    let (mut k, mut part) = (0, 0);
    while part < parts.len() {
        let mut i = 0;
        while i < parts[part].len() {
            all[k] = parts[part][i];
            k += 1;
            i += 1;
        }
        part += 1;
    }
    all
};

/// Every parameter of [`Params`] and every input of [`Inputs`](super::Inputs), one row each, in
/// the stable order of [`Params::names`] (the inputs last): the one place a parameter is
/// declared (docs/architecture.md, "How to add a parameter").
pub const PARAMETERS: &[ParamSpec] = &ALL;

impl<S> Clone for ParamSpec<S> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<S> Copy for ParamSpec<S> {}
impl<S> Clone for Access<S> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<S> Copy for Access<S> {}

impl std::fmt::Debug for ParamSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParamSpec").field("name", &self.name).field("kind", &self.kind).finish_non_exhaustive()
    }
}

pub fn rpm_to_rad_s(rpm: f64) -> f64 {
    rpm * std::f64::consts::PI / 30.0
}

pub fn rad_s_to_rpm(w: f64) -> f64 {
    w * 30.0 / std::f64::consts::PI
}

impl Params {
    /// The paper's experiment with the calibrated set of `data/paper-params.json`, read row by
    /// row of [`PARAMETERS`].
    pub fn paper() -> Params {
        let file: serde_json::Value =
            serde_json::from_str(PAPER_PARAMS_JSON).expect("data/paper-params.json is part of the build");
        let number = |value: Option<&serde_json::Value>, key: &str| {
            value
                .and_then(serde_json::Value::as_f64)
                .unwrap_or_else(|| panic!("data/paper-params.json: `{key}` is not a number"))
        };
        let key = |key: &str| number(file.get(key), key);
        let mut p = Params::default();
        for row in PARAMETERS {
            let value = match row.paper {
                FromPaper::Same => key(row.name),
                FromPaper::Key(name) => key(name),
                FromPaper::Degrees(name) => key(name).to_radians(),
                FromPaper::Rpm(name) => rpm_to_rad_s(key(name)),
                FromPaper::Element(name, i) => number(file.get(name).and_then(|array| array.get(i)), name),
                FromPaper::Fixed(value) => value,
                FromPaper::TimesTrf(_) | FromPaper::Computed => continue,
            };
            p.write(row, value);
        }
        // paper-params.json: "Td = Td_ratio * Trf, a constant drag on the flywheel".
        for row in PARAMETERS {
            if let FromPaper::TimesTrf(name) = row.paper {
                let value = key(name) * p.derived().trf;
                p.write(row, value);
            }
        }
        p
    }

    /// Writes a row's value unchecked (the paper's values, which the tests check).
    fn write(&mut self, row: &ParamSpec, value: f64) {
        match row.access {
            Access::Field(_, slot) => *slot(self) = value,
            Access::Clearance => {
                self.clearance = ClearanceModel::from_code(value as i64).expect("the paper's clearance model is a code")
            }
            Access::Input(_) => {}
        }
    }

    pub fn derived(&self) -> Derived {
        use std::f64::consts::PI;
        // Polar moment of a solid circular shaft J = π r⁴ / 2; K12 = G·J / L.
        let polar_moment = PI * self.shaft_radius.powi(4) / 2.0;
        let k12 = self.g_shaft * polar_moment / self.shaft_length;
        // Solid disc: m = ρ·π·r²·t, I1 = ½·m·r².
        let rotor_mass = self.rho_rotor * PI * self.rotor_radius.powi(2) * self.rotor_thickness;
        let i1 = 0.5 * rotor_mass * self.rotor_radius.powi(2);
        let i2 = self.inertia_ratio * i1;
        // C12 = 2·ζ1·√(K12·I1) (docs/model.md §4).
        let c12 = 2.0 * self.zeta1 * (k12 * i1).sqrt();
        // Pad contact: natural frequency f_pad with the rotor mass: kp = m·(2π f_pad)², cp = 2ζ√(kp·m).
        let kp = rotor_mass * (2.0 * PI * self.f_pad).powi(2);
        let cp = 2.0 * self.zeta_pad * (kp * rotor_mass).sqrt();
        let area = PI * self.piston_radius.powi(2);
        let tr = self.mu * self.r_eff * self.p_nom * area;
        Derived { k12, rotor_mass, i1, i2, c12, kp, cp, area, trf: 2.0 * tr, tr, omega_n: (k12 / i1).sqrt() }
    }

    /// Every name accepted by [`Params::set`] and [`Params::get`], in a stable order (the rows
    /// of [`PARAMETERS`] that are not inputs).
    pub fn names() -> Vec<String> {
        PARAMETERS.iter().filter(|row| !row.is_input()).map(|row| row.name.to_string()).collect()
    }

    /// The value of a named parameter (`clearance_model` as its integer code).
    pub fn get(&self, name: &str) -> Option<f64> {
        ParamId::of(name).and_then(|id| self.value(id))
    }

    /// The value of a parameter's row (None for an input's).
    pub fn value(&self, id: ParamId) -> Option<f64> {
        match id.spec().access {
            Access::Field(get, _) => Some(*get(self)),
            Access::Clearance => Some(self.clearance.code() as f64),
            Access::Input(_) => None,
        }
    }

    /// Sets one named parameter, checked against its row's validity (and with the rest in
    /// [`Params::validate`]); a rejected value leaves the parameters as they were.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        if !value.is_finite() {
            return Err(ParamError::new(name, ParamProblem::NotFinite(value)));
        }
        let id = ParamId::of(name).ok_or_else(|| ParamError::new(name, ParamProblem::UnknownName))?;
        self.set_value(id, value)
    }

    /// [`Params::set`] by the parameter's row.
    pub fn set_value(&mut self, id: ParamId, value: f64) -> Result<(), ParamError> {
        let row = id.spec();
        match row.access {
            Access::Field(_, slot) => {
                row.check(value)?;
                *slot(self) = value;
            }
            Access::Clearance => {
                if !value.is_finite() {
                    return Err(ParamError::new(row.name, ParamProblem::NotFinite(value)));
                }
                if value.fract() != 0.0 {
                    return Err(ParamError::new(row.name, ParamProblem::ClearanceNotInteger));
                }
                self.clearance = ClearanceModel::from_code(value as i64)
                    .ok_or_else(|| ParamError::new(row.name, ParamProblem::UnknownClearance(value)))?;
            }
            Access::Input(_) => return Err(ParamError::new(row.name, ParamProblem::UnknownName)),
        }
        Ok(())
    }

    /// Checks every parameter (the first bad one is named), then the checks across
    /// parameters: the thickness variations of both pad sides together below the rotor's
    /// thickness.
    pub fn validate(&self) -> Result<(), ParamError> {
        validate_fields(PARAMETERS, self)?;
        let total = self.x.iter().chain(&self.xp).sum::<f64>();
        if total >= self.rotor_thickness {
            let problem = ParamProblem::ThickerThanTheRotor { total, thickness: self.rotor_thickness };
            return Err(ParamError::new("X[1..5], Xp[1..5]", problem));
        }
        Ok(())
    }
}

/// A parameter set and the inputs made of NAME=VALUE settings (`--set`, a sweep's columns,
/// Python's keywords) over a base set: every name is a parameter or an input (`p_r`, `T_ext`),
/// every value is checked when it is set, and `p_r` defaults to `p_nom` as set.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    params: Params,
    p_r: Option<f64>,
    t_ext: f64,
}

/// A setting that was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SettingError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error("input {0}")]
    Input(#[from] super::InputError),
}

impl Settings {
    /// Over the paper's parameters.
    pub fn paper() -> Settings {
        Settings::over(Params::paper())
    }

    /// Over `params` (the paper's, or those of a parameters file), the inputs at their defaults.
    pub fn over(params: Params) -> Settings {
        Settings { params, p_r: None, t_ext: 0.0 }
    }

    /// Sets a parameter or an input; a refused value changes nothing.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), SettingError> {
        match ParamId::of(name).and_then(|id| id.spec().input_slot()) {
            Some(slot) => {
                let mut inputs = self.inputs();
                slot.set(&mut inputs, value);
                inputs.validate()?;
                match slot {
                    InputSlot::Pressure => self.p_r = Some(value),
                    InputSlot::ExternalTorque => self.t_ext = value,
                }
            }
            None => self.params.set(name, value)?,
        }
        Ok(())
    }

    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The inputs as set (`p_r` the current `p_nom` unless set).
    pub fn inputs(&self) -> super::Inputs {
        super::Inputs { p_r: self.p_r.unwrap_or(self.params.p_nom), t_ext: self.t_ext }
    }

    pub fn into_parts(self) -> (Params, super::Inputs) {
        let inputs = self.inputs();
        (self.params, inputs)
    }
}

/// The paper's parameters with `settings` set, and the inputs: [`Settings`] in one call.
pub fn params_and_inputs<'a>(
    settings: impl IntoIterator<Item = (&'a str, f64)>,
) -> Result<(Params, super::Inputs), SettingError> {
    let mut all = Settings::paper();
    for (name, value) in settings {
        all.set(name, value)?;
    }
    Ok(all.into_parts())
}

/// Quantities derived from [`Params`]; each field's formula is in [`Params::derived`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Derived {
    pub k12: f64,
    pub rotor_mass: f64,
    pub i1: f64,
    pub i2: f64,
    pub c12: f64,
    pub kp: f64,
    pub cp: f64,
    pub area: f64,
    /// Mean friction torque of both pads at the nominal pressure, 2·μ·R·p_nom·A (Eq 6).
    pub trf: f64,
    /// Normalizing torque μ·R·p_nom·A (Eq 10).
    pub tr: f64,
    /// Torsional natural frequency √(K12/I1) [rad/s].
    pub omega_n: f64,
}

type DerivedField = (&'static str, fn(&Derived) -> f64);

/// Every derived quantity under its FMU name (a calculated parameter), with where it lives.
const DERIVED_FIELDS: &[DerivedField] = &[
    ("K12", |d| d.k12),
    ("I1", |d| d.i1),
    ("I2", |d| d.i2),
    ("C12", |d| d.c12),
    ("kp", |d| d.kp),
    ("cp", |d| d.cp),
    ("A", |d| d.area),
    ("Trf", |d| d.trf),
    ("Tr", |d| d.tr),
    ("omega_n", |d| d.omega_n),
    ("rotor_mass", |d| d.rotor_mass),
];

impl Derived {
    /// The names [`Derived::get`] accepts (the FMU's calculated parameters), in a stable order.
    pub const NAMES: [&'static str; DERIVED_FIELDS.len()] = {
        let mut names = [""; DERIVED_FIELDS.len()];
        let mut i = 0;
        while i < names.len() {
            names[i] = DERIVED_FIELDS[i].0;
            i += 1;
        }
        names
    };

    /// The derived quantity of a name in [`Derived::NAMES`].
    pub fn get(&self, name: &str) -> Option<f64> {
        DERIVED_FIELDS.iter().find(|(field, _)| *field == name).map(|(_, value)| value(self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_quantities_match_spec_section_4() {
        let d = Params::paper().derived();
        let close = |a: f64, b: f64, rel: f64| (a - b).abs() <= rel * b.abs();
        assert!(close(d.k12, 3551.1, 1e-4), "K12 = {}", d.k12);
        assert!(close(d.rotor_mass, 12.916, 1e-4), "m = {}", d.rotor_mass);
        assert!(close(d.i1, 0.16533, 1e-4), "I1 = {}", d.i1);
        assert!(close(d.omega_n, 146.56, 1e-4), "ωn = {}", d.omega_n);
        assert!(close(d.c12, 0.3877, 1e-3), "C12 = {}", d.c12);
        assert!(close(d.kp, 6.170e6, 1e-3), "kp = {}", d.kp);
        assert!(close(d.cp, 107.1, 1e-3), "cp = {}", d.cp);
        assert!(close(d.area, 5.067e-4, 1e-3), "A = {}", d.area);
        // paper-params notes: b·K12/Trf = 0.30 fixes the impact regimes.
        let p = Params::paper();
        assert!(close(p.b * d.k12 / d.trf, 0.30, 0.02));
    }

    #[test]
    fn derived_quantities_by_name() {
        let d = Params::paper().derived();
        for (i, name) in Derived::NAMES.iter().enumerate() {
            assert!(!Derived::NAMES[..i].contains(name), "`{name}` listed twice");
            assert!(d.get(name).is_some_and(f64::is_finite), "`{name}`");
        }
        assert_eq!(d.get("A"), Some(d.area));
        assert_eq!(d.get("omega_n"), Some(d.omega_n));
        assert_eq!(d.get("Trf"), Some(2.0 * d.tr));
        assert_eq!(d.get("area"), None);
    }

    #[test]
    fn set_and_get_round_trip_every_name() {
        let mut p = Params::paper();
        for name in Params::names() {
            let v = p.get(&name).unwrap();
            p.set(&name, v).unwrap_or_else(|e| panic!("{e}"));
        }
        assert_eq!(p, Params::paper());
    }

    #[test]
    fn bad_values_name_the_parameter() {
        let mut p = Params::paper();
        let e = p.set("rho_rotor", -1.0).unwrap_err();
        assert_eq!(e.name, "rho_rotor");
        let e = p.set("b", f64::NAN).unwrap_err();
        assert_eq!(e.name, "b");
        let e = p.set("b", -1e-3).unwrap_err();
        assert!(e.to_string().contains("`b`"));
        assert!(p.set("nonsense", 1.0).is_err());
        assert!(p.set("X[6]", 1.0).is_err());
        assert!(p.set("clearance_model", 4.0).is_err());
        assert!(p.set("clearance_model", 2.0).is_ok());
        assert_eq!(p.clearance, ClearanceModel::Tanh);
    }

    #[test]
    fn every_row_is_named_once_and_holds_the_papers_value() {
        let paper = Params::paper();
        for (i, row) in PARAMETERS.iter().enumerate() {
            assert!(PARAMETERS[..i].iter().all(|other| other.name != row.name), "`{}` listed twice", row.name);
            assert_eq!(ParamId::of(row.name).map(ParamId::spec).map(|r| r.name), Some(row.name));
            if row.is_input() {
                continue;
            }
            let value = paper.get(row.name).unwrap();
            assert!(row.validity.contains(value), "`{}` = {value} is outside its validity {}", row.name, row.validity);
            if let Some((lo, hi)) = row.fit_bounds(value) {
                assert!(row.is_continuous(), "`{}` is fitted but not continuous", row.name);
                assert!(lo < hi && (lo..=hi).contains(&value), "`{}`: fit range [{lo}, {hi}] misses {value}", row.name);
                assert!(
                    row.validity.contains(lo) && row.validity.contains(hi),
                    "`{}`'s fit range is invalid",
                    row.name
                );
            }
        }
        assert_eq!(Params::names().len() + 2, PARAMETERS.len(), "two inputs besides the parameters");
    }

    #[test]
    fn validity_ranges_refuse_what_they_exclude() {
        assert!(!Validity::POSITIVE.contains(0.0) && Validity::POSITIVE.contains(1e-300));
        assert!(Validity::NON_NEGATIVE.contains(0.0) && !Validity::NON_NEGATIVE.contains(-1e-300));
        assert!(!Validity::ANY.contains(f64::NAN) && Validity::ANY.contains(-1e300));
        let below_pi = Validity { min: Bound::Inclusive(0.0), max: Bound::Exclusive(std::f64::consts::PI) };
        assert_eq!(below_pi.problem(4.0, false), Some(ParamProblem::OutOfRange(4.0, below_pi)));
        assert_eq!(below_pi.to_string(), format!("[0, {})", std::f64::consts::PI));
        assert_eq!(Validity::POSITIVE.problem(0.0, false), Some(ParamProblem::NotPositive(0.0)));
        assert_eq!(Validity::NON_NEGATIVE.problem(-1.0, true), Some(ParamProblem::NegativeAmplitude(-1.0)));
    }

    #[test]
    fn settings_set_parameters_and_inputs_with_one_validation() {
        let (params, inputs) = params_and_inputs([("p_nom", 2e5), ("T_ext", -3.0)]).unwrap();
        assert_eq!((params.p_nom, inputs.p_r, inputs.t_ext), (2e5, 2e5, -3.0), "p_r follows p_nom");
        let (_, inputs) = params_and_inputs([("p_r", 1e5), ("p_nom", 2e5)]).unwrap();
        assert_eq!(inputs.p_r, 1e5, "a set p_r stays");
        let refused = params_and_inputs([("p_r", -1.0)]).unwrap_err();
        assert_eq!(refused.to_string(), "input p_r = -1 Pa is negative");
        let refused = params_and_inputs([("T_ext", f64::NAN)]).unwrap_err();
        assert!(matches!(refused, SettingError::Input(_)), "{refused}");
        let refused = params_and_inputs([("zeta1", -1.0)]).unwrap_err();
        assert_eq!(refused.to_string(), "parameter `zeta1`: must be >= 0 (got -1)");
        assert!(params_and_inputs([("nonsense", 1.0)]).is_err());
        let mut settings = Settings::paper();
        assert!(settings.set("p_r", -1.0).is_err());
        assert_eq!(settings, Settings::paper(), "a refused value changes nothing");
        assert!(Params::paper().clone().set("p_r", 1.0).is_err(), "an input is no parameter");
    }
}
