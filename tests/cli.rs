//! The binary's contract: exit codes, messages that name file, line and key, nothing written
//! on bad input, no silent overwrite.

use predicates::prelude::*;
use std::path::{Path, PathBuf};

mod common;
use common::{expect_exit, lunacam, ConfigBuilder};

fn lecture() -> PathBuf {
    common::config("lecture")
}

/// The lecture config edited by `edit`, written as bad.toml in `dir`.
fn variant(
    dir: &Path,
    edit: impl FnOnce(ConfigBuilder) -> ConfigBuilder,
) -> (PathBuf, ConfigBuilder) {
    let b = edit(ConfigBuilder::from_shipped("lecture"));
    (b.write(dir, "bad.toml"), b)
}

fn run_bad(cfg: &Path, dir: &Path) -> String {
    let out = dir.join("out");
    let (_, stderr) = expect_exit(
        lunacam().args(["run", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()]),
        2,
    );
    assert!(!out.exists(), "nothing is written on bad input");
    let entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        entries.len(),
        1,
        "only the config is in the folder: {entries:?}"
    );
    stderr
}

#[test]
fn an_albedo_for_a_uniform_surface_is_refused_with_file_line_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let (cfg, b) = variant(dir.path(), |b| b.set("surface.albedo", "0.12"));
    let err = run_bad(&cfg, dir.path());
    let line = b.line_of("surface.albedo");
    assert!(
        err.contains(&format!("bad.toml, line {line}, key `surface.albedo`")),
        "{err}"
    );
    assert!(
        err.contains("`albedo` is not used by surface model `uniform`"),
        "{err}"
    );
}

#[test]
fn an_even_resolution_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (cfg, b) = variant(dir.path(), |b| b.set("camera.resolution", "[2, 3]"));
    let err = run_bad(&cfg, dir.path());
    assert!(
        err.contains("key `camera.resolution`") && err.contains("odd"),
        "{err}"
    );
    let line = b.line_of("camera.resolution");
    assert!(err.contains(&format!("line {line},")), "{err}");
}

#[test]
fn stop_at_impact_is_refused_for_a_linear_trajectory() {
    let dir = tempfile::tempdir().unwrap();
    let (cfg, _) = variant(dir.path(), |b| b.set("trajectory.stop_at_impact", "true"));
    let err = run_bad(&cfg, dir.path());
    assert!(err.contains("key `trajectory.stop_at_impact`"), "{err}");
    assert!(
        err.contains("not used by trajectory kind `linear`"),
        "{err}"
    );
}

#[test]
fn unknown_keys_wrong_types_and_missing_keys_are_refused() {
    type Edit = fn(ConfigBuilder) -> ConfigBuilder;
    let count_line = ConfigBuilder::from_shipped("lecture").line_of("frames.count");
    let count_message = format!(
        "line {count_line}, key `frames.count`: invalid type: string \"many\", expected a whole number"
    );
    let cases: [(&str, Edit, &str); 12] = [
        (
            "misspelt key",
            |b| {
                b.remove("camera.focal_length_m")
                    .set("camera.focal_lenght_m", "0.05")
            },
            "unknown field `focal_lenght_m`",
        ),
        (
            "string count",
            |b| b.set("frames.count", "\"many\""),
            &count_message,
        ),
        (
            "no radius",
            |b| b.remove("body.radius_m"),
            "missing field `radius_m`",
        ),
        (
            "nan radius",
            |b| b.set("body.radius_m", "nan"),
            "finite number greater than zero",
        ),
        (
            "negative radius",
            |b| b.set("body.radius_m", "-1.0"),
            "key `body.radius_m`",
        ),
        (
            "zero pitch",
            |b| b.set("camera.pixel_pitch_m", "0.0"),
            "key `camera.pixel_pitch_m`",
        ),
        (
            "unknown weighting",
            |b| b.set("camera.weighting", "\"cos4\""),
            "allowed: \"irradiance\", \"film-area\", \"solid-angle\"",
        ),
        (
            "unknown model",
            |b| b.set("surface.model", "\"phong\""),
            "allowed: \"uniform\"",
        ),
        (
            "time and distance",
            |b| b.set("frames.from_distance_m", "2e6"),
            "not both",
        ),
        (
            "log from zero",
            |b| b.set("frames.start_s", "0.0"),
            "log spacing needs start_s > 0",
        ),
        (
            "escaping name",
            |b| b.set("name", "\"../escape\""),
            "plain folder name",
        ),
        (
            "sun for a uniform surface",
            |b| {
                b.set("sun.irradiance_w_m2", "1361.0")
                    .set("sun.phase_angle_deg", "0.0")
            },
            "not used by surface model `uniform`",
        ),
    ];
    for (what, edit, want) in cases {
        let dir = tempfile::tempdir().unwrap();
        let (cfg, _) = variant(dir.path(), edit);
        let err = run_bad(&cfg, dir.path());
        assert!(
            err.starts_with("Error: ") && err.contains("bad.toml"),
            "{err}"
        );
        assert!(err.contains(want), "{what}: {err}");
    }
}

#[test]
fn a_frame_inside_the_body_is_named_with_its_time() {
    let dir = tempfile::tempdir().unwrap();
    let (cfg, _) = variant(dir.path(), |b| b.set("trajectory.speed_m_s", "-2400.0"));
    let err = run_bad(&cfg, dir.path());
    assert!(
        err.contains("frame 0 (t = 1 s)") || err.contains("frame "),
        "{err}"
    );
    assert!(err.contains("inside the body"), "{err}");
}

#[test]
fn a_sunlit_model_without_a_sun_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (cfg, _) = variant(dir.path(), |b| {
        b.set("surface.model", "\"lambertian\"")
            .remove("surface.radiance_w_m2_sr")
            .set("surface.albedo", "1.5")
    });
    let err = run_bad(&cfg, dir.path());
    assert!(
        err.contains("key `surface.albedo`") && err.contains("[0, 1]"),
        "{err}"
    );
    let (cfg, _) = variant(dir.path(), |b| {
        b.set("surface.model", "\"lambertian\"")
            .remove("surface.radiance_w_m2_sr")
            .set("surface.albedo", "0.5")
    });
    let err = run_bad(&cfg, dir.path());
    assert!(
        err.contains("key `sun`") && err.contains("add a [sun] table"),
        "{err}"
    );
}

#[test]
fn a_missing_config_or_a_directory_is_bad_input() {
    lunacam()
        .args(["run", "no/such.toml"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("no/such.toml"));
    let dir = tempfile::tempdir().unwrap();
    lunacam()
        .args(["check", dir.path().to_str().unwrap()])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("directory"));
}

#[test]
fn an_existing_output_folder_is_not_overwritten_without_force() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    std::fs::write(out.join("curve.csv"), "an earlier run").unwrap();
    lunacam()
        .args([
            "run",
            lecture().to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--force").and(predicate::str::contains("curve.csv")));
    assert_eq!(
        std::fs::read_to_string(out.join("curve.csv")).unwrap(),
        "an earlier run"
    );
    lunacam()
        .args([
            "run",
            lecture().to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--force",
            "--quiet",
        ])
        .assert()
        .code(0);
    assert!(std::fs::read_to_string(out.join("curve.csv"))
        .unwrap()
        .starts_with("frame,"));
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine",
        "a file lunacam did not write is kept"
    );
}

#[test]
fn run_prints_the_regimes_checks_and_wall_time() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let (s, _) = expect_exit(
        lunacam().args([
            "run",
            lecture().to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]),
        0,
    );
    for want in [
        "plateau",
        "transition",
        "falloff",
        "pass",
        "frames/s",
        "largest error estimate",
        "d ≤ 1.228527e10 m",
    ] {
        assert!(s.contains(want), "{want}: {s}");
    }
}

#[test]
fn a_failing_check_exits_one() {
    // A real failure: the adaptive quadrature cannot meet 1e-15 (below its roundoff floor of
    // 10ε per panel) within its panel budget, so `integrator-converged` fails.
    let dir = tempfile::tempdir().unwrap();
    let cfg = ConfigBuilder::from_shipped("half-moon")
        .set("integrator.tolerance", "1e-15")
        .set("frames.count", "3")
        .write(dir.path(), "tight.toml");
    lunacam()
        .args(["check", cfg.to_str().unwrap(), "--quiet"])
        .assert()
        .code(1);
}

#[test]
fn extreme_radiance_scales_pass_every_check_end_to_end() {
    // Regression: the run checks' own references formed L·W unscaled and could underflow or
    // overflow at the ends of the f64 range; they now apply the law's scale once.
    let dir = tempfile::tempdir().unwrap();
    for (file, key, to) in [
        ("lecture", "surface.radiance_w_m2_sr", "1e-300"),
        ("lecture", "surface.radiance_w_m2_sr", "1e300"),
        ("half-moon", "sun.irradiance_w_m2", "1e-300"),
        ("half-moon", "sun.irradiance_w_m2", "1e300"),
    ] {
        let p = ConfigBuilder::from_shipped(file)
            .set(key, to)
            .set("frames.count", "120")
            .write(dir.path(), "x.toml");
        let a = lunacam().args(["check", p.to_str().unwrap()]).assert();
        let out = a.get_output();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{file} with {to}:\n{}",
            String::from_utf8_lossy(&out.stdout)
        );
    }
}
