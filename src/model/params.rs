//! Parameters: the physical data of docs/model.md §4 and the quantities derived from them.
//!
//! The calibrated defaults come from `data/paper-params.json` (docs/model.md §4 says what was
//! calibrated and why); every derived quantity is computed here from physical data,
//! with its formula beside it, never typed in.

/// Number of distortion orders carried by the friction model (n = 1..=N_ORDERS).
pub const N_ORDERS: usize = 5;

const PAPER_PARAMS_JSON: &str = include_str!("../../data/paper-params.json");

/// How the shaft's backlash enters the equations of motion (docs/model.md §2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClearanceModel {
    /// Method B: discontinuous g/h, switched at located events (the default).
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
    #[error("must be an integer: 1 exact events, 2 tanh, 3 none")]
    ClearanceNotInteger,
    #[error("{0} is not 1 (exact), 2 (tanh) or 3 (none)")]
    UnknownClearance(f64),
    /// A condition stated in words (the closed form's inputs, which are no `Params`).
    #[error("{0}")]
    Requirement(&'static str),
    /// Above a physical upper bound (exclusive).
    #[error("must be < {max} ({why}; got {value})")]
    NotBelow { max: f64, value: f64, why: &'static str },
    /// A check across parameters at initialization: the distortions of both pad sides
    /// together must stay below the rotor's thickness.
    #[error("the thickness variations sum(X) + sum(Xp) = {total} m must stay below rotor_thickness = {thickness} m")]
    ThickerThanTheRotor { total: f64, thickness: f64 },
}

/// The physical upper bounds (exclusive) of single parameters: (name, bound, why). Lower bounds
/// are the `> 0` and `>= 0` lists of `validate_one`; modelDescription.xml states both as
/// min/max (tests/params_ranges.rs holds them to this).
pub const UPPER_BOUNDS: [(&str, f64, &str); 1] =
    [("b", std::f64::consts::PI, "a backlash half-width of half a turn or more is none")];

impl ParamError {
    pub fn new(name: &str, problem: ParamProblem) -> ParamError {
        ParamError { name: name.to_string(), problem }
    }
}

/// The model's free parameters, under the names of the FMU and of `--set`.
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    /// Shaft length L [m].
    pub shaft_length: f64,
    /// Shaft radius r [m].
    pub shaft_radius: f64,
    /// Shaft shear modulus G [Pa].
    pub g_shaft: f64,
    /// Rotor radius [m] (solid disc).
    pub rotor_radius: f64,
    /// Rotor thickness [m].
    pub rotor_thickness: f64,
    /// Rotor density [kg/m³].
    pub rho_rotor: f64,
    /// I2 / I1.
    pub inertia_ratio: f64,
    /// Shaft damping ratio ζ1.
    pub zeta1: f64,
    /// Pad contact natural frequency with the rotor mass [Hz].
    pub f_pad: f64,
    /// Pad contact damping ratio.
    pub zeta_pad: f64,
    /// Friction coefficient μ.
    pub mu: f64,
    /// Effective friction radius R [m] (an effective gain on pr·A, see paper-params notes).
    pub r_eff: f64,
    /// Caliper piston radius [m].
    pub piston_radius: f64,
    /// Backlash half-width b [rad].
    pub b: f64,
    /// Initial speed of rotor and flywheel Ω0 [rad/s].
    pub omega0: f64,
    pub clearance: ClearanceModel,
    /// tanh regularizing factor s [1/rad] (method A only).
    pub s: f64,
    /// Nominal pressure that defines Tr = μ·R·p_nom·A [Pa].
    pub p_nom: f64,
    /// Coulomb drag on the flywheel [N·m].
    pub td: f64,
    /// Finger-side distortion amplitudes X_n [m], n = 1..5.
    pub x: [f64; N_ORDERS],
    /// Finger-side distortion phases φ_n [rad].
    pub phi: [f64; N_ORDERS],
    /// Piston-side distortion amplitudes [m] (zero in the calibrated set).
    pub xp: [f64; N_ORDERS],
    /// Piston-side distortion phases [rad].
    pub phip: [f64; N_ORDERS],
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

#[derive(serde::Deserialize)]
struct PaperFile {
    shaft_length: f64,
    shaft_radius: f64,
    rotor_radius: f64,
    rotor_thickness: f64,
    inertia_ratio: f64,
    zeta1: f64,
    f_pad: f64,
    zeta_pad: f64,
    mu: f64,
    pr: f64,
    piston_radius: f64,
    backlash_deg: f64,
    #[serde(rename = "Omega0_rpm")]
    omega0_rpm: f64,
    #[serde(rename = "G_shaft")]
    g_shaft: f64,
    rho_rotor: f64,
    #[serde(rename = "R")]
    r_eff: f64,
    #[serde(rename = "Td_ratio")]
    td_ratio: f64,
    #[serde(rename = "X")]
    x: [f64; N_ORDERS],
    phi: [f64; N_ORDERS],
}

pub fn rpm_to_rad_s(rpm: f64) -> f64 {
    rpm * std::f64::consts::PI / 30.0
}

pub fn rad_s_to_rpm(w: f64) -> f64 {
    w * 30.0 / std::f64::consts::PI
}

impl Params {
    /// The paper's experiment with the calibrated set of `data/paper-params.json`.
    pub fn paper() -> Params {
        let f: PaperFile =
            serde_json::from_str(PAPER_PARAMS_JSON).expect("data/paper-params.json is part of the build");
        let mut p = Params {
            shaft_length: f.shaft_length,
            shaft_radius: f.shaft_radius,
            g_shaft: f.g_shaft,
            rotor_radius: f.rotor_radius,
            rotor_thickness: f.rotor_thickness,
            rho_rotor: f.rho_rotor,
            inertia_ratio: f.inertia_ratio,
            zeta1: f.zeta1,
            f_pad: f.f_pad,
            zeta_pad: f.zeta_pad,
            mu: f.mu,
            r_eff: f.r_eff,
            piston_radius: f.piston_radius,
            b: f.backlash_deg.to_radians(),
            omega0: rpm_to_rad_s(f.omega0_rpm),
            clearance: ClearanceModel::Exact,
            s: 1e6,
            p_nom: f.pr,
            td: 0.0,
            x: f.x,
            phi: f.phi,
            xp: [0.0; N_ORDERS],
            phip: [0.0; N_ORDERS],
        };
        // paper-params.json: "Td = Td_ratio * Trf, a constant drag on the flywheel".
        p.td = f.td_ratio * p.derived().trf;
        p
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

    /// Every name accepted by [`Params::set`] and [`Params::get`], in a stable order.
    pub fn names() -> Vec<String> {
        let mut names: Vec<String> = SCALAR_NAMES.iter().map(|s| s.to_string()).collect();
        for series in ["X", "phi", "Xp", "phip"] {
            for n in 1..=N_ORDERS {
                names.push(format!("{series}[{n}]"));
            }
        }
        names
    }

    fn series_slot(&mut self, name: &str) -> Option<&mut f64> {
        let (series, rest) = name.split_once('[')?;
        let index: usize = rest.strip_suffix(']')?.parse().ok()?;
        if !(1..=N_ORDERS).contains(&index) {
            return None;
        }
        let array = match series {
            "X" => &mut self.x,
            "phi" => &mut self.phi,
            "Xp" => &mut self.xp,
            "phip" => &mut self.phip,
            _ => return None,
        };
        Some(&mut array[index - 1])
    }

    fn slot(&mut self, name: &str) -> Option<&mut f64> {
        if SCALAR_NAMES.contains(&name) {
            self.scalar_slot(name)
        } else {
            self.series_slot(name)
        }
    }

    fn scalar_slot(&mut self, name: &str) -> Option<&mut f64> {
        Some(match name {
            "shaft_length" => &mut self.shaft_length,
            "shaft_radius" => &mut self.shaft_radius,
            "G_shaft" => &mut self.g_shaft,
            "rotor_radius" => &mut self.rotor_radius,
            "rotor_thickness" => &mut self.rotor_thickness,
            "rho_rotor" => &mut self.rho_rotor,
            "inertia_ratio" => &mut self.inertia_ratio,
            "zeta1" => &mut self.zeta1,
            "f_pad" => &mut self.f_pad,
            "zeta_pad" => &mut self.zeta_pad,
            "mu" => &mut self.mu,
            "R" => &mut self.r_eff,
            "piston_radius" => &mut self.piston_radius,
            "b" => &mut self.b,
            "Omega0" => &mut self.omega0,
            "s" => &mut self.s,
            "p_nom" => &mut self.p_nom,
            "Td" => &mut self.td,
            _ => return None,
        })
    }

    /// The value of a named parameter (`clearance_model` as its integer code).
    pub fn get(&self, name: &str) -> Option<f64> {
        if name == "clearance_model" {
            return Some(self.clearance.code() as f64);
        }
        let mut copy = self.clone();
        copy.slot(name).map(|v| *v)
    }

    /// Sets one named parameter; the value is checked on its own here and with the rest in
    /// [`Params::validate`].
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        if !value.is_finite() {
            return Err(ParamError::new(name, ParamProblem::NotFinite(value)));
        }
        if name == "clearance_model" {
            if value.fract() != 0.0 {
                return Err(ParamError::new(name, ParamProblem::ClearanceNotInteger));
            }
            self.clearance = ClearanceModel::from_code(value as i64)
                .ok_or_else(|| ParamError::new(name, ParamProblem::UnknownClearance(value)))?;
            return Ok(());
        }
        self.set_checked(name, value)
    }
}

/// A parameter set of named f64 slots, each checked on its own: `set_checked` sets a copy, so
/// that a rejected value leaves the set as it was (the corner's and the vehicle's parameters).
pub(crate) trait NamedSlots: Clone {
    fn slot(&mut self, name: &str) -> Option<&mut f64>;
    fn validate_one(&self, name: &str) -> Result<(), ParamError>;

    fn set_checked(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        let mut next = self.clone();
        match next.slot(name) {
            Some(slot) => *slot = value,
            None => return Err(ParamError::new(name, ParamProblem::UnknownName)),
        }
        next.validate_one(name)?;
        *self = next;
        Ok(())
    }
}

impl NamedSlots for Params {
    fn slot(&mut self, name: &str) -> Option<&mut f64> {
        Params::slot(self, name)
    }

    fn validate_one(&self, name: &str) -> Result<(), ParamError> {
        let v = self.get(name).ok_or_else(|| ParamError::new(name, ParamProblem::UnknownName))?;
        if !v.is_finite() {
            return Err(ParamError::new(name, ParamProblem::NotFinite(v)));
        }
        let positive = [
            "shaft_length",
            "shaft_radius",
            "G_shaft",
            "rotor_radius",
            "rotor_thickness",
            "rho_rotor",
            "inertia_ratio",
            "f_pad",
            "R",
            "piston_radius",
            "s",
            "p_nom",
        ];
        let non_negative = ["zeta1", "zeta_pad", "mu", "b", "Td", "Omega0"];
        if positive.contains(&name) && v <= 0.0 {
            return Err(ParamError::new(name, ParamProblem::NotPositive(v)));
        }
        if non_negative.contains(&name) && v < 0.0 {
            return Err(ParamError::new(name, ParamProblem::Negative(v)));
        }
        if (name.starts_with("X[") || name.starts_with("Xp[")) && v < 0.0 {
            return Err(ParamError::new(name, ParamProblem::NegativeAmplitude(v)));
        }
        if let Some(&(_, max, why)) = UPPER_BOUNDS.iter().find(|(n, _, _)| *n == name) {
            if v >= max {
                return Err(ParamError::new(name, ParamProblem::NotBelow { max, value: v, why }));
            }
        }
        Ok(())
    }
}

impl Params {
    /// Checks every parameter; the first bad one is named; then the checks across parameters.
    pub fn validate(&self) -> Result<(), ParamError> {
        for name in Params::names() {
            self.validate_one(&name)?;
        }
        let total = self.x.iter().chain(&self.xp).sum::<f64>();
        if total >= self.rotor_thickness {
            let problem = ParamProblem::ThickerThanTheRotor { total, thickness: self.rotor_thickness };
            return Err(ParamError::new("X[1..5], Xp[1..5]", problem));
        }
        Ok(())
    }
}

const SCALAR_NAMES: [&str; 19] = [
    "shaft_length",
    "shaft_radius",
    "G_shaft",
    "rotor_radius",
    "rotor_thickness",
    "rho_rotor",
    "inertia_ratio",
    "zeta1",
    "f_pad",
    "zeta_pad",
    "mu",
    "R",
    "piston_radius",
    "b",
    "Omega0",
    "clearance_model",
    "s",
    "p_nom",
    "Td",
];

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
}
