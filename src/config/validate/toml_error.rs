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
        Some(s) => ctx
            .loc
            .key_at(s.start)
            .or_else(|| key_on_line(ctx.loc.text(), s.start))
            .unwrap_or_default(),
        None => leaf,
    };
    let mut message = explain_toml_error(&msg);
    if !msg.starts_with("unknown field") && !msg.contains("duplicate") {
        if let Some(a) = allowed(&key) {
            message.push_str(&format!("; allowed: {a}"));
        }
    }
    ConfigError {
        file: ctx.file.to_path_buf(),
        line,
        key,
        message,
    }
}

/// The dotted key written on the line holding byte `offset`, read from the text itself
/// (for syntax errors such as an overflowing number, where no document exists): the last
/// `[table]` header above it and the bare key before `=`.
fn key_on_line(text: &str, offset: usize) -> Option<String> {
    let offset = offset.min(text.len());
    let start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let end = text[offset..].find('\n').map_or(text.len(), |i| offset + i);
    let line = &text[start..end];
    let (k, _) = line.split_once('=')?;
    let k = k.trim().trim_matches('"');
    if k.is_empty()
        || !k
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c))
    {
        return None;
    }
    let table = text[..start]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string())
        .unwrap_or_default();
    Some(if table.is_empty() {
        k.to_string()
    } else {
        format!("{table}.{k}")
    })
}

/// What a key accepts, as docs/config.md states it (for errors raised before validation).
pub(super) fn allowed(key: &str) -> Option<&'static str> {
    Some(match key {
        "name" => "a string of 1 to 100 letters, digits, '-', '_' or '.'",
        "body.radius_m" => "a finite number > 0 (metres), at most 1e100",
        "surface.model" => "\"uniform\", \"lambertian\", \"lommel-seeliger\", \"lunar-lambert\"",
        "surface.radiance_w_m2_sr" => "a finite number > 0 (W m⁻² sr⁻¹), at most 1e300",
        "surface.albedo" => "a number in [0, 1]",
        "surface.geometric_albedo" => "a number in [0, 2/3], [0, 1/8] or [0, 1] by model",
        "sun.irradiance_w_m2" => "a finite number > 0 (W m⁻²), at most 1e300",
        "sun.phase_angle_deg" => "a number in [0, 180] (degrees)",
        "camera.focal_length_m" => "a finite number > 0 (metres)",
        "camera.pixel_pitch_m" => "a finite number > 0 (metres), 1e-12 ≤ pitch/(2·focal length) ≤ 1e6",
        "camera.resolution" => "[width, height], two odd whole numbers from 1 to 100001",
        "camera.weighting" => "\"irradiance\", \"film-area\", \"solid-angle\"",
        "trajectory.kind" => "\"linear\", \"ballistic\"",
        "trajectory.start_distance_m" => "a finite number > body.radius_m (metres)",
        "trajectory.speed_m_s" => "a finite number (m/s)",
        "trajectory.gm_m3_s2" => "a finite number > 0 (m³ s⁻²)",
        "trajectory.tolerance" => "a number in [1e-14, 1e-3]",
        "trajectory.stop_at_impact" => "true or false",
        "frames.count" => "a whole number from 1 to 100000000 (decimal, no leading zero)",
        "frames.spacing" => "\"linear\", \"log\"",
        "frames.start_s" | "frames.end_s" => "a finite number ≥ 0 (seconds)",
        "frames.from_distance_m" | "frames.to_distance_m" => "a finite number > body.radius_m (metres)",
        "integrator.method" => "\"auto\", \"exact\", \"adaptive\", \"grid\", \"gauss-legendre\", \"random\", \"stratified\", \"sobol\"",
        "integrator.tolerance" => "a number in [1e-13, 0.1]",
        "integrator.samples" => "a whole number from 1 to 4294967296",
        "integrator.replicas" => "a whole number from 2 to 1024",
        "integrator.seed" => "a whole number from 0 to 9223372036854775807",
        "photometry.enabled" => "true or false",
        "photometry.spectrum" => "\"astm-e490\", \"blackbody-5772k\"",
        "photometry.luminous_efficacy_lm_w" => "a number in (0, 683] (lm/W)",
        "outputs.frames" => "a list of \"exr\", \"png\"",
        "outputs.every" => "a whole number ≥ 1",
        "outputs.exposure_w_m2_sr" => "a finite number > 0 (W m⁻² sr⁻¹)",
        "outputs.png_exposure" => "\"auto\", \"fixed\"",
        _ => return None,
    })
}

/// serde's messages name the field in backticks; take the first one as the key.
fn key_from_message(msg: &str) -> String {
    if let Some(rest) = msg.split('`').nth(1) {
        if !rest.is_empty()
            && rest.len() <= 80
            && rest
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            return rest.to_string();
        }
    }
    String::new()
}

fn explain_toml_error(msg: &str) -> String {
    let mut m = msg
        .replace('\n', " ")
        .replace(", expected nothing", "")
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
