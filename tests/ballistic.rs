//! `[trajectory] kind = "ballistic"` end to end: the distances in curve.csv against the
//! closed-form escape solution, run.json's integrator report, and the fall back onto the
//! surface (refused, or stopped at impact on request).

use assert_cmd::Command;
use lunacam::trajectory::ballistic::{escape_distance_exact, escape_speed_m_s};
use std::path::Path;

const GM: f64 = 4.9028e12;
const R: f64 = 1737.4e3;

fn config(dir: &Path, speed: f64, end_s: f64, extra: &str) -> std::path::PathBuf {
    let text = format!(
        r#"name = "ballistic-test"
[body]
radius_m = {R:?}
[surface]
model = "uniform"
radiance_w_m2_sr = 100.0
[camera]
focal_length_m = 0.05
pixel_pitch_m = 1.0e-5
resolution = [1, 1]
[trajectory]
kind = "ballistic"
start_distance_m = 1.7384e6
speed_m_s = {speed:?}
gm_m3_s2 = {GM:?}
{extra}
[frames]
count = 400
spacing = "log"
start_s = 1.0e-3
end_s = {end_s:?}
"#
    );
    let p = dir.join("ballistic.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn rows(csv: &Path) -> Vec<(f64, f64)> {
    let mut r = csv::Reader::from_path(csv).unwrap();
    let h = r.headers().unwrap().clone();
    let it = h.iter().position(|c| c == "time_s").unwrap();
    let id = h.iter().position(|c| c == "distance_m").unwrap();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            (rec[it].parse().unwrap(), rec[id].parse().unwrap())
        })
        .collect()
}

#[test]
fn an_exact_escape_run_follows_the_closed_form_parabola_to_1e_10() {
    let dir = tempfile::tempdir().unwrap();
    let r0 = 1.7384e6;
    let cfg = config(dir.path(), escape_speed_m_s(GM, r0), 1e10, "");
    let out = dir.path().join("out");
    Command::cargo_bin("lunacam")
        .unwrap()
        .args([
            "run",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "-q",
        ])
        .assert()
        .code(0);
    let rows = rows(&out.join("curve.csv"));
    assert_eq!(rows.len(), 400);
    let mut worst: f64 = 0.0;
    for &(t, d) in &rows {
        let exact = escape_distance_exact(r0, GM, t);
        worst = worst.max((d / exact - 1.0).abs());
    }
    assert!(worst <= 1e-10, "largest relative deviation {worst:e}");
    // 1e-3 s … 1e10 s: hundreds of steps at most, not billions
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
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
    let cfg = config(dir.path(), 1500.0, 1e6, "");
    let out = dir.path().join("out");
    let a = Command::cargo_bin("lunacam")
        .unwrap()
        .args(["run", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .assert()
        .code(2);
    let err = String::from_utf8(a.get_output().stderr.clone()).unwrap();
    assert!(err.contains("reaches the surface at t = "), "{err}");
    assert!(err.contains("stop_at_impact = true"), "{err}");
    assert!(!out.exists());

    let cfg = config(dir.path(), 1500.0, 1e6, "stop_at_impact = true");
    let a = Command::cargo_bin("lunacam")
        .unwrap()
        .args(["run", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .assert()
        .code(0);
    let stdout = String::from_utf8(a.get_output().stdout.clone()).unwrap();
    assert!(
        stdout.contains("the sequence stops there after"),
        "{stdout}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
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
    let cfg = config(dir.path(), 1500.0, 1e6, "");
    let out = dir.path().join("conv");
    let a = Command::cargo_bin("lunacam")
        .unwrap()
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
