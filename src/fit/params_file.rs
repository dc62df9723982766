//! `--params FILE`: a parameter set as JSON — FITTED.json (its `parameters` object) or a flat
//! object of `brake-corner params` names — read as the `--set NAME=VALUE` pairs it stands for.

use super::FitError;

/// The NAME=VALUE pairs of a parameter file (in key order; each sets its own parameter). A JSON number is read to the
/// nearest f64 exactly as `--set NAME=VALUE` reads its text, so the two give the same bits.
pub fn read(path: &std::path::Path) -> Result<Vec<(String, f64)>, FitError> {
    let source = path.display();
    let text = std::fs::read_to_string(path).map_err(|e| FitError(format!("--params {source}: {e}")))?;
    parse(&text).map_err(|e| FitError(format!("--params {source}: {e}")))
}

/// The pairs of a parameter file's text; errors name the key.
pub fn parse(text: &str) -> Result<Vec<(String, f64)>, String> {
    let value: serde_json::Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
    let object = match value.get("parameters") {
        Some(inner) => inner,
        None => &value,
    };
    let object = object.as_object().ok_or("expected an object of NAME: VALUE (or FITTED.json's `parameters`)")?;
    object
        .iter()
        .map(|(name, v)| match v.as_f64() {
            Some(x) => Ok((name.clone(), x)),
            None => Err(format!("key `{name}`: {v} is not a number")),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn flat_and_fitted_forms() {
        let mut flat = super::parse(r#"{"b": 0.007, "X[2]": 3.1e-6}"#).unwrap();
        flat.sort_by(|a, b| a.0.cmp(&b.0));
        assert_eq!(flat, vec![("X[2]".to_string(), 3.1e-6), ("b".to_string(), 0.007)]);
        let fitted = super::parse(r#"{"parameters": {"zeta1": 0.0101}, "objective": 1.0}"#).unwrap();
        assert_eq!(fitted, vec![("zeta1".to_string(), 0.0101)]);
        assert!(super::parse(r#"{"b": "x"}"#).unwrap_err().contains("`b`"));
    }
}
