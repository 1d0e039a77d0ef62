//! No data lost: an interrupted run leaves the previous results untouched and can be resumed
//! to byte-identical results; a full disk fails cleanly.

use std::process::{Command, Stdio};
use std::time::Duration;

mod common;
use common::{interrupt, lunacam, read_json, run, ConfigBuilder};

/// A Lommel–Seeliger half Moon at phase 60° over 200000 frames: ~3 s on two cores (~20 µs a
/// frame on one), long enough to interrupt at 0.8 s. The Lambert half Moon this test used first
/// (~10 µs a frame once its radial integral had a closed form) and then 10000 Lommel–Seeliger
/// frames (~20 µs a frame once its azimuth integral had one, issue 15) each finished before the
/// signal; when the path gets faster again, lengthen this run (the exit-code assertion below
/// says so). Its runs go frame by frame (`LUNACAM_TABLES=off`, set here for every lunacam this
/// test binary starts):
/// interpolated across the run (pipeline/distance_table.rs) the 200000 frames take ~0.3 s, and
/// the signal would land in the figures instead.
fn long_config() -> ConfigBuilder {
    std::env::set_var("LUNACAM_TABLES", "off");
    ConfigBuilder::from_shipped("half-moon")
        .set("surface.model", "\"lommel-seeliger\"")
        .set("sun.phase_angle_deg", "60.0")
        .set("frames.count", "200000")
}

#[test]
fn an_interrupted_run_keeps_the_previous_results_and_resumes_to_identical_output() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = long_config().write(dir.path(), "long.toml");
    let cfg_s = cfg.to_str().unwrap();
    let out = dir.path().join("out");
    let out_s = out.to_str().unwrap();
    // a complete earlier run of another config in the same folder
    run(&common::config("lecture"), &out, &[]);
    let before = std::fs::read(out.join("curve.csv")).unwrap();

    let (code, stderr, waited) = interrupt(
        &["run", cfg_s, "--out", out_s, "--force", "-q"],
        Duration::from_millis(800),
    );
    assert_eq!(
        code,
        Some(3),
        "exit 3 (interrupted) expected; exit 0 means the run finished before the signal and \
         long_config must be made longer: {stderr}"
    );
    assert!(
        stderr.contains("interrupted after") && stderr.contains("--resume"),
        "{stderr}"
    );
    eprintln!("stopped {waited:.3} s after SIGTERM");
    assert_eq!(
        std::fs::read(out.join("curve.csv")).unwrap(),
        before,
        "the previous results are untouched"
    );
    let partial = out.join(".lunacam/staging-run");
    assert!(partial.join("curve.csv").is_file() && partial.join("resume.json").is_file());

    // a fresh run without --resume or --force refuses to discard the partial results
    let o = lunacam()
        .args(["run", cfg_s, "--out", out_s, "-q"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));

    // resume, then compare with an uninterrupted run
    let o = lunacam()
        .args(["run", cfg_s, "--out", out_s, "--resume", "--force", "-q"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        !partial.exists(),
        "the staging folder is gone after completion"
    );
    let clean = dir.path().join("clean");
    run(&cfg, &clean, &[]);
    assert_eq!(
        std::fs::read(out.join("curve.csv")).unwrap(),
        std::fs::read(clean.join("curve.csv")).unwrap(),
        "a resumed curve is byte-identical to an uninterrupted one"
    );
    let json = read_json(&out.join("run.json"));
    assert!(json["resumed_from_frame"].as_u64().unwrap() > 0);
}

#[test]
fn resume_refuses_when_there_is_nothing_to_resume_or_the_config_changed() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = long_config().write(dir.path(), "long.toml");
    let out = dir.path().join("o");
    let o = lunacam()
        .args([
            "run",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--resume",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no interrupted run to continue"));
    let (code, _, _) = interrupt(
        &[
            "run",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "-q",
        ],
        Duration::from_millis(600),
    );
    assert_eq!(code, Some(3));
    long_config()
        .set("surface.albedo", "0.13")
        .write(dir.path(), "long.toml");
    let o = lunacam()
        .args([
            "run",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--resume",
        ])
        .output()
        .unwrap();
    assert_ne!(o.status.code(), Some(0));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("configuration changed"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn a_full_disk_fails_cleanly_and_keeps_the_frames_for_resume() {
    // A 64 KiB tmpfs (needs root and mount; skipped with a note where unavailable).
    let dir = tempfile::tempdir().unwrap();
    let mnt = dir.path().join("tiny");
    std::fs::create_dir(&mnt).unwrap();
    let mounted = Command::new("mount")
        .args([
            "-t",
            "tmpfs",
            "-o",
            "size=64k",
            "tmpfs",
            mnt.to_str().unwrap(),
        ])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        eprintln!("note: cannot mount a tiny tmpfs here; full-disk test skipped");
        return;
    }
    let big = ConfigBuilder::from_shipped("lecture")
        .set("frames.count", "20000")
        .write(dir.path(), "big.toml");
    let out = mnt.join("run");
    let o = lunacam()
        .args([
            "run",
            big.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "-q",
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    // no result file is half-written into the output folder; the frames computed before the
    // disk filled are kept in the staging folder for --resume (issue 11: nothing computed is
    // lost by a failure)
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .map(|d| d.map(|e| e.unwrap().file_name()).collect())
        .unwrap_or_default();
    let staged = out.join(".lunacam/staging-run/resume.json").is_file();
    Command::new("umount").arg(&mnt).status().unwrap();
    assert_eq!(o.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("No space left on device"), "{stderr}");
    assert!(
        leftovers.iter().all(|n| n == ".lunacam"),
        "nothing half-written is left: {leftovers:?}"
    );
    assert!(staged && stderr.contains("--resume"), "{stderr}");
}
