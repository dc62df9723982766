//! The build.rs helper (`fmi_export::build`) on the oscillator's modelDescription.xml: it
//! generates the table, and refuses what the table cannot express.

// The module itself, compiled here with the parser of the dev-dependencies (see Cargo.toml).
#[path = "../src/build.rs"]
#[allow(dead_code)]
mod build;

use build::generate_from_text;

const XML: &str = include_str!("oscillator/modelDescription.xml");

/// The XML with `from` replaced by `to` (which must occur).
fn changed(from: &str, to: &str) -> String {
    assert!(XML.contains(from), "the test's anchor `{from}` is in the XML");
    XML.replacen(from, to, 1)
}

fn refusal(xml: &str) -> String {
    generate_from_text(xml).expect_err("the generator refuses it")
}

#[test]
fn a_consistent_description_gives_its_rows_in_order() {
    let code = generate_from_text(XML).expect("the oscillator's XML is consistent");
    let rows: Vec<&str> =
        code.lines().filter(|l| l.trim_start().starts_with("::fmi_export::variables::Variable {")).collect();
    let names: Vec<&str> = rows.iter().map(|r| r.split('"').nth(1).expect("a quoted name")).collect();
    assert_eq!(names, ["x", "v", "F", "omega", "zeta", "x0", "v0", "der(x)", "der(v)"]);
    assert!(rows[2].contains("vr: 2,") && rows[2].contains("Causality::Input") && rows[2].contains("start: Some(0.0)"));
    assert!(code.contains(r#"pub const MODEL_IDENTIFIER: &str = "Oscillator";"#));
    assert!(code.contains("pub const ROW_OF_VR: [u16; 9] = [0, 1, 2, 3, 4, 5, 6, 7, 8];"));
    assert!(code.contains("model_exchange: true, continuous_states: 2, event_indicators: 0"));
}

#[test]
fn inconsistent_descriptions_fail_the_build_with_the_reason() {
    let cases = [
        (changed(r#"valueReference="1""#, r#"valueReference="0""#), "value reference 0 is used by `x` and `v`"),
        (changed(r#"name="v""#, r#"name="x""#), "variable name `x` appears twice"),
        (changed(r#"<Real start="0"/>"#, "<Real/>"), "`F` (Input) needs a start value"),
        (changed(r#"<Unknown index="2"/>"#, ""), "ModelStructure/Outputs must be [1, 2]"),
        (changed("<Real/>", "<String/>"), "type String"),
        (changed(r#"causality="input""#, r#"causality="local""#), "causality \"local\""),
        (changed(r#"fmiVersion="2.0""#, r#"fmiVersion="3.0""#), "fmiVersion"),
        (changed(r#"initial="exact""#, r#"initial="approx""#), "initial=\"exact\""),
        (changed(r#"<Real derivative="1"/>"#, r#"<Real derivative="3"/>"#), "is not a continuous Real output"),
        (changed(r#"<Unknown index="8" dependencies="2"/>"#, ""), "ModelStructure/Derivatives must be [8, 9]"),
        (changed(r#"dependencies="2""#, r#"dependencies="4""#), "dependency 4 of index 8 is not a state or an input"),
        (changed("<ModelExchange", "<Unused"), "state derivatives without <ModelExchange>"),
    ];
    for (xml, reason) in cases {
        let refusal = refusal(&xml);
        assert!(refusal.contains(reason), "expected `{reason}`, got `{refusal}`");
    }
}
