//! The corpus of malformed and hostile configurations in tests/bad_configs/: each must be
//! refused with exit code 2 and exactly the message snapshotted beside it (NAME.expected),
//! naming file, line and key and saying what is allowed, before any work.
//!
//! Regenerate the snapshots after a deliberate change of wording with
//! `UPDATE_SNAPSHOTS=1 cargo test --release --test bad_configs` and review the diff.
//! `LUNACAM_RELIABILITY_REPORT=docs/bad-configs.md` also writes the table in docs.

use std::path::PathBuf;

mod common;
use common::{lunacam, root};

fn corpus() -> Vec<PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(root().join("tests/bad_configs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

/// stderr of `lunacam check FILE` run from the crate root, with the exit code.
fn refuse(rel: &str) -> (Option<i32>, String) {
    let out = lunacam()
        .current_dir(root())
        .args(["check", rel])
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn every_bad_config_is_refused_with_its_snapshotted_message() {
    let update = std::env::var_os("UPDATE_SNAPSHOTS").is_some();
    let files = corpus();
    assert!(
        files.len() >= 40,
        "the corpus holds at least 40 configs, found {}",
        files.len()
    );
    let mut report = String::from("| config | exit | message |\n|---|---|---|\n");
    let mut failures = Vec::new();
    for f in &files {
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        let rel = format!("tests/bad_configs/{name}");
        let (code, stderr) = refuse(&rel);
        report.push_str(&format!(
            "| `{name}` | {} | {} |\n",
            code.unwrap_or(-1),
            stderr.trim().replace('|', "\\|")
        ));
        if code != Some(2) {
            failures.push(format!("{name}: exit {code:?}: {stderr}"));
            continue;
        }
        assert!(
            stderr.starts_with("Error: ") && stderr.contains(&rel),
            "{name}: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{name}: {stderr}");
        let snap = f.with_extension("expected");
        if update {
            std::fs::write(&snap, &stderr).unwrap();
        } else {
            let want = std::fs::read_to_string(&snap)
                .unwrap_or_else(|_| panic!("{name}: no snapshot {}", snap.display()));
            if want != stderr {
                failures.push(format!("{name}:\n  want {want}  got  {stderr}"));
            }
        }
    }
    if let Some(p) = std::env::var_os("LUNACAM_RELIABILITY_REPORT") {
        std::fs::write(root().join(p), report).unwrap();
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_directory_a_huge_file_and_a_missing_file_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap().to_string();
    let (code, err) = refuse(&d);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("is a directory, not a configuration file"),
        "{err}"
    );
    // a 1 GB (sparse) file: refused by size before it is read
    let big = dir.path().join("huge.toml");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(1 << 30)
        .unwrap();
    let (code, err) = refuse(big.to_str().unwrap());
    assert_eq!(code, Some(2));
    assert!(err.contains("1073741824 bytes"), "{err}");
    let (code, err) = refuse("tests/bad_configs/no-such-file.toml");
    assert_eq!(code, Some(2));
    assert!(err.contains("cannot read the configuration file"), "{err}");
}

#[test]
fn an_unreadable_file_is_refused() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("secret.toml");
    std::fs::copy(common::config("lecture"), &p).unwrap();
    std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o000)).unwrap();
    if std::fs::read(&p).is_ok() {
        // running as root: permissions do not stop reads, so there is nothing to test here
        eprintln!("note: running as root, an unreadable file cannot be made; skipped");
        return;
    }
    let (code, err) = refuse(p.to_str().unwrap());
    assert_eq!(code, Some(2));
    assert!(err.contains("cannot read"), "{err}");
}
