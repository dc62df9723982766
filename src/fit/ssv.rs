//! `--ssv`: the fitted set as an SSP 1.0 parameter-values file (ParameterSet "fitted"), for the
//! corner component of BrakeCornerVehicle.ssp: `<ssd:ParameterBinding source="fitted.ssv"/>`
//! on the component `corner` (docs/model.md §8b).
//!
//! In the vehicle the corner's flywheel is the wheel: its inertia_ratio is I_w/I1 (docs/model.md
//! §8), not the rig's flywheel ratio. The file therefore carries inertia_ratio = I_w/I1 with I1
//! of the *fitted* rotor (ρ·π·r²·t·r²/2): when the fit frees the rotor's geometry, I1 moves
//! and the ratio follows, so the wheel keeps its I_w = 1 kg·m² whatever the fit made of the rotor.

use crate::model::{ParamError, Params};
use crate::vehicle::{corner_as_wheel, WHEEL_INERTIA};

/// The parameter set's name in the file.
pub const PARAMETER_SET: &str = "fitted";

/// The SSV text of `fitted`, with the corner's flywheel made the wheel.
pub fn ssv(fitted: &Params) -> Result<String, ParamError> {
    let corner = corner_as_wheel(fitted, WHEEL_INERTIA)?;
    let mut x = String::from(r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    x.push('\n');
    x.push_str(&format!(
        r#"<ssv:ParameterSet xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="{PARAMETER_SET}">"#
    ));
    x.push_str("\n  <ssv:Parameters>\n");
    for name in Params::names() {
        let Some(value) = corner.get(&name) else { continue };
        let typed = if name == "clearance_model" {
            format!(r#"<ssv:Integer value="{}"/>"#, value as i64)
        } else {
            // Rust's shortest round-trip form: the FMU reads back the same bits.
            format!(r#"<ssv:Real value="{value:?}"/>"#)
        };
        x.push_str(&format!("    <ssv:Parameter name=\"{name}\">{typed}</ssv:Parameter>\n"));
    }
    x.push_str("  </ssv:Parameters>\n</ssv:ParameterSet>\n");
    Ok(x)
}

#[cfg(test)]
mod tests {
    #[test]
    fn wheel_follows_the_fitted_rotor() {
        let mut rotor = crate::model::Params::paper();
        rotor.set("rotor_radius", 0.17).unwrap();
        let text = super::ssv(&rotor).unwrap();
        let ratio = 1.0 / rotor.derived().i1;
        assert!(
            text.contains(&format!(r#"<ssv:Parameter name="inertia_ratio"><ssv:Real value="{ratio:?}"/>"#)),
            "{text}"
        );
        assert!(
            text.contains(r#"name="fitted""#) && text.contains(r#"name="clearance_model"><ssv:Integer value="1"/>"#)
        );
    }
}
