//! The checks can fail: deliberate faults of the size each check claims to catch make
//! `lunacam check` exit 1, and no fault exits 0 (issue #12's contract table). Needs the
//! `fault-injection` feature (`.ci/run`: `cargo test --release --features fault-injection
//! --test fault_injection`); without it this file is empty.
#![cfg(feature = "fault-injection")]

use assert_cmd::Command;
use std::path::{Path, PathBuf};

fn config(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("configs/{name}.toml"))
}

/// `lunacam check CONFIG [extra]` (a shipped config) with LUNACAM_FAULT = `fault`: (exit
/// code, stdout).
fn check(name: &str, fault: &str, extra: &[&str]) -> (i32, String) {
    check_path_with(&config(name), fault, extra)
}

/// `lunacam check PATH [extra]` with LUNACAM_FAULT = `fault`: (exit code, stdout).
fn check_path_with(path: &Path, fault: &str, extra: &[&str]) -> (i32, String) {
    let mut cmd = Command::cargo_bin("lunacam").unwrap();
    cmd.arg("check").arg(path).args(extra);
    if fault.is_empty() {
        cmd.env_remove("LUNACAM_FAULT");
    } else {
        cmd.env("LUNACAM_FAULT", fault);
    }
    let out = cmd.output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
    )
}

const SUNLIT_1E10: [&str; 3] = ["half-moon", "full-moon-lambert", "full-moon-from-earth"];
const UNIFORM: [&str; 2] = ["lecture", "ascent-escape"];

#[test]
fn no_fault_passes_every_config() {
    for name in SUNLIT_1E10.iter().chain(&UNIFORM).chain(&["sunlit-frames"]) {
        let (code, out) = check(name, "", &[]);
        assert_eq!(code, 0, "{name}: {out}");
        assert!(!out.contains("FAIL"), "{name}: {out}");
    }
}

#[test]
fn value_bias_1e_9_fails_every_sunlit_config_at_tolerance_1e_10() {
    for name in SUNLIT_1E10 {
        let (code, out) = check(name, "value-bias=1e-9", &[]);
        assert_eq!(code, 1, "{name}: {out}");
        assert!(out.contains("FAIL pixel-vs-reference"), "{name}: {out}");
    }
    // sunlit-frames runs at 1e-9: the bias is still caught
    assert_eq!(check("sunlit-frames", "value-bias=1e-9", &[]).0, 1);
}

#[test]
fn value_bias_1e_13_fails_every_uniform_config() {
    for name in UNIFORM {
        let (code, out) = check(name, "value-bias=1e-13", &[]);
        assert_eq!(code, 1, "{name}: {out}");
        assert!(out.contains("FAIL pixel-vs-reference"), "{name}: {out}");
        // and a bias below the allowance (8 ulps) is not reported
        let (code, out) = check(name, "value-bias=1e-17", &[]);
        assert_eq!(code, 0, "{name}: {out}");
    }
}

/// An error estimate 1e-6 too small is caught where the true error is above the check's
/// rounding floor (16ε + 8 ulps + the reference's error, ~6e-15): a sunlit run at tolerance
/// 1e-6 (Lambert, g = 30°, 1 + 1e-7 R to 1e15 R, 512 frames: interpolated across the run,
/// its pixels up to 1.5e-10 off the reference, within their estimates). sunlit-frames was this test's config until its body
/// irradiance, 1.2e-13 off a hair above the surface, became exact to rounding (5e-15 of the
/// reference: the arcs path's grading toward the limb, tests/direct_path.rs), as half-moon's
/// frames did before it (issue 15's closed forms): no estimate fault can show below the floor.
#[test]
fn estimate_scale_1e_6_fails_a_sunlit_config() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("loose.toml");
    let text = "name = \"loose\"\n[body]\nradius_m = 1737400.0\n[surface]\nmodel = \"lambertian\"\n\
         albedo = 0.12\n[sun]\nirradiance_w_m2 = 1361.0\nphase_angle_deg = 30.0\n[camera]\n\
         focal_length_m = 0.05\npixel_pitch_m = 1e-05\nweighting = \"irradiance\"\n[trajectory]\n\
         kind = \"linear\"\nstart_distance_m = 1737400.0868699998\nspeed_m_s = 2400.0\n[frames]\n\
         count = 512\nspacing = \"log\"\nfrom_distance_m = 1737400.17374\nto_distance_m = 1.7374e+21\n\
         [integrator]\nmethod = \"auto\"\ntolerance = 1e-06\n";
    std::fs::write(&path, text).unwrap();
    let (code, out) = check_path_with(&path, "", &[]);
    assert_eq!(code, 0, "no fault: {out}");
    let (code, out) = check_path_with(&path, "estimate-scale=1e-6", &[]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("FAIL"), "{out}");
}

#[test]
fn frame_bias_fails_and_names_the_frame_with_verify_all() {
    // the first and last frame, the frames beside both boundaries, and some in between
    for k in [0u64, 1, 150, 297, 298, 301, 304, 305, 350, 399] {
        let (code, out) = check(
            "half-moon",
            &format!("frame-bias={k}:1e-9"),
            &["--verify", "all"],
        );
        assert_eq!(code, 1, "K={k}: {out}");
        assert!(
            out.contains(&format!("1 failing frame(s), the first: frame {k} (")),
            "K={k}: {out}"
        );
    }
}

#[test]
fn frame_bias_1e_9_fails_the_comparison_of_every_frame() {
    // every K of half-moon: the comparison `check --verify all` makes on each frame fails
    // with the frame biased and holds without (the CLI test above shows it is reported)
    let plan = lunacam::config::load_plan(&config("half-moon")).unwrap();
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let mut records = Vec::new();
    lunacam::pipeline::sequence::run_frames::<lunacam::trajectory::TrajectoryError>(
        &plan,
        &cancel,
        |r| {
            records.push(*r);
            Ok(())
        },
    )
    .unwrap();
    assert_eq!(records.len(), 400);
    let checker = lunacam::pipeline::check::Checker::new(&plan);
    for r in &records {
        let (clean, _) = checker.verify_frame(r);
        assert!(
            !clean.failed(),
            "frame {} fails without a fault: {clean:?}",
            r.frame
        );
        let mut biased = *r;
        let f = lunacam::fault::Faults::parse(&format!("frame-bias={}:1e-9", r.frame)).unwrap();
        f.apply_frame(r.frame, &mut biased.pixel, &mut biased.body_irradiance);
        let (pair, _) = checker.verify_frame(&biased);
        assert!(
            pair.failed(),
            "frame {}: bias not caught: {pair:?}",
            r.frame
        );
        // the margin: the bias is at least twice the allowance
        assert!(
            (pair.value - pair.reference).abs() > 2.0 * pair.allowance,
            "frame {}: {pair:?}",
            r.frame
        );
    }
}

#[test]
fn the_other_checks_fail_on_their_own_faults() {
    // boundary distances 1e-13 off: `boundary-distances` (4 ulps)
    let (code, out) = check("lecture", "boundary-bias=1e-13", &[]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("FAIL boundary-distances"), "{out}");
    // ballistic boundary times 1e-11 off: `boundary-times` against the Kepler closed form
    let (code, out) = check("ascent-escape", "boundary-time-bias=1e-11", &[]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("FAIL boundary-times"), "{out}");
    // the whole body's irradiance 1e-9 off: `body-irradiance`
    let (code, out) = check("half-moon", "body-bias=1e-9", &[]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("FAIL body-irradiance"), "{out}");
}

#[test]
fn a_misspelt_fault_is_refused() {
    let (code, _) = check("lecture", "valeu-bias=1e-9", &[]);
    assert_eq!(code, 2);
}

/// A `lunacam run` killed at every checkpoint of its output folder's commit (`commit-abort=N`:
/// an abort, as a kill) leaves nothing lost: whenever run.json shows, no staging folder is
/// left (a finished run must not look interrupted), and the next lunacam on the folder (`run`,
/// with `--resume` when the staging folder holds a resume state) leaves the results of a
/// clean run, byte for byte, and no bookkeeping of the killed commit.
#[test]
fn a_run_killed_at_every_commit_checkpoint_loses_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let run = |out: &Path, fault: Option<u32>, resume: bool| {
        let mut cmd = Command::cargo_bin("lunacam").unwrap();
        cmd.arg("run")
            .arg(config("lecture"))
            .arg("--out")
            .arg(out)
            .arg("-q");
        if resume {
            cmd.arg("--resume");
        }
        match fault {
            Some(n) => cmd.env("LUNACAM_FAULT", format!("commit-abort={n}")),
            None => cmd.env_remove("LUNACAM_FAULT"),
        };
        cmd.output().unwrap()
    };
    let clean = dir.path().join("clean");
    assert!(run(&clean, None, false).status.success());
    let control = |o: &Path| o.join(".lunacam");
    for n in 1..=lunacam::fault::COMMIT_CHECKPOINTS {
        let o = dir.path().join(format!("killed-{n}"));
        let r = run(&o, Some(n), false);
        assert_eq!(
            r.status.code(),
            None,
            "checkpoint {n}: the run was to abort"
        );
        let staging = control(&o).join("staging-run");
        if o.join("run.json").exists() {
            assert!(
                !staging.exists(),
                "checkpoint {n}: run.json beside a staging folder"
            );
        }
        let resume = staging.join("resume.json").is_file();
        let r = run(&o, None, resume);
        let err = String::from_utf8_lossy(&r.stderr);
        // a resume completes; a plain run refuses to overwrite the results, saying that the
        // killed commit was just completed, or (killed after its last step) that they exist
        assert!(
            r.status.success()
                || err.contains("has just been completed")
                || (n == lunacam::fault::COMMIT_CHECKPOINTS && err.contains("already holds")),
            "checkpoint {n}: {err}"
        );
        for f in ["curve.csv", "curve.png", "curve.svg"] {
            assert_eq!(
                std::fs::read(o.join(f)).unwrap(),
                std::fs::read(clean.join(f)).unwrap(),
                "checkpoint {n}: {f}"
            );
        }
        assert!(o.join("run.json").is_file(), "checkpoint {n}: run.json");
        for gone in [
            "staging-run",
            "backup-run",
            "committing-run",
            "summary-run.json",
        ] {
            assert!(
                !control(&o).join(gone).exists(),
                "checkpoint {n}: {gone} left"
            );
        }
    }
}

/// The Lommel–Seeliger plateau of the bug reports A and B (`ph_90_plateau`, `ph_150_plateau`):
/// d/R 1.5…70 at phase `g`, tolerance 1e-12.
fn lommel_seeliger_plateau(dir: &Path, g: f64) -> PathBuf {
    let path = dir.join(format!("ph_{g}_plateau.toml"));
    let text = format!(
        "name = \"ph\"\n[body]\nradius_m = 1737.4e3\n[surface]\nmodel = \"lommel-seeliger\"\n\
         albedo = 0.12\n[sun]\nirradiance_w_m2 = 1361.0\nphase_angle_deg = {g}\n[camera]\n\
         focal_length_m = 0.05\npixel_pitch_m = 1.0e-3\n[trajectory]\nkind = \"linear\"\n\
         start_distance_m = 1.74e6\nspeed_m_s = 1000.0\n[frames]\ncount = 200\nspacing = \"log\"\n\
         from_distance_m = 2606100.0\nto_distance_m = 121618000.0\n[integrator]\n\
         method = \"adaptive\"\ntolerance = 1e-12\n"
    );
    std::fs::write(&path, text).unwrap();
    path
}

/// `lunacam check PATH` with LUNACAM_FAULT = `fault`: (exit code, stdout).
fn check_path(path: &Path, fault: &str) -> (i32, String) {
    check_path_with(path, fault, &[])
}

#[test]
fn the_body_check_passes_a_correct_lommel_seeliger_crescent_and_catches_1e_11() {
    // Bugs A and B: at g = 150° the value's estimate missed the crescent's sensitivity to the
    // rounding of its geometry, at g = 90° the reference was 4.3e-13 off with a smaller
    // estimate; both failed `body-irradiance` on correct values. Now both pass, and a bias of
    // 1e-11 of the whole body's irradiance still fails the check.
    let dir = tempfile::tempdir().unwrap();
    for g in [90.0, 150.0] {
        let path = lommel_seeliger_plateau(dir.path(), g);
        let (code, out) = check_path(&path, "");
        assert_eq!(code, 0, "g={g}: {out}");
        assert!(out.contains("pass body-irradiance"), "g={g}: {out}");
        let (code, out) = check_path(&path, "body-bias=1e-11");
        assert_eq!(code, 1, "g={g}: {out}");
        assert!(out.contains("FAIL body-irradiance"), "g={g}: {out}");
    }
}
