//! No data lost: an interrupted run leaves the previous results untouched and can be resumed
//! to byte-identical results; a full disk fails cleanly.

use assert_cmd::cargo::CommandCargoExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn long_config(dir: &Path) -> PathBuf {
    // ~5 s of sunlit adaptive frames: long enough to interrupt
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/half-moon.toml"),
    )
    .unwrap()
    .replace("phase_angle_deg = 90.0", "phase_angle_deg = 60.0")
    .replace("count = 400", "count = 60000");
    let p = dir.join("long.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn lunacam() -> Command {
    Command::cargo_bin("lunacam").unwrap()
}

/// Start a run, send SIGTERM after `after`, and return (exit code, stderr, seconds from the
/// signal to the exit).
fn interrupt(args: &[&str], after: Duration) -> (Option<i32>, String, f64) {
    let mut child = lunacam()
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(after);
    let sent = Instant::now();
    Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    // hang guard only: the run must stop by itself at its next chunk of frames
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if sent.elapsed() > Duration::from_secs(60) {
            child.kill().unwrap();
            panic!("the run did not stop after SIGTERM");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let waited = sent.elapsed().as_secs_f64();
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        waited,
    )
}

#[test]
fn an_interrupted_run_keeps_the_previous_results_and_resumes_to_identical_output() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = long_config(dir.path());
    let cfg_s = cfg.to_str().unwrap();
    let out = dir.path().join("out");
    let out_s = out.to_str().unwrap();
    // a complete earlier run of another config in the same folder
    let lecture = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/lecture.toml");
    assert!(lunacam()
        .args(["run", lecture.to_str().unwrap(), "--out", out_s, "-q"])
        .status()
        .unwrap()
        .success());
    let before = std::fs::read(out.join("curve.csv")).unwrap();

    let (code, stderr, waited) = interrupt(
        &["run", cfg_s, "--out", out_s, "--force", "-q"],
        Duration::from_millis(800),
    );
    assert_eq!(code, Some(3), "{stderr}");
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
    assert!(lunacam()
        .args(["run", cfg_s, "--out", clean.to_str().unwrap(), "-q"])
        .status()
        .unwrap()
        .success());
    assert_eq!(
        std::fs::read(out.join("curve.csv")).unwrap(),
        std::fs::read(clean.join("curve.csv")).unwrap(),
        "a resumed curve is byte-identical to an uninterrupted one"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert!(json["resumed_from_frame"].as_u64().unwrap() > 0);
}

#[test]
fn resume_refuses_when_there_is_nothing_to_resume_or_the_config_changed() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = long_config(dir.path());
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
    std::fs::write(
        &cfg,
        std::fs::read_to_string(&cfg)
            .unwrap()
            .replace("albedo = 0.12", "albedo = 0.13"),
    )
    .unwrap();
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
    let cfg = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/lecture.toml");
    let big = dir.path().join("big.toml");
    std::fs::write(
        &big,
        std::fs::read_to_string(&cfg)
            .unwrap()
            .replace("count = 400", "count = 20000"),
    )
    .unwrap();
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
