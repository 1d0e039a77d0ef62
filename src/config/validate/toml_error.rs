//! A TOML or serde error (syntax, unknown key, missing key, wrong type) as a [`ConfigError`]
//! naming the dotted key.

use super::Ctx;
use crate::error::ConfigError;

/// The error from `toml::from_str`, located and explained.
pub(super) fn config_error(ctx: &Ctx, e: &toml::de::Error) -> ConfigError {
    let line = e.span().map(|s| ctx.loc.line_of_offset(s.start));
    let msg = e.message().trim().to_string();
    let leaf = key_from_message(&msg);
    let join = |t: String, k: &str| {
        if t.is_empty() {
            k.to_string()
        } else {
            format!("{t}.{k}")
        }
    };
    let key = match e.span() {
        // the field is absent: name it inside the table the error points at
        Some(s) if msg.starts_with("missing field") => join(ctx.loc.table_at(s.start), &leaf),
        // an unknown key's span is the key itself
        Some(s) if msg.starts_with("unknown field") => {
            let t = ctx.loc.key_at(s.start).unwrap_or_default();
            let table = t
                .rsplit_once('.')
                .map(|(a, _)| a.to_string())
                .unwrap_or_default();
            join(table, &leaf)
        }
        // a syntax error such as a duplicate key: name the text at the span
        Some(s) if msg.contains("duplicate") => ctx
            .loc
            .text_of(s)
            .trim()
            .trim_matches(|c| c == '[' || c == ']')
            .to_string(),
        Some(s) => ctx.loc.key_at(s.start).unwrap_or_default(),
        None => leaf,
    };
    ConfigError {
        file: ctx.file.to_path_buf(),
        line,
        key,
        message: explain_toml_error(&msg),
    }
}

/// serde's messages name the field in backticks; take the first one as the key.
fn key_from_message(msg: &str) -> String {
    if let Some(rest) = msg.split('`').nth(1) {
        if rest.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return rest.to_string();
        }
    }
    String::new()
}

fn explain_toml_error(msg: &str) -> String {
    let mut m = msg
        .replace('\n', " ")
        .replace("expected i64", "expected a whole number")
        .replace("expected f64", "expected a number")
        .replace("expected u64", "expected a whole number ≥ 0")
        .replace("expected a sequence", "expected an array such as [1, 1]");
    // serde names the raw struct: say "a table" instead
    while let Some(i) = m.find("expected struct Raw") {
        let from = i + "expected struct Raw".len();
        let end = m[from..]
            .find(|c: char| !c.is_alphanumeric())
            .map_or(m.len(), |j| from + j);
        m.replace_range(i..end, "expected a table");
    }
    if m.starts_with("unknown field") {
        m.push_str(" (lunacam refuses keys it does not use; see docs/config.md)");
    } else if m.starts_with("missing field") {
        m.push_str(" (see docs/config.md for every key, its unit and range)");
    }
    m
}
