//! Value parsers shared by the subcommands' clap arguments, and stdout that survives a closed
//! pipe.

/// A finite number: clap's own `f64` parser takes `NaN` and `inf`, which no option means.
pub fn finite(text: &str) -> Result<f64, String> {
    let v: f64 = text.trim().parse().map_err(|_| format!("`{text}` is not a number"))?;
    if !v.is_finite() {
        return Err(format!("`{text}` is not a finite number"));
    }
    Ok(v)
}

/// A finite number > 0.
pub fn positive(text: &str) -> Result<f64, String> {
    match finite(text)? {
        v if v > 0.0 => Ok(v),
        v => Err(format!("must be > 0 (got {v})")),
    }
}

/// A finite number >= 0.
pub fn non_negative(text: &str) -> Result<f64, String> {
    match finite(text)? {
        v if v >= 0.0 => Ok(v),
        v => Err(format!("must be >= 0 (got {v})")),
    }
}

/// Writes to stdout; a closed pipe (`brake-corner simulate | head`) ends the program quietly
/// instead of panicking inside `print!`.
pub fn emit(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("brake-corner: cannot write to stdout: {e}");
        std::process::exit(2);
    }
}

/// `emit` with a newline, like `println!`.
#[macro_export]
macro_rules! outln {
    ($($arg:tt)*) => { $crate::cli::emit(&format!("{}\n", format_args!($($arg)*))) };
}
