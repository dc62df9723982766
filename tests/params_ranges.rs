//! The physical ranges of the parameters (issue 21): modelDescription.xml states each single
//! parameter's range as min/max, and the engine's checks (`Params::set`, `Params::validate`)
//! refuse exactly what lies outside: a value just past a bound is refused, the bound (or just
//! inside an open one) accepted, and a parameter without a bound takes any finite value. The
//! check across parameters (thickness variations below the rotor's thickness) is no XML max.

use brake_corner::model::{Bound, ParamKind, ParamProblem, Params, PARAMETERS};

/// (name, min, max) of every Real parameter of the FMU's modelDescription.xml.
fn xml_ranges() -> Vec<(String, Option<f64>, Option<f64>)> {
    let xml = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/modelDescription.xml")).unwrap();
    let attribute = |text: &str, name: &str| -> Option<String> {
        let key = format!(" {name}=\"");
        let start = text.find(&key)? + key.len();
        Some(text[start..start + text[start..].find('"')?].to_string())
    };
    let mut out = Vec::new();
    for block in xml.split("<ScalarVariable ").skip(1) {
        let Some(end) = block.find("</ScalarVariable>") else { continue };
        let block = format!(" {}", &block[..end]);
        let block = block.as_str();
        let Some(real) = block.find("<Real") else { continue };
        if attribute(block, "causality").as_deref() != Some("parameter") {
            continue;
        }
        let number = |name| attribute(&block[real..], name).map(|v| v.parse::<f64>().unwrap());
        out.push((attribute(block, "name").unwrap(), number("min"), number("max")));
    }
    out
}

fn accepts(name: &str, value: f64) -> bool {
    Params::paper().set(name, value).is_ok()
}

#[test]
fn the_xml_ranges_are_the_parameter_checks() {
    let ranges = xml_ranges();
    let names = Params::names();
    let in_xml: Vec<&str> = ranges.iter().map(|(n, _, _)| n.as_str()).collect();
    // Every parameter but the Integer clearance_model is a Real one of the XML.
    for name in names.iter().filter(|n| *n != "clearance_model") {
        assert!(in_xml.contains(&name.as_str()), "`{name}` is no Real parameter of modelDescription.xml");
    }
    let mut bounded = 0;
    for (name, min, max) in &ranges {
        if !names.contains(name) {
            continue;
        }
        let nudge = |v: f64| 1e-9 * v.abs().max(1.0);
        match min {
            Some(min) => {
                bounded += 1;
                assert!(!accepts(name, min - nudge(*min)), "`{name}` below its min {min}");
                assert!(accepts(name, min + nudge(*min)), "`{name}` just above its min {min}");
            }
            None => assert!(accepts(name, -1e3), "`{name}` has no min in the XML but refuses -1e3"),
        }
        match max {
            Some(max) => {
                assert!(!accepts(name, *max) && !accepts(name, max + nudge(*max)), "`{name}` at its max {max}");
                assert!(accepts(name, max - nudge(*max)), "`{name}` just below its max {max}");
            }
            None => assert!(accepts(name, 1e3), "`{name}` has no max in the XML but refuses 1e3"),
        }
    }
    assert!(bounded >= 28, "{bounded} parameters with a range");
}

#[test]
fn the_xml_ranges_are_the_parameter_tables() {
    let ranges = xml_ranges();
    let value = |bound: Bound| match bound {
        Bound::Unbounded => None,
        Bound::Inclusive(v) | Bound::Exclusive(v) => Some(v),
    };
    let mut compared = 0;
    for row in PARAMETERS.iter().filter(|r| matches!(r.kind, ParamKind::Continuous | ParamKind::Amplitude)) {
        let Some((_, min, max)) = ranges.iter().find(|(n, _, _)| n == row.name) else { continue };
        assert_eq!((*min, *max), (value(row.validity.min), value(row.validity.max)), "`{}`", row.name);
        compared += 1;
    }
    assert!(compared >= 38, "{compared} parameters compared");
}

#[test]
fn thickness_variations_must_stay_below_the_rotor_thickness() {
    let mut params = Params::paper();
    assert!(params.validate().is_ok());
    let thickness = params.rotor_thickness;
    // Each amplitude alone is fine; their sum is checked at initialization.
    params.set("X[1]", 0.6 * thickness).unwrap();
    params.set("Xp[1]", 0.6 * thickness).unwrap();
    let error = params.validate().unwrap_err();
    assert!(matches!(error.problem, ParamProblem::ThickerThanTheRotor { .. }), "{error}");
    assert!(error.to_string().contains("rotor_thickness"), "{error}");
}
