//! Shape checks on the parsed TOML before serde sees it: a table-typed key given another
//! type (`body = [1737.4e3, 99, "junk"]`, `[[camera]]`) and a date or time anywhere are
//! refused naming the key, since serde would accept an array for a struct (by position,
//! silently ignoring extra values) or report a date as "a map" with no key.

use super::Ctx;
use crate::error::ConfigError;

/// The tables of a configuration; each must be given as a `[table]`.
const TABLES: [&str; 9] = [
    "body",
    "surface",
    "sun",
    "camera",
    "trajectory",
    "frames",
    "integrator",
    "photometry",
    "outputs",
];

fn kind(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "a whole number",
        toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "true/false",
        toml::Value::Datetime(_) => "a date or time",
        toml::Value::Array(a) if a.iter().all(|x| x.is_table()) && !a.is_empty() => {
            "an array of tables ([[…]])"
        }
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

/// Refuse table-typed keys of another type and dates; `Ok` when the text does not parse
/// (the serde pass reports the syntax error).
pub(super) fn check(ctx: &Ctx, text: &str) -> Result<(), ConfigError> {
    let Ok(doc) = text.parse::<toml::Table>() else {
        return Ok(());
    };
    for (k, v) in &doc {
        if TABLES.contains(&k.as_str()) && !v.is_table() {
            return Err(ctx.err(
                k,
                format!(
                    "must be a table: a `[{k}]` header with its keys on the lines below (see docs/config.md); got {}",
                    kind(v)
                ),
            ));
        }
    }
    fn dates(prefix: &str, v: &toml::Value) -> Option<String> {
        match v {
            toml::Value::Datetime(_) => Some(prefix.to_string()),
            toml::Value::Table(t) => t.iter().find_map(|(k, v)| {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                dates(&p, v)
            }),
            toml::Value::Array(a) => a.iter().find_map(|v| dates(prefix, v)),
            _ => None,
        }
    }
    if let Some(key) = dates("", &toml::Value::Table(doc)) {
        let allowed = super::toml_error::allowed(&key)
            .map(|a| format!("; allowed: {a}"))
            .unwrap_or_default();
        return Err(ctx.err(
            &key,
            format!("is a date or time, which lunacam does not use{allowed}"),
        ));
    }
    Ok(())
}
