//! Behaviour is pinned: every config's outputs (curve.csv, run.json without run-dependent
//! fields, EXR and PNG frames, compare.csv and compare.json for the sunlit configs, and the
//! stress table) hash to the manifest in `tests/golden/manifest.txt`.
//!
//! This test was recorded before the re-housing (issue 10) and proves the move changed no
//! output byte. A change that alters outputs on purpose re-records it with
//! `LUNACAM_BLESS=1 cargo test --release --test golden` and says why in its commit.

use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

mod common;
use common::{expect_exit, lunacam, root, shipped_configs};

/// Whether a run.json / compare.json key depends on the machine, the clock or the checkout.
fn volatile(key: &str) -> bool {
    key.contains("wall") || key.contains("per_second") || key == "git_revision"
}

fn strip_volatile(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            m.retain(|k, _| !volatile(k));
            for (_, x) in m.iter_mut() {
                strip_volatile(x);
            }
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(strip_volatile),
        _ => {}
    }
}

fn digest(path: &Path) -> String {
    let bytes = std::fs::read(path).unwrap();
    let bytes = if path.extension().is_some_and(|e| e == "json") {
        let mut v: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
        strip_volatile(&mut v);
        serde_json::to_vec_pretty(&v).unwrap()
    } else {
        bytes
    };
    format!("{:x}", Sha256::digest(&bytes))
}

fn collect(
    dir: &Path,
    prefix: &str,
    keep: &dyn Fn(&str) -> bool,
    out: &mut BTreeMap<String, String>,
) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        if p.is_dir() {
            collect(&p, &format!("{prefix}{name}/"), keep, out);
        } else if keep(&name) {
            out.insert(format!("{prefix}{name}"), digest(&p));
        }
    }
}

/// `lunacam ARGS` from the crate's root; panics unless it exits 0.
fn lunacam_ok(args: &[&str]) {
    expect_exit(lunacam().current_dir(root()).args(args), 0);
}

fn manifest() -> String {
    let tmp = tempfile::tempdir().unwrap();
    let mut hashes = BTreeMap::new();
    let configs = shipped_configs();
    let run_files = |n: &str| {
        n == "curve.csv"
            || n == "run.json"
            || n.ends_with(".exr")
            || n.ends_with(".png") && n.starts_with("frame_")
    };
    for cfg in &configs {
        let name = cfg.file_stem().unwrap().to_string_lossy().to_string();
        let rel = format!("configs/{name}.toml");
        let out = tmp.path().join(&name);
        // relative config path (run.json records it), run from the crate's root
        lunacam_ok(&["run", &rel, "--out", out.to_str().unwrap(), "--quiet"]);
        collect(&out, &format!("{name}/"), &run_files, &mut hashes);
        let text = std::fs::read_to_string(cfg).unwrap();
        if !text.contains("\"uniform\"") {
            let cmp = tmp.path().join(format!("{name}-compare"));
            lunacam_ok(&[
                "compare",
                &rel,
                "--models",
                "lambertian,lommel-seeliger,lunar-lambert",
                "--out",
                cmp.to_str().unwrap(),
                "--quiet",
            ]);
            collect(
                &cmp,
                &format!("{name}-compare/"),
                &|n: &str| n == "compare.csv" || n == "compare.json",
                &mut hashes,
            );
        }
    }
    let stress = tmp.path().join("stress");
    lunacam_ok(&["stress", "--out", stress.to_str().unwrap()]);
    collect(
        &stress,
        "stress/",
        &|n: &str| n == "stress.csv",
        &mut hashes,
    );
    hashes
        .into_iter()
        .map(|(k, v)| format!("{v}  {k}\n"))
        .collect()
}

#[test]
fn every_config_reproduces_its_recorded_outputs_byte_for_byte() {
    let path = root().join("tests/golden/manifest.txt");
    let now = manifest();
    if std::env::var_os("LUNACAM_BLESS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &now).unwrap();
        return;
    }
    let recorded = std::fs::read_to_string(&path).expect("tests/golden/manifest.txt");
    let differ: Vec<&str> = now
        .lines()
        .filter(|l| !recorded.lines().any(|r| r == *l))
        .collect();
    let gone: Vec<&str> = recorded
        .lines()
        .filter(|l| !now.lines().any(|r| r == *l))
        .collect();
    assert!(
        differ.is_empty() && gone.is_empty(),
        "outputs changed:\n  now:\n    {}\n  recorded:\n    {}",
        differ.join("\n    "),
        gone.join("\n    ")
    );
}
