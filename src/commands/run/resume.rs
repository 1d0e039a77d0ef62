//! Continuing an interrupted run (`--resume`): the configuration's identity recorded in the
//! staging folder before the first row, the check that a resume runs the same configuration
//! (text, or keys once comments and layout are set aside), and the replay of the rows already
//! written. Separate from the flow: only a resumed run needs it, and every refusal is here.

use super::Observer;
use crate::config::Plan;
use crate::output::OutputDir;
use crate::pipeline::sequence::FrameRecord;
use anyhow::{Context, Result};

/// FNV-1a 64-bit hash of the configuration text: ties a partial run to its config.
fn config_hash(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// What an interrupted run records in its staging folder before its first row.
pub(super) fn resume_info(plan: &Plan, force: bool) -> serde_json::Value {
    serde_json::json!({
        "config_file": plan.source.display().to_string(),
        "config_hash": config_hash(&plan.source_text),
        "config_toml": plan.source_text,
        "force": force,
    })
}

/// A refusal to continue an interrupted run (exit 2); its staged frames are kept.
fn cannot_resume(out: &OutputDir, why: String) -> anyhow::Error {
    crate::output::OutputLocationError(format!(
        "--resume: {why}; the interrupted run's frames are kept in {}: undo the change and resume, or pass --force without --resume to discard them and start afresh",
        out.staging().display()
    ))
    .into()
}

/// The dotted keys whose values differ between two TOML documents (comments, spacing and
/// key order do not count).
pub fn changed_keys(old: &str, new: &str) -> Option<Vec<String>> {
    fn walk(prefix: &str, a: Option<&toml::Value>, b: Option<&toml::Value>, out: &mut Vec<String>) {
        match (a, b) {
            (Some(toml::Value::Table(x)), Some(toml::Value::Table(y))) => {
                let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
                for k in keys {
                    let p = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    walk(&p, x.get(k), y.get(k), out);
                }
            }
            (a, b) if a == b => {}
            _ => out.push(prefix.to_string()),
        }
    }
    let a: toml::Table = old.parse().ok()?;
    let b: toml::Table = new.parse().ok()?;
    let mut out = Vec::new();
    walk(
        "",
        Some(&toml::Value::Table(a)),
        Some(&toml::Value::Table(b)),
        &mut out,
    );
    Some(out)
}

/// Check that the interrupted run in `out` ran this configuration: the same text, or one
/// that differs only in comments and layout.
fn check_same_config(plan: &Plan, out: &OutputDir) -> Result<()> {
    let resume_path = out.staged(crate::output::RESUME_FILE);
    let info: serde_json::Value = std::fs::read_to_string(&resume_path)
        .map_err(|e| e.to_string())
        .and_then(|t| serde_json::from_str(&t).map_err(|e| e.to_string()))
        .map_err(|e| {
            cannot_resume(
                out,
                format!(
                    "{} is unreadable ({e}), so the configuration of the interrupted run is unknown",
                    resume_path.display()
                ),
            )
        })?;
    if info["config_hash"].as_str() == Some(config_hash(&plan.source_text).as_str()) {
        return Ok(());
    }
    match info["config_toml"]
        .as_str()
        .and_then(|old| changed_keys(old, &plan.source_text))
    {
        Some(keys) if keys.is_empty() => Ok(()), // comments or layout only
        Some(keys) => {
            let shown: Vec<String> = keys.iter().take(8).map(|k| format!("`{k}`")).collect();
            let more = if keys.len() > 8 {
                format!(" and {} more", keys.len() - 8)
            } else {
                String::new()
            };
            Err(cannot_resume(
                out,
                format!(
                    "the configuration changed since the interrupted run ({} {}{more}), so its frames cannot be continued",
                    if keys.len() == 1 { "key" } else { "keys" },
                    shown.join(", ")
                ),
            ))
        }
        None => Err(cannot_resume(
            out,
            "the configuration changed since the interrupted run (its hash differs), so its frames cannot be continued".into(),
        )),
    }
}

/// Replay the complete rows of an interrupted run's curve.csv into `obs`, cut off a
/// half-written last row (or header), and return the number of frames already done.
pub(super) fn replay_partial(
    plan: &Plan,
    out: &OutputDir,
    obs: &mut Observer,
    mut replayed: impl FnMut(&FrameRecord) -> Result<()>,
) -> Result<u64> {
    check_same_config(plan, out)?;
    out.remove_partial_files()?;
    let path = out.staged("curve.csv");
    let expected = crate::output::csv::curve_columns(crate::output::csv::CurveColumns {
        exact: plan.surface.uniform_radiance().is_some(),
        efficacy_lm_w: plan.photometry.map(|p| p.luminous_efficacy_lm_w),
        sensor: plan.sensor.is_some(),
    })
    .join(",")
        + "\n";
    let text = match std::fs::read(&path) {
        Ok(b) => String::from_utf8_lossy(&b).into_owned(),
        // killed before its first byte: the frames (if any) are still there, the rows not
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
        Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
    };
    if !text.starts_with(&expected) {
        if expected.starts_with(text.as_str()) {
            // no header, or one cut off by the interruption: start the rows afresh
            out.write("curve.csv", expected.as_bytes())?;
            return Ok(0);
        }
        return Err(cannot_resume(
            out,
            format!(
                "{} does not start with the header this configuration writes, so its rows cannot be read back",
                path.display()
            ),
        ));
    }
    let header: Vec<&str> = expected.trim_end().split(',').collect();
    let mut kept = expected.len();
    let mut done = 0u64;
    for line in text[expected.len()..].split_inclusive('\n') {
        if !line.ends_with('\n') {
            break; // a row cut off by the interruption
        }
        match crate::output::csv::parse_row(&header, line.trim_end(), plan.integrator.tolerance) {
            Some(r) if r.frame == done => {
                obs.observe(&r);
                replayed(&r)?;
                done += 1;
                kept += line.len();
            }
            _ => break,
        }
    }
    let f = std::fs::OpenOptions::new().write(true).open(&path)?;
    f.set_len(kept as u64)?;
    Ok(done)
}
