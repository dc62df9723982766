//! Small argument helpers shared by the subcommands.

/// Splits `--flag value` pairs and positional words; `flags_with_value` lists the flags that
/// take a value, `switches` those that do not.
pub struct Parsed {
    pub positional: Vec<String>,
    pub options: Vec<(String, String)>,
    pub switches: Vec<String>,
}

pub fn parse(args: &[String], flags_with_value: &[&str], switches: &[&str]) -> Result<Parsed, String> {
    let mut parsed = Parsed { positional: Vec::new(), options: Vec::new(), switches: Vec::new() };
    let mut i = 0;
    while i < args.len() {
        let arg = &args[i];
        if let Some((flag, value)) = arg.split_once('=').filter(|(f, _)| flags_with_value.contains(f)) {
            parsed.options.push((flag.to_string(), value.to_string()));
        } else if flags_with_value.contains(&arg.as_str()) {
            let value = args.get(i + 1).ok_or_else(|| format!("{arg} needs a value"))?;
            parsed.options.push((arg.clone(), value.clone()));
            i += 1;
        } else if switches.contains(&arg.as_str()) {
            parsed.switches.push(arg.clone());
        } else if arg.starts_with("--") {
            return Err(format!("unknown option `{arg}`"));
        } else {
            parsed.positional.push(arg.clone());
        }
        i += 1;
    }
    Ok(parsed)
}

impl Parsed {
    pub fn last(&self, flag: &str) -> Option<&str> {
        self.options.iter().rev().find(|(f, _)| f == flag).map(|(_, v)| v.as_str())
    }

    pub fn all<'a>(&'a self, flag: &'a str) -> impl Iterator<Item = &'a str> + 'a {
        self.options.iter().filter(move |(f, _)| f == flag).map(|(_, v)| v.as_str())
    }

    pub fn has(&self, switch: &str) -> bool {
        self.switches.iter().any(|s| s == switch)
    }

    /// A flag's value as a number, naming the flag when it is not one.
    pub fn number(&self, flag: &str) -> Result<Option<f64>, String> {
        self.last(flag)
            .map(|v| parse_number(v).map_err(|e| format!("{flag}: {e}")))
            .transpose()
    }
}

pub fn parse_number(text: &str) -> Result<f64, String> {
    let v: f64 = text.trim().parse().map_err(|_| format!("`{text}` is not a number"))?;
    if !v.is_finite() {
        return Err(format!("`{text}` is not a finite number"));
    }
    Ok(v)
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
