//! The same config gives byte-identical outputs across runs and across thread counts, and
//! run.json records what is needed to reproduce a result.

use std::path::{Path, PathBuf};

mod common;
use common::{read_json, run_command, ConfigBuilder};

fn run_with_threads(cfg: &Path, threads: &str, out: &Path) -> Vec<u8> {
    run_command(cfg, out)
        .env("RAYON_NUM_THREADS", threads)
        .assert()
        // the Sobol variant's far-falloff frames miss the tiny sphere (value 0) and fail their
        // checks honestly (exit 1): the verdict is not what this test is about
        .code(predicates::ord::le(1));
    std::fs::read(out.join("curve.csv")).unwrap()
}

/// The half Moon with 50 frames, integrated by Sobol sampling with a fixed seed.
fn sobol_half_moon(dir: &Path) -> PathBuf {
    ConfigBuilder::from_shipped("half-moon")
        .remove("integrator.tolerance")
        .set("integrator.method", "\"sobol\"")
        .set("integrator.samples", "4096")
        .set("integrator.replicas", "8")
        .set("integrator.seed", "11")
        .set("frames.count", "50")
        .write(dir, "sobol.toml")
}

#[test]
fn curves_are_byte_identical_across_runs_and_thread_counts() {
    let dir = tempfile::tempdir().unwrap();
    for cfg in [common::config("half-moon"), sobol_half_moon(dir.path())] {
        let a = run_with_threads(&cfg, "1", &dir.path().join("a"));
        let b = run_with_threads(&cfg, "2", &dir.path().join("b"));
        let c = run_with_threads(&cfg, "2", &dir.path().join("c"));
        assert!(
            a == b && b == c,
            "{}: curve.csv differs across thread counts or runs",
            cfg.display()
        );
        for d in ["a", "b", "c"] {
            std::fs::remove_dir_all(dir.path().join(d)).unwrap();
        }
    }
}

#[test]
fn run_json_records_config_version_seed_and_revision() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = sobol_half_moon(dir.path());
    let out = dir.path().join("o");
    run_with_threads(&cfg, "2", &out);
    let json = read_json(&out.join("run.json"));
    assert_eq!(json["lunacam_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(json["plan"]["integrator"]["seed"], 11);
    assert_eq!(json["plan"]["integrator"]["method"], "sobol");
    assert!(json["config_toml"].as_str().unwrap().contains("seed = 11"));
    assert!(json.get("git_revision").is_some());
}
