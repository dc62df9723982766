//! BrakeCornerVehicle: the corner braking a quarter vehicle through its wheel
//! (docs/model.md §8), as the SSP and the OSP system structure that `cargo run -p fmu` writes
//! beside the FMUs; once with QuarterVehicle, once with the second vehicle BrushVehicle. The
//! corner's side is the same in both: a user replaces the vehicle component and keeps it.

use brake_corner::model::Params;
use brake_corner::vehicle::{corner_as_wheel, WHEEL_INERTIA};
use fmi_export::package::{Fmu, Platform};
use fmi_export::system::{AngularMechanicalPort, Component, Connection, Connector, System, Value};
use fmi_export::variables::{Causality, Kind};

/// A vehicle FMU the corner brakes, with the files of its system in target/fmu.
pub struct Vehicle {
    /// Its package (its cdylib is built separately, since two FMU libraries cannot link into
    /// one program — both export the fmi2 symbols).
    pub package: &'static str,
    pub fmu: Fmu<'static>,
    /// Its file in target/fmu and in the SSP.
    pub file: &'static str,
    /// The system's name and SSP file.
    pub system: &'static str,
    pub ssp: &'static str,
    /// The OSP system structure's folder (the FMUs are one level up).
    pub osp_dir: &'static str,
}

/// QuarterVehicle.fmu (package vehicle-fmu) and BrakeCornerVehicle.ssp.
pub const QUARTER_VEHICLE: Vehicle = Vehicle {
    package: "vehicle-fmu",
    fmu: Fmu {
        model_identifier: "QuarterVehicle",
        model_description: include_str!("../../vehicle-fmu/modelDescription.xml"),
        platforms: &[Platform::Fmi2Linux64],
    },
    file: "QuarterVehicle.fmu",
    system: "BrakeCornerVehicle",
    ssp: "BrakeCornerVehicle.ssp",
    osp_dir: "osp",
};

/// BrushVehicle.fmu (package brush-vehicle-fmu), the second vehicle, and its system.
pub const BRUSH_VEHICLE: Vehicle = Vehicle {
    package: "brush-vehicle-fmu",
    fmu: Fmu {
        model_identifier: "BrushVehicle",
        model_description: include_str!("../../brush-vehicle-fmu/modelDescription.xml"),
        platforms: &[Platform::Fmi2Linux64],
    },
    file: "BrushVehicle.fmu",
    system: "BrakeCornerBrushVehicle",
    ssp: "BrakeCornerBrushVehicle.ssp",
    osp_dir: "osp-brush",
};

pub const VEHICLES: [Vehicle; 2] = [QUARTER_VEHICLE, BRUSH_VEHICLE];

/// The parameter set both components are bound with (ecos: `init(parameter_set="coupled")`).
pub const PARAMETER_SET: &str = "coupled";

/// The open masters step both FMUs at once (Jacobi), and a user's vehicle holds its input:
/// the corner makes the coupling right on its own (docs/model.md §8), sending `omega2_pred`.
const COUPLING: (&str, Value) = ("coupling", Value::Integer(1));
/// The corner's connector to the vehicle's wheel speed.
pub const FLANGE_SPEED: &str = "omega2_pred";

const fn connector(name: &str, causality: Causality, kind: Kind) -> Connector<'_> {
    Connector { name, causality, kind }
}

/// The coupled system at its paper start: communication step 2⁻¹¹ s, to 21 s. The corner's
/// side (its connectors, its bindings, its port) is the same with any vehicle; the vehicle is
/// bound with nothing.
pub fn brake_corner_vehicle(vehicle: &Vehicle) -> System<'static> {
    use Causality::{Input, Output};
    let wheel = corner_as_wheel(&Params::paper(), WHEEL_INERTIA).expect("the paper's corner takes a 1 kg·m² wheel");
    let corner = Component {
        name: "corner",
        fmu: "BrakeCorner.fmu",
        model_name: "BrakeCorner",
        connectors: vec![
            connector("T_ext", Input, Kind::Real),
            connector(FLANGE_SPEED, Output, Kind::Real),
            connector("omega2", Output, Kind::Real),
            connector("T_norm", Output, Kind::Real),
            connector("omega1", Output, Kind::Real),
            connector("delta", Output, Kind::Real),
            connector("T_norm_max", Output, Kind::Real),
            connector("T_norm_min", Output, Kind::Real),
            connector("impacts_step", Output, Kind::Integer),
            connector("contact_pos_step", Output, Kind::Boolean),
            connector("free_step", Output, Kind::Boolean),
        ],
        parameters: vec![("inertia_ratio", Value::Real(wheel.inertia_ratio)), COUPLING],
        ports: vec![AngularMechanicalPort { name: "wheel_flange", torque: "T_ext", angular_velocity: FLANGE_SPEED }],
    };
    let partner = Component {
        name: "vehicle",
        fmu: vehicle.file,
        model_name: vehicle.fmu.model_identifier,
        connectors: vec![
            connector("omega_w", Input, Kind::Real),
            connector("T_wheel", Output, Kind::Real),
            connector("v", Output, Kind::Real),
            connector("Fx", Output, Kind::Real),
            connector("x", Output, Kind::Real),
        ],
        parameters: vec![],
        ports: vec![AngularMechanicalPort { name: "wheel_flange", torque: "T_wheel", angular_velocity: "omega_w" }],
    };
    System {
        name: vehicle.system,
        description: "The brake corner braking a quarter vehicle: corner.omega2_pred -> vehicle.omega_w, vehicle.T_wheel -> corner.T_ext; the corner makes the Jacobi coupling right on its own (coupling = 1), the vehicle holds its input (docs/model.md section 8)",
        components: vec![corner, partner],
        connections: vec![
            Connection { from: ("corner", FLANGE_SPEED), to: ("vehicle", "omega_w") },
            Connection { from: ("vehicle", "T_wheel"), to: ("corner", "T_ext") },
        ],
        port_connections: vec![(("corner", "wheel_flange"), ("vehicle", "wheel_flange"))],
        parameter_set: PARAMETER_SET,
        start_time: 0.0,
        stop_time: 21.0,
        step_size: 2f64.powi(-11),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The `<ScalarVariable …>` line of `name` in a model description.
    fn declaration<'a>(xml: &'a str, name: &str) -> Option<&'a str> {
        let needle = format!(r#"<ScalarVariable name="{name}""#);
        xml.lines().find(|l| l.trim_start().starts_with(&needle))
    }

    #[test]
    fn every_connector_and_parameter_is_a_variable_of_its_fmu() {
        for vehicle in &VEHICLES {
            check_declared(vehicle);
        }
    }

    fn check_declared(vehicle: &Vehicle) {
        let system = brake_corner_vehicle(vehicle);
        system.check().unwrap();
        let corner_xml = BrakeCorner::FMU.model_description;
        assert_eq!(system.components[1].parameters, vec![], "the vehicle is bound with nothing");
        for c in &system.components {
            let xml = if c.name == "corner" { corner_xml } else { vehicle.fmu.model_description };
            assert!(xml.contains(&format!(r#"modelName="{}""#, c.model_name)));
            assert!(xml.contains(&format!(r#"modelIdentifier="{}""#, c.fmu.trim_end_matches(".fmu"))));
            for k in &c.connectors {
                let line = declaration(xml, k.name).unwrap_or_else(|| panic!("{}.{} is not declared", c.name, k.name));
                let causality = if k.causality == Causality::Input { "input" } else { "output" };
                assert!(line.contains(&format!(r#"causality="{causality}""#)), "{}.{}: {line}", c.name, k.name);
            }
            for (name, _) in &c.parameters {
                let line = declaration(xml, name).unwrap_or_else(|| panic!("{}.{name} is not declared", c.name));
                assert!(line.contains(r#"causality="parameter""#));
            }
        }
    }

    #[test]
    fn the_binding_makes_the_corners_flywheel_the_wheel() {
        let system = brake_corner_vehicle(&QUARTER_VEHICLE);
        let Some((_, Value::Real(ratio))) = system.components[0].parameters.iter().find(|(n, _)| *n == "inertia_ratio")
        else {
            panic!("no inertia_ratio binding");
        };
        assert!((ratio - 6.0485).abs() < 5e-4);
        assert_eq!(*ratio * Params::paper().derived().i1, WHEEL_INERTIA);
    }
}
