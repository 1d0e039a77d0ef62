//! `[trajectory] kind = "ballistic"` end to end: the distances in curve.csv against the
//! closed-form escape solution, run.json's integrator report, and the fall back onto the
//! surface (refused, or stopped at impact on request).

use lunacam::trajectory::ballistic::{escape_distance_exact, escape_speed_m_s};
use std::path::{Path, PathBuf};

mod common;
use common::{column, expect_exit, lunacam, read_csv, read_json, ConfigBuilder};

const GM: f64 = 4.9028e12;
const R: f64 = 1737.4e3;

/// The shipped ascent (a uniform Moon, ballistic from 1 km above the surface, GM = 4.9028e12,
/// 400 log-spaced frames from 1 ms) with the given launch speed and end time, written as
/// ballistic.toml in `dir`; `edit` changes more keys.
fn ascent_config(
    dir: &Path,
    speed: f64,
    end_s: f64,
    edit: impl FnOnce(ConfigBuilder) -> ConfigBuilder,
) -> PathBuf {
    let b = ConfigBuilder::from_shipped("ascent-escape")
        .set("trajectory.speed_m_s", &format!("{speed:?}"))
        .set("frames.end_s", &format!("{end_s:?}"))
        .set("frames.count", "400");
    edit(b).write(dir, "ballistic.toml")
}

/// (time_s, distance_m) of every row of a curve.csv.
fn rows(csv: &Path) -> Vec<(f64, f64)> {
    let (h, rows) = read_csv(csv);
    let t = column(&h, &rows, "time_s");
    let d = column(&h, &rows, "distance_m");
    t.into_iter().zip(d).collect()
}

#[test]
fn an_exact_escape_run_follows_the_closed_form_parabola_to_1e_10() {
    let dir = tempfile::tempdir().unwrap();
    let r0 = 1.7384e6;
    let cfg = ascent_config(dir.path(), escape_speed_m_s(GM, r0), 1e10, |b| b);
    let out = dir.path().join("out");
    common::run(&cfg, &out, &[]);
    let rows = rows(&out.join("curve.csv"));
    assert_eq!(rows.len(), 400);
    let mut worst: f64 = 0.0;
    for &(t, d) in &rows {
        let exact = escape_distance_exact(r0, GM, t);
        worst = worst.max((d / exact - 1.0).abs());
    }
    assert!(worst <= 1e-10, "largest relative deviation {worst:e}");
    // 1e-3 s … 1e10 s: hundreds of steps at most, not billions
    let json = read_json(&out.join("run.json"));
    let tr = &json["trajectory"];
    assert_eq!(tr["kind"], "ballistic");
    let steps = tr["accepted_steps"].as_u64().unwrap();
    assert!(steps > 0 && steps < 1000, "{steps} steps");
    let err = tr["max_local_error_rel"].as_f64().unwrap();
    assert!(err > 0.0 && err <= 1e-12, "{err}");
    assert_eq!(tr["stopped_at_impact"], false);
}

#[test]
fn a_fall_back_is_refused_with_the_impact_time_unless_asked_to_stop_there() {
    let dir = tempfile::tempdir().unwrap();
    // 1500 m/s up from 1 km: apogee ~1155 km above the surface, back down after ~1.6 h
    let cfg = ascent_config(dir.path(), 1500.0, 1e6, |b| b);
    let out = dir.path().join("out");
    let (_, err) = expect_exit(
        lunacam().args(["run", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()]),
        2,
    );
    assert!(err.contains("reaches the surface at t = "), "{err}");
    assert!(err.contains("stop_at_impact = true"), "{err}");
    assert!(!out.exists());

    let cfg = ascent_config(dir.path(), 1500.0, 1e6, |b| {
        b.set("trajectory.stop_at_impact", "true")
    });
    let (stdout, _) = expect_exit(
        lunacam().args(["run", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()]),
        0,
    );
    assert!(
        stdout.contains("the sequence stops there after"),
        "{stdout}"
    );
    let json = read_json(&out.join("run.json"));
    let tr = &json["trajectory"];
    assert_eq!(tr["stopped_at_impact"], true);
    let impact = tr["impact_time_s"].as_f64().unwrap();
    let frames = json["frames"].as_u64().unwrap();
    assert!(frames > 0 && frames < 400, "{frames}");
    assert_eq!(tr["frames_planned"], 400);
    let rows = rows(&out.join("curve.csv"));
    assert_eq!(rows.len() as u64, frames);
    for &(t, d) in &rows {
        assert!(t <= impact, "frame at t = {t} after impact at {impact}");
        assert!(d > R, "distance {d} below the surface");
    }
    assert!(json["notes"]
        .as_array()
        .unwrap()
        .iter()
        .any(|n| n.as_str().unwrap().contains("stop_at_impact")));
}

#[test]
fn convergence_refuses_a_camera_that_falls_back_inside_the_body() {
    // the same fall back as above: validation itself refuses it, so every command does
    let dir = tempfile::tempdir().unwrap();
    let cfg = ascent_config(dir.path(), 1500.0, 1e6, |b| b);
    let out = dir.path().join("conv");
    let a = common::lunacam()
        .args([
            "convergence",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .assert()
        .code(2);
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert!(err.contains("key `frames.end_s`"), "{err}");
    assert!(err.contains("reaches the surface at t = "), "{err}");
    assert!(!out.exists());
}
