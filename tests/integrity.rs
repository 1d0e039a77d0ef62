//! Integrity (issue 11, part A): no interruption, second run or hostile file loses a user's
//! results. Every test here failed on main before the fix; set `LUNACAM_BIN` to another
//! binary (e.g. main's) to run them against it. Each test says how main failed.

mod common;

use common::{config, ConfigBuilder};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The binary under test: `LUNACAM_BIN`, else this crate's.
fn bin() -> Command {
    match std::env::var_os("LUNACAM_BIN") {
        Some(p) => Command::new(p),
        None => Command::new(assert_cmd::cargo::cargo_bin("lunacam")),
    }
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Run to completion, with a hang guard of `limit`.
fn run_with_limit(cmd: &mut Command, limit: Duration) -> Output {
    let child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_limit(child, limit)
}

fn wait_limit(mut child: Child, limit: Duration) -> Output {
    let t = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t.elapsed() > limit {
            child.kill().unwrap();
            let o = child.wait_with_output().unwrap();
            panic!("did not finish within {limit:?}: {}", stderr(&o));
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.wait_with_output().unwrap()
}

fn out(args: &[&str]) -> Output {
    run_with_limit(bin().args(args), Duration::from_secs(60))
}

fn signal(child: &Child, sig: &str) {
    Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .unwrap();
}

/// Start `args`, send `sig` after `after`; (output, seconds from the signal to the exit).
fn interrupt(args: &[&str], after: Duration, sig: &str) -> (Output, f64) {
    let child = bin()
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(after);
    let t = Instant::now();
    signal(&child, sig);
    let o = wait_limit(child, Duration::from_secs(30));
    (o, t.elapsed().as_secs_f64())
}

/// half-moon with `count` frames (~10k sunlit adaptive frames per second on 2 cores).
fn long(dir: &Path, count: u64) -> PathBuf {
    ConfigBuilder::from_shipped("half-moon")
        .set("frames.count", &count.to_string())
        .write(dir, "long.toml")
}

/// curve.csv of an uninterrupted run of `cfg` into `dir`/clean (asserting it succeeds): what
/// every interrupted-then-resumed run must reproduce byte for byte.
fn clean_curve(dir: &Path, cfg: &Path) -> Vec<u8> {
    let clean = dir.join("clean");
    assert_eq!(
        out(&["run", s(cfg), "--out", s(&clean), "-q"])
            .status
            .code(),
        Some(0)
    );
    std::fs::read(clean.join("curve.csv")).unwrap()
}

fn staging(out: &Path) -> PathBuf {
    out.join(".lunacam/staging-run")
}

/// Every file under `dir` (relative path → bytes), `.lunacam/` left out.
fn tree(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    fn walk(base: &Path, d: &Path, m: &mut std::collections::BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(base).unwrap().to_string_lossy().to_string();
            if rel == ".lunacam" {
                continue;
            }
            if p.is_dir() {
                walk(base, &p, m);
            } else {
                m.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    let mut m = Default::default();
    walk(dir, dir, &mut m);
    m
}

/// The result files that must be byte-identical between two runs (run.json holds times).
fn results(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    let mut t = tree(dir);
    t.retain(|k, _| k == "curve.csv" || k.starts_with("frames/"));
    t
}

// ---------------------------------------------------------------------------------------
// Resume: nothing computed is lost; kill at any moment, resume → identical bytes
// ---------------------------------------------------------------------------------------

/// Main: the kill 20 ms in left a 0-byte curve.csv and the resume wrote rows without a
/// header; a kill before resume.json existed left an unresumable staging folder that a fresh
/// run refused ("continue with --resume"), so the sequence below never completed.
#[test]
fn killed_at_many_moments_and_resumed_the_results_are_byte_identical() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = ConfigBuilder::from_shipped("sunlit-frames")
        .set("frames.count", "3000")
        .set("outputs.every", "150")
        .set("camera.resolution", "[41, 41]")
        .write(dir.path(), "frames.toml");
    let o = dir.path().join("o");
    for ms in [1, 5, 15, 30, 60, 120, 250, 400, 700] {
        if o.join("run.json").is_file() {
            break; // completed before the kill (a fast machine): nothing more to interrupt
        }
        let mut args = vec!["run", s(&cfg), "--out", s(&o), "-q"];
        if staging(&o).join("resume.json").is_file() {
            args.push("--resume");
        }
        let (_o, _) = interrupt(&args, Duration::from_millis(ms), "-KILL");
    }
    if !o.join("run.json").is_file() {
        let mut args = vec!["run", s(&cfg), "--out", s(&o), "-q"];
        if staging(&o).join("resume.json").is_file() {
            args.push("--resume");
        }
        let r = out(&args);
        assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    }
    let clean = dir.path().join("clean");
    let r = out(&["run", s(&cfg), "--out", s(&clean), "-q"]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    let (a, b) = (results(&o), results(&clean));
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "the same files"
    );
    for (k, v) in &a {
        assert!(v == &b[k], "{k} differs from the uninterrupted run's");
    }
    assert!(!staging(&o).exists(), "no staging folder left");
}

/// An interrupted run (SIGTERM) of `cfg` into `o`; asserts it stopped with staged rows.
fn interrupted_run(cfg: &Path, o: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["run", s(cfg), "--out", s(o), "-q"];
    args.extend_from_slice(extra);
    let (r, _) = interrupt(&args, Duration::from_millis(300), "-TERM");
    assert_eq!(r.status.code(), Some(3), "{}", stderr(&r));
    assert!(staging(o).join("curve.csv").is_file(), "{}", stderr(&r));
    r
}

/// Main: a torn header was fused with row 0 (exit 0), a torn row was kept, a missing
/// curve.csv failed the resume and deleted the staged run.
#[test]
fn resume_trims_a_torn_row_or_header_and_survives_a_missing_curve() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = long(dir.path(), 60_000);
    let want = clean_curve(dir.path(), &cfg);
    let first = dir.path().join("first");
    interrupted_run(&cfg, &first, &[]);
    for damage in ["torn row", "torn header", "missing"] {
        // a copy of the interrupted folder, damaged
        let o = dir.path().join(damage.replace(' ', "-"));
        let copied = Command::new("cp")
            .args(["-a", s(&first), s(&o)])
            .status()
            .unwrap();
        assert!(copied.success());
        let csv = staging(&o).join("curve.csv");
        let text = std::fs::read(&csv).unwrap();
        match damage {
            "torn row" => {
                let cut = text.len() - 7; // inside the last complete row or the torn one
                std::fs::write(&csv, &text[..cut]).unwrap();
            }
            "torn header" => std::fs::write(&csv, &text[..20]).unwrap(),
            _ => std::fs::remove_file(&csv).unwrap(),
        }
        let r = out(&["run", s(&cfg), "--out", s(&o), "--resume", "-q"]);
        assert_eq!(r.status.code(), Some(0), "{damage}: {}", stderr(&r));
        assert!(
            std::fs::read(o.join("curve.csv")).unwrap() == want,
            "{damage}: the resumed curve differs from the uninterrupted one"
        );
    }
}

/// Main: a comment-only change was refused ("its hash differs"); a changed value was refused
/// with "run again with --force" and the staged frames were deleted; an unreadable
/// resume.json deleted them too.
#[test]
fn a_changed_config_is_refused_naming_the_key_and_keeps_the_frames_a_comment_may_resume() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = long(dir.path(), 60_000);
    let o = dir.path().join("o");
    interrupted_run(&cfg, &o, &[]);
    let original = std::fs::read_to_string(&cfg).unwrap();
    let staged_before = std::fs::read(staging(&o).join("curve.csv")).unwrap();

    // a changed value: refused, naming the key; the staged rows are kept byte for byte
    std::fs::write(&cfg, original.replace("albedo = 0.12", "albedo = 0.13")).unwrap();
    let r = out(&["run", s(&cfg), "--out", s(&o), "--resume", "-q"]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("`surface.albedo`"), "{}", stderr(&r));
    assert!(stderr(&r).contains("kept"), "{}", stderr(&r));
    assert_eq!(
        std::fs::read(staging(&o).join("curve.csv")).unwrap(),
        staged_before
    );

    // an unreadable resume.json: refused, says why, keeps the frames
    let rj = staging(&o).join("resume.json");
    let saved = std::fs::read(&rj).unwrap();
    std::fs::write(&rj, b"{ not json").unwrap();
    let r = out(&["run", s(&cfg), "--out", s(&o), "--resume", "-q"]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("unreadable"), "{}", stderr(&r));
    assert!(staging(&o).join("curve.csv").is_file());
    std::fs::write(&rj, saved).unwrap();

    // a comment added: the run continues to the uninterrupted result
    std::fs::write(
        &cfg,
        format!("# a comment added later\n{original}\n# and another\n"),
    )
    .unwrap();
    let r = out(&["run", s(&cfg), "--out", s(&o), "--resume", "-q"]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    std::fs::write(&cfg, &original).unwrap();
    assert!(std::fs::read(o.join("curve.csv")).unwrap() == clean_curve(dir.path(), &cfg));
}

// ---------------------------------------------------------------------------------------
// --force: the previous result stays until the new one is complete; user files are kept
// ---------------------------------------------------------------------------------------

/// Main: the printed `--resume` after an interrupted `--force` recomputed everything and
/// failed with "new results are left in .o.partial", which it had deleted.
#[test]
fn the_printed_resume_command_completes_an_interrupted_force_run() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = long(dir.path(), 60_000);
    let o = dir.path().join("o");
    let lecture = config("lecture");
    assert_eq!(
        out(&["run", s(&lecture), "--out", s(&o), "-q"])
            .status
            .code(),
        Some(0)
    );
    let before = tree(&o);
    let r = interrupted_run(&cfg, &o, &["--force"]);
    assert!(tree(&o) == before, "the previous results are untouched");
    let err = stderr(&r);
    let cmd = err
        .split('`')
        .nth(1)
        .unwrap_or_else(|| panic!("no command in {err}"));
    assert!(
        cmd.starts_with("lunacam run ") && cmd.contains("--resume"),
        "{cmd}"
    );
    let args: Vec<&str> = cmd.split_whitespace().skip(1).collect();
    let r = out(&args);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    assert!(std::fs::read(o.join("curve.csv")).unwrap() == clean_curve(dir.path(), &cfg));
}

/// Main: `--force` deleted the user's file inside frames/ (the folder was replaced whole),
/// and a new run without frames left the earlier run's frames beside its curve.
#[test]
fn force_keeps_user_files_everywhere_and_removes_the_earlier_runs_stale_frames() {
    let dir = tempfile::tempdir().unwrap();
    let with_frames = ConfigBuilder::from_shipped("sunlit-frames")
        .set("frames.count", "100")
        .set("outputs.every", "50")
        .set("camera.resolution", "[21, 21]")
        .write(dir.path(), "frames.toml");
    let o = dir.path().join("o");
    assert_eq!(
        out(&["run", s(&with_frames), "--out", s(&o), "-q"])
            .status
            .code(),
        Some(0)
    );
    std::fs::write(o.join("frames/my-notes.txt"), "mine").unwrap();
    std::fs::write(o.join("mine.txt"), "mine").unwrap();
    // again with frames: the user's file inside frames/ is kept
    let r = out(&["run", s(&with_frames), "--out", s(&o), "-q", "--force"]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    assert_eq!(
        std::fs::read_to_string(o.join("frames/my-notes.txt")).unwrap(),
        "mine"
    );
    assert!(o.join("frames/frame_000050.exr").is_file());
    // a run without frames: the stale frames go, the user's files stay
    let lecture = config("lecture");
    let r = out(&["run", s(&lecture), "--out", s(&o), "-q", "--force"]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    assert_eq!(
        std::fs::read_to_string(o.join("frames/my-notes.txt")).unwrap(),
        "mine"
    );
    assert_eq!(std::fs::read_to_string(o.join("mine.txt")).unwrap(), "mine");
    let left: Vec<_> = std::fs::read_dir(o.join("frames"))
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, vec!["my-notes.txt"], "stale frames removed");
}

/// Main: a blocking path half-moved the folder ("File exists (os error 17)", no path):
/// some new files were in place, others not.
#[test]
fn a_commit_that_cannot_complete_changes_nothing_and_names_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let o = dir.path().join("o");
    let lecture = config("lecture");
    assert_eq!(
        out(&["run", s(&lecture), "--out", s(&o), "-q"])
            .status
            .code(),
        Some(0)
    );
    std::fs::remove_file(o.join("curve.svg")).unwrap();
    std::fs::create_dir(o.join("curve.svg")).unwrap();
    std::fs::write(o.join("curve.svg/user.txt"), "mine").unwrap();
    let before = tree(&o);
    let half = config("half-moon");
    let r = out(&["run", s(&half), "--out", s(&o), "-q", "--force"]);
    assert_eq!(r.status.code(), Some(3), "{}", stderr(&r));
    assert!(stderr(&r).contains("curve.svg"), "{}", stderr(&r));
    assert!(tree(&o) == before, "nothing moved: {:?}", tree(&o).keys());
    // the complete new results are kept: moving the blocker away and resuming commits them
    std::fs::remove_dir_all(o.join("curve.svg")).unwrap();
    let r = out(&["run", s(&half), "--out", s(&o), "-q", "--resume"]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    assert!(o.join("curve.svg").is_file());
}

// ---------------------------------------------------------------------------------------
// Lock and staging names
// ---------------------------------------------------------------------------------------

/// Main: the second run was told "an interrupted run left partial results, continue with
/// --resume"; doing so corrupted the first run's curve.
#[test]
fn a_second_run_is_refused_at_once_naming_the_first_and_a_killed_holder_never_blocks() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = long(dir.path(), 300_000);
    let o = dir.path().join("o");
    let first = bin()
        .args(["run", s(&cfg), "--out", s(&o), "-q"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(400));
    for extra in [&[][..], &["--resume"][..], &["--force"][..]] {
        let mut args = vec!["run", s(&cfg), "--out", s(&o), "-q"];
        args.extend_from_slice(extra);
        let t = Instant::now();
        let r = out(&args);
        assert_eq!(r.status.code(), Some(2), "{extra:?}: {}", stderr(&r));
        assert!(t.elapsed() < Duration::from_secs(2), "refused at once");
        assert!(
            stderr(&r).contains(&format!("pid {}", first.id())),
            "{}",
            stderr(&r)
        );
    }
    signal(&first, "-KILL");
    wait_limit(first, Duration::from_secs(10));
    // the kernel dropped the lock with its holder: the killed run resumes at once
    let r = interrupted_run(&cfg, &o, &["--resume"]);
    assert!(!stderr(&r).contains("pid"), "{}", stderr(&r));
}

/// Main: `name = ".lecture.partial"` was the staging folder of `lecture`: `--force` on
/// lecture deleted it with the user's files in it.
#[test]
fn folders_that_look_like_staging_folders_are_never_touched() {
    let dir = tempfile::tempdir().unwrap();
    let lecture = config("lecture");
    let odd = ConfigBuilder::from_shipped("lecture")
        .set("name", "\".lecture.partial\"")
        .write(dir.path(), "odd.toml");
    let run_here = |args: &[&str]| {
        run_with_limit(
            bin().current_dir(dir.path()).args(args),
            Duration::from_secs(60),
        )
    };
    assert_eq!(run_here(&["run", s(&odd), "-q"]).status.code(), Some(0));
    let theirs = dir.path().join("outputs/.lecture.partial");
    std::fs::write(theirs.join("notes.txt"), "mine").unwrap();
    assert_eq!(run_here(&["run", s(&lecture), "-q"]).status.code(), Some(0));
    assert_eq!(
        run_here(&["run", s(&lecture), "-q", "--force"])
            .status
            .code(),
        Some(0)
    );
    assert_eq!(
        std::fs::read_to_string(theirs.join("notes.txt")).unwrap(),
        "mine"
    );
    assert!(theirs.join("curve.csv").is_file());
    // a `.lunacam` folder the user made is refused, never used or emptied
    let o = dir.path().join("mine");
    std::fs::create_dir_all(o.join(".lunacam/staging-run")).unwrap();
    std::fs::write(o.join(".lunacam/staging-run/resume.json"), "mine").unwrap();
    for extra in [&["--force"][..], &["--resume"][..]] {
        let mut args = vec!["run", s(&lecture), "--out", s(&o), "-q"];
        args.extend_from_slice(extra);
        let r = run_here(&args);
        assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
        assert!(stderr(&r).contains("not made by lunacam"), "{}", stderr(&r));
    }
    assert_eq!(
        std::fs::read_to_string(o.join(".lunacam/staging-run/resume.json")).unwrap(),
        "mine"
    );
}

// ---------------------------------------------------------------------------------------
// The output location, checked before any work
// ---------------------------------------------------------------------------------------

/// Main: a dangling symlink failed with exit 3 after the whole computation; a 250-character
/// name failed ("File name too long", its staging name was longer); a mount point failed
/// with a cross-device rename after the work.
#[test]
fn the_output_location_is_checked_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = long(dir.path(), 300_000); // ~30 s of work: a refusal must come at once
    let link = dir.path().join("link");
    std::os::unix::fs::symlink(dir.path().join("nowhere"), &link).unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    for (target, says) in [
        (link.clone(), "symbolic link"),
        (file.join("sub"), "cannot create"),
        (PathBuf::from("/proc/lunacam-out"), "cannot create"),
    ] {
        let t = Instant::now();
        let r = out(&["run", s(&cfg), "--out", s(&target), "-q"]);
        assert_eq!(
            r.status.code(),
            Some(2),
            "{}: {}",
            target.display(),
            stderr(&r)
        );
        assert!(stderr(&r).contains(says), "{}", stderr(&r));
        assert!(t.elapsed() < Duration::from_secs(3), "before any work");
    }
    // a valid 250-character folder name works
    let name = "n".repeat(250);
    let r = out(&[
        "run",
        s(&config("lecture")),
        "--out",
        s(&dir.path().join(&name)),
        "-q",
    ]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    // a mount point as the output folder (skipped where mount is not allowed)
    let mnt = dir.path().join("mnt");
    std::fs::create_dir(&mnt).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=8m", "tmpfs", s(&mnt)])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|st| st.success());
    if mounted {
        let r = out(&["run", s(&config("lecture")), "--out", s(&mnt), "-q"]);
        Command::new("umount").arg(&mnt).status().unwrap();
        assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    } else {
        eprintln!("note: cannot mount a tmpfs here; the mount-point case is skipped");
    }
}

// ---------------------------------------------------------------------------------------
// Signals: every command stops within 1 s, exit 3, no figure, no option it lacks
// ---------------------------------------------------------------------------------------

/// Main: at tolerance 1e-15 a frame costs seconds and the signal was honoured only between
/// 2048-frame chunks (ignored for a minute). That tolerance is now refused before work (its
/// floor is 1e-13, issue 11 part B); 2^32 random rays a frame cost minutes instead.
#[test]
fn a_signal_stops_a_run_within_a_second_whatever_a_frame_costs() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = ConfigBuilder::from_shipped("half-moon")
        .remove("integrator.tolerance")
        .set("integrator.method", "\"random\"")
        .set("integrator.samples", "4294967296")
        .set("frames.count", "50")
        .write(dir.path(), "slow.toml");
    let o = dir.path().join("o");
    for (cmd, code) in [("run", 3), ("check", 3)] {
        let mut args = vec![cmd, s(&cfg), "-q"];
        if cmd == "run" {
            args.extend(["--out", s(&o)]);
        }
        let (r, waited) = interrupt(&args, Duration::from_millis(500), "-INT");
        assert_eq!(r.status.code(), Some(code), "{cmd}: {}", stderr(&r));
        assert!(waited < 1.0, "{cmd} stopped {waited:.2} s after the signal");
    }
    assert!(!o.join("curve.png").exists(), "no figure written");
}

/// Main: `demo` interrupted exited 0 with a truncated figure; `stress`, `convergence` and
/// `compare` died on SIGINT leaving a staging folder, and their rerun was told to "continue
/// with --resume", an option they lack; an interrupted `check` exited 1.
#[test]
fn every_command_stops_on_a_signal_with_exit_3_no_figure_and_no_resume_advice() {
    let dir = tempfile::tempdir().unwrap();
    let sunlit = ConfigBuilder::from_shipped("half-moon")
        .set("frames.count", "300000")
        .write(dir.path(), "sunlit.toml");
    let o = dir.path().join("o");
    let cases: Vec<Vec<&str>> = vec![
        vec!["demo", s(&sunlit), "--out", s(&o)],
        vec!["stress", "--out", s(&o)],
        vec![
            "convergence",
            s(&sunlit),
            "--out",
            s(&o),
            "--min-time",
            "60",
        ],
        vec![
            "compare",
            s(&sunlit),
            "--models",
            "lambertian,lommel-seeliger",
            "--out",
            s(&o),
        ],
        vec!["check", s(&sunlit), "-q"],
    ];
    for args in &cases {
        for sig in ["-INT", "-TERM"] {
            let (r, waited) = interrupt(args, Duration::from_millis(400), sig);
            let err = stderr(&r);
            assert_eq!(r.status.code(), Some(3), "{args:?} {sig}: {err}");
            assert!(waited < 1.0, "{args:?} stopped {waited:.2} s after {sig}");
            assert!(!err.contains("--resume"), "{args:?}: {err}");
            assert!(!err.contains("panicked"), "{args:?}: {err}");
            // nothing written: no results folder, or nothing in it
            assert!(
                !o.exists() || tree(&o).is_empty(),
                "{args:?}: {:?}",
                tree(&o).keys()
            );
        }
    }
    // a command killed outright leaves its staging folder; the rerun is not refused for it
    let (_r, _) = interrupt(&cases[1], Duration::from_millis(300), "-KILL");
    let (r, _) = interrupt(&cases[1], Duration::from_millis(400), "-INT");
    assert_eq!(r.status.code(), Some(3), "{}", stderr(&r));
    assert!(!stderr(&r).contains("--resume"), "{}", stderr(&r));
}

// ---------------------------------------------------------------------------------------
// Hostile files and streams
// ---------------------------------------------------------------------------------------

/// Main: a FIFO as config hung forever; /dev/zero was read without the 1 MiB cap (the cap
/// trusted the reported size, 0) until out of memory.
#[test]
fn config_files_that_are_not_regular_files_are_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo.toml");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    for (path, says) in [
        (fifo.clone(), "named pipe"),
        (PathBuf::from("/dev/zero"), "device"),
        (dir.path().to_path_buf(), "directory"),
    ] {
        for cmd in ["run", "check"] {
            let r = run_with_limit(bin().args([cmd, s(&path)]), Duration::from_secs(5));
            assert_eq!(
                r.status.code(),
                Some(2),
                "{}: {}",
                path.display(),
                stderr(&r)
            );
            assert!(stderr(&r).contains(says), "{}", stderr(&r));
        }
    }
    // a regular file that reports 0 bytes and holds 5 MB: the cap counts the bytes read
    // (main trusted the reported size and parsed all of it)
    let kallsyms = Path::new("/proc/kallsyms");
    if std::fs::read(kallsyms).is_ok_and(|b| b.len() > 1 << 20) {
        let r = run_with_limit(bin().args(["check", s(kallsyms)]), Duration::from_secs(5));
        assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
        assert!(
            stderr(&r).contains("holds more than 1048576 bytes"),
            "{}",
            stderr(&r)
        );
    } else {
        eprintln!("note: no large /proc/kallsyms here; the read-cap case is skipped");
    }
}

/// Main: `> /dev/full` panicked (exit 101) after committing; `| true` (a closed pipe)
/// panicked likewise; a thread pool that could not start panicked.
#[test]
fn write_errors_on_stdout_and_a_failed_thread_pool_exit_3_without_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let exe = std::env::var_os("LUNACAM_BIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| assert_cmd::cargo::cargo_bin("lunacam"));
    let lecture = config("lecture");
    let cases = [
        format!(
            "{} run {} --out {}/a > /dev/full",
            s(&exe),
            s(&lecture),
            s(dir.path())
        ),
        format!(
            "set -o pipefail; {} run {} --out {}/b | true",
            s(&exe),
            s(&lecture),
            s(dir.path())
        ),
        format!("{} check {} > /dev/full", s(&exe), s(&lecture)),
        // 2000 threads' stacks do not fit in 100 MB of address space
        format!(
            "ulimit -v 100000; RAYON_NUM_THREADS=2000 {} check {} -q",
            s(&exe),
            s(&lecture)
        ),
    ];
    for c in &cases {
        let r = run_with_limit(
            Command::new("bash").args(["-c", c]),
            Duration::from_secs(60),
        );
        let err = stderr(&r);
        assert_eq!(r.status.code(), Some(3), "{c}: {err}");
        assert!(!err.contains("panicked"), "{c}: {err}");
        assert!(err.contains("error: "), "{c}: {err}");
    }
    // the results were committed whole before stdout failed
    assert!(dir.path().join("a/run.json").is_file());
}

/// Main: a resume that filled the disk deleted the interrupted run ("run again with --force").
/// Here: a 64 KiB tmpfs fills during the run and again during the resume; the staged rows
/// survive both; after the file system grows, the resume completes to the uninterrupted
/// bytes. Skipped where mount is not allowed.
#[test]
fn a_disk_that_fills_during_the_resume_keeps_the_frames_for_the_next_resume() {
    let dir = tempfile::tempdir().unwrap();
    let mnt = dir.path().join("tiny");
    std::fs::create_dir(&mnt).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs", s(&mnt)])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|st| st.success());
    if !mounted {
        eprintln!("note: cannot mount a tiny tmpfs here; skipped");
        return;
    }
    let cfg = ConfigBuilder::from_shipped("lecture")
        .set("frames.count", "3000")
        .write(dir.path(), "lecture.toml");
    let o = mnt.join("o");
    let first = out(&["run", s(&cfg), "--out", s(&o), "-q"]);
    let rows = |o: &Path| {
        std::fs::read_to_string(staging(o).join("curve.csv"))
            .map(|t| t.lines().count())
            .unwrap_or(0)
    };
    let staged = rows(&o);
    let again = out(&["run", s(&cfg), "--out", s(&o), "-q", "--resume"]);
    let staged_again = rows(&o);
    let grown = Command::new("mount")
        .args(["-o", "remount,size=16m", s(&mnt)])
        .status()
        .unwrap()
        .success();
    let last = out(&["run", s(&cfg), "--out", s(&o), "-q", "--resume"]);
    let result = std::fs::read(o.join("curve.csv"));
    Command::new("umount").arg(&mnt).status().unwrap();
    assert_eq!(first.status.code(), Some(3), "{}", stderr(&first));
    assert!(
        stderr(&first).contains("No space left"),
        "{}",
        stderr(&first)
    );
    assert!(staged > 1, "rows staged before the disk filled");
    assert_eq!(again.status.code(), Some(3), "{}", stderr(&again));
    assert!(stderr(&again).contains("kept"), "{}", stderr(&again));
    // (the first run's last row may be torn by the full disk: the resume trims it)
    assert!(
        staged_again + 1 >= staged,
        "the resume kept the staged rows: {staged} then {staged_again}"
    );
    assert!(grown);
    assert_eq!(last.status.code(), Some(0), "{}", stderr(&last));
    assert!(result.unwrap() == clean_curve(dir.path(), &cfg));
}
