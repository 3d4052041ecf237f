//! Case files: `--config FILE` reads parameters from a TOML file of
//! top-level `name = value` lines, and `verify show CASE` prints a case's
//! resolved parameters in that form, so its output is a valid case file.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{anyhow, bail, Result};

use crate::harness::{Case, Context, ParamKind, ParamSpec};
use crate::outdir::read_limited;

/// The largest case file read (1 MiB); one holds a few `name = value` lines.
const CONFIG_LIMIT: u64 = 1 << 20;

/// Reads the TOML file at `path` into parameter overrides (name to value as
/// text, as `--set` gives them). A value whose TOML type does not fit the
/// parameter of a selected case is refused here, as is a file over 1 MiB, naming the key, the type
/// found and what is allowed; names no case declares and values out of range
/// are left to [`check_overrides`](crate::runner::check_overrides).
pub fn read_config(path: &Path, cases: &[&dyn Case]) -> Result<BTreeMap<String, String>> {
    let text = read_limited(path, CONFIG_LIMIT, "config file")?;
    let table: toml::Table = text
        .parse()
        .map_err(|e| anyhow!("config file {} is not valid TOML: {e}", path.display()))?;
    let mut overrides = BTreeMap::new();
    for (key, value) in table {
        let specs: Vec<ParamSpec> = cases
            .iter()
            .flat_map(|case| case.parameters())
            .filter(|spec| spec.name == key)
            .collect();
        let text = value_text(&key, &value, &specs)
            .map_err(|e| anyhow!("config file {}: {e}", path.display()))?;
        overrides.insert(key, text);
    }
    Ok(overrides)
}

/// The value as `--set` text, if its TOML type fits every spec of that name.
fn value_text(key: &str, value: &toml::Value, specs: &[ParamSpec]) -> Result<String> {
    let found = match value {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a float",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    };
    for spec in specs {
        let fits = matches!(
            (spec.kind, value),
            (
                ParamKind::Float { .. },
                toml::Value::Float(_) | toml::Value::Integer(_)
            ) | (ParamKind::Int { .. }, toml::Value::Integer(_))
                | (ParamKind::Choice { .. }, toml::Value::String(_))
        );
        if !fits {
            bail!(
                "`{key}` must be {}, found {found} `{value}`",
                spec.kind.describe()
            );
        }
    }
    match value {
        toml::Value::String(s) => Ok(s.clone()),
        toml::Value::Integer(i) => Ok(i.to_string()),
        toml::Value::Float(f) => Ok(format!("{f:?}")),
        toml::Value::Table(_) => {
            bail!("`{key}` is a table; a case file holds `name = value` lines at the top level")
        }
        other => Ok(other.to_string()),
    }
}

/// A value of `kind` as a TOML literal; `text` has passed [`ParamKind::check`].
fn toml_literal(kind: &ParamKind, text: &str) -> String {
    let text = text.trim();
    match kind {
        ParamKind::Float { .. } => text
            .parse::<f64>()
            .map_or_else(|_| text.to_string(), |v| format!("{v:?}")),
        ParamKind::Int { .. } => text.to_string(),
        ParamKind::Choice { .. } => format!("\"{text}\""),
    }
}

/// The default of `kind` as a TOML literal.
fn default_literal(kind: &ParamKind) -> String {
    match *kind {
        ParamKind::Float { default, .. } => format!("{default:?}"),
        ParamKind::Int { default, .. } => default.to_string(),
        ParamKind::Choice { default, .. } => format!("\"{default}\""),
    }
}

/// The resolved parameters of `case` in `ctx` as a TOML case file: every
/// parameter with its help and allowed values as comments, set to the value
/// `--set`/`--config` gave or to its default. A parameter whose absence
/// means something else (e.g. every resolution of the size) is shown
/// commented out unless it was set.
pub fn show(case: &dyn Case, ctx: &Context) -> String {
    let mut out = format!(
        "# {}: {} ({})\n# size {}: {}\n# Run it with: verify --size {} run {} --config FILE (--set overrides the file)\n",
        case.name(),
        case.title(),
        case.paper_section(),
        ctx.size.as_str(),
        case.describe_size(ctx.size),
        ctx.size.as_str(),
        case.name()
    );
    for spec in case.parameters() {
        out.push_str(&format!("\n# {}; {}\n", spec.help, spec.kind.describe()));
        match (ctx.overrides.get(spec.name), spec.unset) {
            (Some(value), _) => out.push_str(&format!(
                "{} = {}\n",
                spec.name,
                toml_literal(&spec.kind, value)
            )),
            (None, Some(unset)) => out.push_str(&format!(
                "# not set: {unset}\n# {} = {}\n",
                spec.name,
                default_literal(&spec.kind)
            )),
            (None, None) => out.push_str(&format!(
                "{} = {}\n",
                spec.name,
                default_literal(&spec.kind)
            )),
        }
    }
    if case.parameters().is_empty() {
        out.push_str("\n# this case has no parameters\n");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPECS: [ParamSpec; 3] = [
        ParamSpec {
            name: "sigma",
            help: "h / dx",
            kind: ParamKind::Float {
                default: 1.5,
                min: 0.1,
                max: 4.0,
            },
            unset: None,
        },
        ParamSpec {
            name: "n",
            help: "resolution",
            kind: ParamKind::Int {
                default: 32,
                min: 8,
                max: 1024,
            },
            unset: Some("every resolution of the size"),
        },
        ParamSpec {
            name: "ale",
            help: "motion",
            kind: ParamKind::Choice {
                default: "eulerian",
                options: &["eulerian", "lagrangian"],
            },
            unset: None,
        },
    ];

    fn text(key: &str, toml_value: &str) -> Result<String, String> {
        let table: toml::Table = format!("{key} = {toml_value}").parse().unwrap();
        let specs: Vec<ParamSpec> = SPECS.iter().copied().filter(|s| s.name == key).collect();
        value_text(key, &table[key], &specs).map_err(|e| e.to_string())
    }

    #[test]
    fn toml_types_must_fit_the_parameter() {
        assert_eq!(text("sigma", "2"), Ok("2".into()));
        assert_eq!(text("sigma", "0.25"), Ok("0.25".into()));
        assert_eq!(text("n", "64"), Ok("64".into()));
        assert_eq!(text("ale", "\"lagrangian\""), Ok("lagrangian".into()));
        let e = text("sigma", "\"abc\"").unwrap_err();
        assert!(
            e.contains("`sigma` must be float in [0.1, 4]") && e.contains("a string"),
            "{e}"
        );
        let e = text("n", "32.5").unwrap_err();
        assert!(
            e.contains("`n` must be integer in [8, 1024]") && e.contains("a float"),
            "{e}"
        );
        let e = text("ale", "1").unwrap_err();
        assert!(e.contains("one of eulerian, lagrangian"), "{e}");
        // Undeclared names pass through, for check_overrides to refuse.
        assert_eq!(text("sigmaa", "1.5"), Ok("1.5".into()));
        assert!(text("vortex", "{ n = 3 }")
            .unwrap_err()
            .contains("top level"));
    }

    #[test]
    fn literals_read_back_as_toml_of_the_right_type() {
        for (kind, value) in [
            (SPECS[0].kind, "5"),
            (SPECS[1].kind, "64"),
            (SPECS[2].kind, "eulerian"),
        ] {
            let line = format!("x = {}", toml_literal(&kind, value));
            let table: toml::Table = line.parse().unwrap();
            let spec = ParamSpec { kind, ..SPECS[0] };
            assert!(value_text("x", &table["x"], &[spec]).is_ok(), "{line}");
        }
        assert_eq!(default_literal(&SPECS[0].kind), "1.5");
        assert_eq!(toml_literal(&SPECS[0].kind, "1e-9"), "1e-9");
    }
}
