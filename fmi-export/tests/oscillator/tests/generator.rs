//! The build.rs helper (`fmi_export::build`) on this model's modelDescription.xml: it generates
//! the table that the library includes, and refuses what the table cannot express.

use fmi_export::build::generate_from_text;

const XML: &str = include_str!("../modelDescription.xml");

/// The XML with `from` replaced by `to` (which must occur).
fn changed(from: &str, to: &str) -> String {
    assert!(XML.contains(from), "the test's anchor `{from}` is in the XML");
    XML.replacen(from, to, 1)
}

fn refusal(xml: &str) -> String {
    generate_from_text(xml).expect_err("the generator refuses it")
}

#[test]
fn the_generated_table_is_the_one_the_library_includes() {
    let code = generate_from_text(XML).expect("the oscillator's XML is consistent");
    for v in Oscillator::description::VARIABLES {
        assert!(code.contains(&format!("name: {:?}, vr: {}", v.name, v.vr)), "row of `{}`", v.name);
    }
    assert!(code.contains(&format!("pub const GUID: &str = {:?};", Oscillator::description::GUID)));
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
    ];
    for (xml, reason) in cases {
        let refusal = refusal(&xml);
        assert!(refusal.contains(reason), "expected `{reason}`, got `{refusal}`");
    }
}
