//! Designs generated from TOML: a full grid, a Latin hypercube, Monte Carlo with a seed, or
//! Saltelli's scheme for Sobol indices ([`sobol`]).
//!
//! ```toml
//! design = "monte-carlo"     # "grid", "latin-hypercube", "monte-carlo" or "sobol"
//! stops = 500                # Latin hypercube and Monte Carlo: how many stops
//! seed = 7                   # random designs and Sobol: the same seed, the same rows
//! # base = 1024              # Sobol: N base points (a power of 2), N·(D+2) rows
//! # second_order = true      # Sobol: also the BA rows, N·(2D+2) rows
//!
//! [parameters]               # any name of `brake-corner params`, or p_r / T_ext
//! Omega0 = 80.0                              # one value: the same in every stop
//! b = { min = 0.004, max = 0.012 }           # uniform on [min, max)
//! "X[2]" = { mean = 1.0e-5, sd = 1.0e-6 }    # normal (Monte Carlo, Sobol); optional min/max
//!                                            # truncate it (Monte Carlo: drawn again)
//! ```
//!
//! A grid takes per parameter one value, a list (`p_r = [4e5, 6e5]`) or evenly spaced values
//! with both ends (`b = { from = 0.004, to = 0.012, steps = 5 }`); its rows are every
//! combination, the parameter listed first varying slowest. A Latin hypercube splits each
//! `{ min, max }` range into `stops` equal strata and puts one stop in every stratum of every
//! parameter. Monte Carlo draws row by row, so the first k rows of a design do not depend on
//! `stops`. A Sobol design takes numbers, `{ min, max }` and untruncated normals (through the
//! quantile function). The random numbers come from ChaCha8 (a stream fixed by its specification),
//! turned into uniform and normal numbers here: a seed gives the same design on any machine
//! and with any later version of the crates.

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use toml::{Table, Value};

use super::sobol;

/// More rows than this is a mistake in a design, not a study.
pub const MAX_STOPS: usize = 10_000_000;

/// Draws a truncated normal value gives up after this many tries outside [min, max].
const MAX_REDRAWS: usize = 1000;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Grid,
    LatinHypercube,
    MonteCarlo,
    Sobol,
}

#[derive(Clone, Debug, PartialEq)]
enum Spec {
    Fixed(f64),
    Values(Vec<f64>),
    Uniform { min: f64, max: f64 },
    Normal { mean: f64, sd: f64, min: f64, max: f64 },
}

/// The columns and rows of the design that `text` describes; errors name the TOML key.
pub fn from_toml(text: &str) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let Parsed { table, kind, columns, specs } = parse(text)?;
    let rows = match kind {
        Kind::Grid => {
            if let Some(key) = ["stops", "seed"].into_iter().find(|k| table.contains_key(*k)) {
                return Err(format!("`{key}` is for random designs; a grid has every combination of its values"));
            }
            grid(&specs)?
        }
        Kind::LatinHypercube | Kind::MonteCarlo => {
            let stops = integer(&table, "stops")?;
            if !(1..=MAX_STOPS as i64).contains(&stops) {
                return Err(format!("stops = {stops}: expected 1 to {MAX_STOPS}"));
            }
            let seed = integer(&table, "seed")?;
            let mut draws = Draws(ChaCha8Rng::seed_from_u64(seed as u64));
            if kind == Kind::LatinHypercube {
                latin_hypercube(&specs, stops as usize, &mut draws)
            } else {
                monte_carlo(&specs, stops as usize, &mut draws)
                    .map_err(|(column, e)| format!("parameters.{}: {e}", columns[column]))?
            }
        }
        Kind::Sobol => saltelli(&specs, &sobol_layout_of(&table, &columns, &specs)?),
    };
    Ok((columns, rows))
}

/// The base, seed, second order and varied parameters of a Sobol design's text; an error for
/// any other design.
pub fn sobol_layout(text: &str) -> Result<sobol::Layout, String> {
    let Parsed { table, kind, columns, specs } = parse(text)?;
    if kind != Kind::Sobol {
        return Err(format!("design = {}: not a Sobol design (design = \"sobol\")", table["design"]));
    }
    sobol_layout_of(&table, &columns, &specs)
}

/// A design's TOML read: its kind and its parameters' specifications, each allowed for the kind.
struct Parsed {
    table: Table,
    kind: Kind,
    columns: Vec<String>,
    specs: Vec<Spec>,
}

fn parse(text: &str) -> Result<Parsed, String> {
    let table: Table = text.parse().map_err(|e: toml::de::Error| e.to_string().trim_end().to_string())?;
    const KEYS: [&str; 6] = ["design", "stops", "seed", "base", "second_order", "parameters"];
    if let Some(key) = table.keys().find(|k| !KEYS.contains(&k.as_str())) {
        return Err(format!("unknown key `{key}` (design, stops, seed, base, second_order and [parameters] are read)"));
    }
    const KINDS: &str = "\"grid\", \"latin-hypercube\", \"monte-carlo\" or \"sobol\"";
    let kind = match table.get("design").map(|v| (v, v.as_str())) {
        Some((_, Some("grid"))) => Kind::Grid,
        Some((_, Some("latin-hypercube"))) => Kind::LatinHypercube,
        Some((_, Some("monte-carlo"))) => Kind::MonteCarlo,
        Some((_, Some("sobol"))) => Kind::Sobol,
        Some((value, _)) => return Err(format!("design = {value}: expected {KINDS}")),
        None => return Err(format!("no `design` key ({KINDS})")),
    };
    if let Some(key) = ["base", "second_order"].into_iter().find(|k| kind != Kind::Sobol && table.contains_key(*k)) {
        return Err(format!("`{key}` is for Sobol designs (design = \"sobol\")"));
    }
    let parameters = match table.get("parameters") {
        Some(Value::Table(parameters)) => parameters.clone(),
        Some(_) => return Err("`parameters` must be a table ([parameters])".into()),
        None => Table::new(),
    };
    let mut columns = Vec::new();
    let mut specs = Vec::new();
    for (name, value) in &parameters {
        let spec = spec(value).map_err(|e| format!("parameters.{name}: {e}"))?;
        check_allowed(kind, &spec).map_err(|e| format!("parameters.{name}: {e}"))?;
        columns.push(name.clone());
        specs.push(spec);
    }
    Ok(Parsed { table, kind, columns, specs })
}

fn integer(table: &Table, key: &str) -> Result<i64, String> {
    match table.get(key) {
        Some(Value::Integer(n)) => Ok(*n),
        Some(other) => Err(format!("{key} = {other}: expected an integer")),
        None => Err(format!("no `{key}` (random designs need `stops` and `seed`)")),
    }
}

fn number(value: &Value) -> Option<f64> {
    match value {
        Value::Float(x) if x.is_finite() => Some(*x),
        Value::Integer(n) => Some(*n as f64),
        _ => None,
    }
}

fn spec(value: &Value) -> Result<Spec, String> {
    if let Some(x) = number(value) {
        return Ok(Spec::Fixed(x));
    }
    match value {
        Value::Array(items) => {
            let values: Option<Vec<f64>> = items.iter().map(number).collect();
            match values {
                Some(values) if !values.is_empty() => Ok(Spec::Values(values)),
                Some(_) => Err("an empty list of values".into()),
                None => Err(format!("{value}: a list of finite numbers expected")),
            }
        }
        Value::Table(fields) => {
            let mut keys: Vec<&str> = fields.keys().map(String::as_str).collect();
            keys.sort_unstable();
            let field = |key: &str| {
                fields
                    .get(key)
                    .map(|v| number(v).ok_or_else(|| format!("{key} = {v}: not a finite number")))
                    .transpose()
            };
            match keys.as_slice() {
                ["from", "steps", "to"] => {
                    let (from, to) = (field("from")?.unwrap_or_default(), field("to")?.unwrap_or_default());
                    let steps = match fields.get("steps") {
                        Some(Value::Integer(n)) if *n >= 2 => *n as usize,
                        Some(Value::Integer(1)) => return Ok(Spec::Values(vec![from])),
                        Some(other) => return Err(format!("steps = {other}: expected an integer >= 1")),
                        None => unreachable!("the key list has steps"),
                    };
                    Ok(Spec::Values((0..steps).map(|i| from + (to - from) * i as f64 / (steps - 1) as f64).collect()))
                }
                ["max", "min"] => {
                    let (min, max) = (field("min")?.unwrap_or_default(), field("max")?.unwrap_or_default());
                    if min > max {
                        return Err(format!("min {min} > max {max}"));
                    }
                    Ok(Spec::Uniform { min, max })
                }
                keys if keys.contains(&"mean")
                    && keys.contains(&"sd")
                    && keys.iter().all(|k| ["mean", "sd", "min", "max"].contains(k)) =>
                {
                    let (mean, sd) = (field("mean")?.unwrap_or_default(), field("sd")?.unwrap_or_default());
                    let (min, max) =
                        (field("min")?.unwrap_or(f64::NEG_INFINITY), field("max")?.unwrap_or(f64::INFINITY));
                    if sd <= 0.0 {
                        return Err(format!("sd = {sd}: must be > 0 (a fixed value is written as a number)"));
                    }
                    if min >= max {
                        return Err(format!("min {min} >= max {max}"));
                    }
                    Ok(Spec::Normal { mean, sd, min, max })
                }
                _ => Err(format!(
                    "{{ {} }}: expected {{ from, to, steps }}, {{ min, max }} or {{ mean, sd [, min, max] }}",
                    keys.join(", ")
                )),
            }
        }
        other => Err(format!("{other}: expected a number, a list or a table")),
    }
}

fn check_allowed(kind: Kind, spec: &Spec) -> Result<(), String> {
    let allowed = match kind {
        Kind::Grid => matches!(spec, Spec::Fixed(_) | Spec::Values(_)),
        Kind::LatinHypercube => matches!(spec, Spec::Fixed(_) | Spec::Uniform { .. }),
        Kind::MonteCarlo => matches!(spec, Spec::Fixed(_) | Spec::Uniform { .. } | Spec::Normal { .. }),
        Kind::Sobol => match spec {
            Spec::Normal { min, max, .. } => min.is_infinite() && max.is_infinite(),
            other => matches!(other, Spec::Fixed(_) | Spec::Uniform { .. }),
        },
    };
    if allowed {
        return Ok(());
    }
    Err(match kind {
        Kind::Grid => "a grid takes a number, a list of values or { from, to, steps }",
        Kind::LatinHypercube => "a Latin hypercube takes a number or a range { min, max }",
        Kind::MonteCarlo => "Monte Carlo takes a number, { min, max } (uniform) or { mean, sd } (normal)",
        Kind::Sobol => "a Sobol design takes a number, { min, max } (uniform) or { mean, sd } (normal, not truncated)",
    }
    .into())
}

/// Every combination, the first column varying slowest.
fn grid(specs: &[Spec]) -> Result<Vec<Vec<f64>>, String> {
    let values: Vec<Vec<f64>> = specs
        .iter()
        .map(|s| match s {
            Spec::Fixed(x) => vec![*x],
            Spec::Values(v) => v.clone(),
            _ => unreachable!("checked by check_allowed"),
        })
        .collect();
    let total = values.iter().try_fold(1usize, |n, v| n.checked_mul(v.len()).filter(|&n| n <= MAX_STOPS));
    let total = total.ok_or_else(|| format!("the grid has more than {MAX_STOPS} combinations"))?;
    Ok((0..total)
        .map(|i| {
            let mut rest = i;
            let mut row = vec![0.0; values.len()];
            for (slot, column) in row.iter_mut().zip(&values).rev() {
                *slot = column[rest % column.len()];
                rest /= column.len();
            }
            row
        })
        .collect())
}

fn sobol_layout_of(table: &Table, columns: &[String], specs: &[Spec]) -> Result<sobol::Layout, String> {
    if table.contains_key("stops") {
        return Err("`stops` is for Latin hypercube and Monte Carlo; a Sobol design has `base` points".into());
    }
    let base = match table.get("base") {
        Some(Value::Integer(n)) => *n,
        Some(other) => return Err(format!("base = {other}: expected a power of 2")),
        None => return Err("no `base` (a Sobol design needs `base`, a power of 2, and `seed`)".into()),
    };
    let seed = match table.get("seed") {
        Some(Value::Integer(n)) => *n as u64,
        Some(other) => return Err(format!("seed = {other}: expected an integer")),
        None => return Err("no `seed` (a Sobol design needs `base` and `seed`)".into()),
    };
    let second_order = match table.get("second_order") {
        Some(Value::Boolean(flag)) => *flag,
        Some(other) => return Err(format!("second_order = {other}: expected true or false")),
        None => false,
    };
    let parameters: Vec<String> =
        columns.iter().zip(specs).filter(|(_, s)| !matches!(s, Spec::Fixed(_))).map(|(c, _)| c.clone()).collect();
    sobol::check(base, parameters.len())?;
    let layout = sobol::Layout { base: base as usize, second_order, seed, parameters };
    if layout.rows() > MAX_STOPS {
        return Err(format!("base = {base}: {} rows, more than {MAX_STOPS}", layout.rows()));
    }
    Ok(layout)
}

/// Saltelli's rows, each varied parameter's unit coordinate mapped through its distribution
/// (a normal through its quantile function).
fn saltelli(specs: &[Spec], layout: &sobol::Layout) -> Vec<Vec<f64>> {
    let unit = sobol::unit_rows(layout.base, layout.parameters.len(), layout.seed, layout.second_order);
    unit.into_iter()
        .map(|u| {
            let mut coordinates = u.into_iter();
            specs
                .iter()
                .map(|spec| match *spec {
                    Spec::Fixed(x) => x,
                    Spec::Uniform { min, max } => min + (max - min) * coordinates.next().unwrap_or_default(),
                    Spec::Normal { mean, sd, .. } => {
                        mean + sd * sobol::normal_quantile(coordinates.next().unwrap_or(0.5))
                    }
                    Spec::Values(_) => unreachable!("checked by check_allowed"),
                })
                .collect()
        })
        .collect()
}

fn latin_hypercube(specs: &[Spec], stops: usize, draws: &mut Draws) -> Vec<Vec<f64>> {
    let mut rows = vec![vec![0.0; specs.len()]; stops];
    for (j, spec) in specs.iter().enumerate() {
        match *spec {
            Spec::Fixed(x) => rows.iter_mut().for_each(|row| row[j] = x),
            Spec::Uniform { min, max } => {
                let strata = draws.permutation(stops);
                for (row, stratum) in rows.iter_mut().zip(strata) {
                    let u = (stratum as f64 + draws.uniform()) / stops as f64;
                    row[j] = min + (max - min) * u;
                }
            }
            _ => unreachable!("checked by check_allowed"),
        }
    }
    rows
}

/// Row by row; an error gives the column of a truncated normal that keeps missing its range.
fn monte_carlo(specs: &[Spec], stops: usize, draws: &mut Draws) -> Result<Vec<Vec<f64>>, (usize, String)> {
    (0..stops)
        .map(|_| {
            specs
                .iter()
                .enumerate()
                .map(|(j, spec)| match *spec {
                    Spec::Fixed(x) => Ok(x),
                    Spec::Uniform { min, max } => Ok(min + (max - min) * draws.uniform()),
                    Spec::Normal { mean, sd, min, max } => (0..MAX_REDRAWS)
                        .map(|_| mean + sd * draws.normal())
                        .find(|x| (min..=max).contains(x))
                        .ok_or_else(|| {
                            (j, format!("{MAX_REDRAWS} draws of the normal distribution missed [{min}, {max}]"))
                        }),
                    Spec::Values(_) => unreachable!("checked by check_allowed"),
                })
                .collect()
        })
        .collect()
}

/// Uniform and normal numbers from the seeded stream, by formulas fixed here.
struct Draws(ChaCha8Rng);

impl Draws {
    /// Uniform on [0, 1), from the top 53 bits of one word.
    fn uniform(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Standard normal, Box–Muller from two uniforms (the second value of the pair unused).
    fn normal(&mut self) -> f64 {
        let radius = (-2.0 * (1.0 - self.uniform()).ln()).sqrt();
        radius * (std::f64::consts::TAU * self.uniform()).cos()
    }

    /// A random order of 0..n (Fisher–Yates).
    fn permutation(&mut self, n: usize) -> Vec<usize> {
        let mut order: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            let j = ((self.uniform() * (i + 1) as f64) as usize).min(i);
            order.swap(i, j);
        }
        order
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_grid_varies_the_last_parameter_fastest() {
        let (columns, rows) = from_toml(
            "design = \"grid\"\n[parameters]\nb = [1, 2]\nOmega0 = 50\np_r = { from = 0, to = 1, steps = 3 }\n",
        )
        .unwrap();
        assert_eq!(columns, ["b", "Omega0", "p_r"]);
        assert_eq!(rows.len(), 6);
        assert_eq!(rows[0], [1.0, 50.0, 0.0]);
        assert_eq!(rows[1], [1.0, 50.0, 0.5]);
        assert_eq!(rows[5], [2.0, 50.0, 1.0]);
    }

    #[test]
    fn a_latin_hypercube_has_one_stop_in_every_stratum() {
        let text = "design = \"latin-hypercube\"\nstops = 50\nseed = 3\n[parameters]\nb = { min = 2, max = 4 }\nmu = { min = 0, max = 1 }\n";
        let (_, rows) = from_toml(text).unwrap();
        for (j, (min, width)) in [(2.0, 2.0), (0.0, 1.0)].into_iter().enumerate() {
            let mut strata: Vec<usize> = rows.iter().map(|r| ((r[j] - min) / width * 50.0) as usize).collect();
            strata.sort_unstable();
            assert_eq!(strata, (0..50).collect::<Vec<_>>(), "column {j}");
        }
    }

    #[test]
    fn monte_carlo_rows_do_not_depend_on_the_number_of_stops() {
        let text = |stops| {
            format!("design = \"monte-carlo\"\nstops = {stops}\nseed = 11\n[parameters]\nb = {{ min = 0, max = 1 }}\nmu = {{ mean = 0.5, sd = 0.1, min = 0.3 }}\n")
        };
        let (_, few) = from_toml(&text(20)).unwrap();
        let (_, many) = from_toml(&text(2000)).unwrap();
        assert_eq!(few[..], many[..20]);
        let mean = many.iter().map(|r| r[1]).sum::<f64>() / many.len() as f64;
        assert!((mean - 0.5).abs() < 0.01, "mean {mean}");
        assert!(many.iter().all(|r| r[1] >= 0.3 && (0.0..1.0).contains(&r[0])));
    }

    #[test]
    fn mistakes_name_the_key() {
        let error = |text: &str| from_toml(text).unwrap_err();
        assert!(error("design = \"grid\"\n[parameters]\nb = { mean = 1, sd = 2 }\n").contains("parameters.b: a grid"));
        assert!(error("design = \"monte-carlo\"\nseed = 1\n").contains("stops"));
        assert!(error("design = \"latin-hypercube\"\nstops = 3\nseed = 1\n[parameters]\nb = { min = 2, max = 1 }\n")
            .contains("parameters.b: min 2 > max 1"));
        assert!(error("design = \"spiral\"\n").contains("spiral"));
        assert!(error("design = \"grid\"\nstop = 3\n").contains("`stop`"));
    }
}
