//! The README's FMI 3.0 Rust snippet: this test runs it, and checks that the README shows it
//! exactly as it is written below (between the markers).

const README: &str = include_str!("../../README.md");
const THIS_FILE: &str = include_str!("readme_fmi3.rs");

/// The code between `// snippet: begin` and `// snippet: end` of this file, unindented.
fn snippet_here() -> String {
    let start = THIS_FILE.find("// snippet: begin\n").expect("begin marker") + "// snippet: begin\n".len();
    let end = THIS_FILE[start..].find("    // snippet: end").expect("end marker") + start;
    THIS_FILE[start..end].lines().map(|l| l.strip_prefix("    ").unwrap_or(l)).map(|l| format!("{l}\n")).collect()
}

/// The ```rust block of the README's FMI 3.0 section.
fn snippet_in_readme() -> String {
    let section = &README[README.find("### FMI 3.0 Co-Simulation").expect("the README's FMI 3.0 section")..];
    let start = section.find("```rust\n").expect("a Rust block") + "```rust\n".len();
    let end = section[start..].find("```").expect("the end of the block") + start;
    section[start..end].to_string()
}

#[test]
fn the_readme_shows_the_snippet_this_test_runs() {
    assert_eq!(snippet_in_readme(), snippet_here());
}

#[test]
fn the_readme_snippet_returns_at_the_impacts() {
    // snippet: begin
    use std::ptr::{null, null_mut};
    use BrakeCorner::fmi3::*;

    let token = std::ffi::CString::new(BrakeCorner::variables::GUID).unwrap();
    let (h, mut t, mut returns) = (1.0 / 2048.0, 0.0f64, Vec::new());
    unsafe {
        // eventModeUsed = false, earlyReturnAllowed = true; no logger, no callback.
        let fmu = fmi3InstantiateCoSimulation(
            c"corner".as_ptr(),
            token.as_ptr(),
            null(),
            false,
            false,
            false,
            true,
            null(),
            0,
            null_mut(),
            None,
            None,
        );
        fmi3EnterInitializationMode(fmu, false, 0.0, 0.0, true, 21.0);
        fmi3ExitInitializationMode(fmu);
        while t < 6.0 {
            let (mut event, mut stop, mut early) = (false, false, false);
            let next = ((t / h).floor() + 1.0) * h; // the next grid point
            fmi3DoStep(fmu, t, next - t, false, &mut event, &mut stop, &mut early, &mut t);
            if early {
                returns.push(t); // an impact, at its time
            }
        }
        fmi3FreeInstance(fmu);
    }
    assert!(returns.windows(2).all(|w| w[0] < w[1]) && !returns.is_empty());
    // snippet: end
}
