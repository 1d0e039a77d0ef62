//! Every configuration in configs/ runs: `run` writes complete outputs and `check` passes.

mod common;
use common::{expect_exit, lunacam, read_json, shipped_configs};

fn configs() -> Vec<std::path::PathBuf> {
    let v = shipped_configs();
    assert!(
        v.len() >= 3,
        "configs/ holds the lecture and the sunlit examples"
    );
    v
}

#[test]
fn every_config_runs_passes_its_checks_and_writes_complete_outputs() {
    for cfg in configs() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        expect_exit(
            lunacam().args(["run", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()]),
            0,
        );
        for f in ["curve.csv", "curve.png", "curve.svg", "run.json"] {
            let p = out.join(f);
            assert!(
                p.is_file() && std::fs::metadata(&p).unwrap().len() > 0,
                "{}: {f} missing",
                cfg.display()
            );
        }
        // no staging folder left behind
        let leftovers: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(leftovers.len(), 1, "{}: {leftovers:?}", cfg.display());
        // the CSV has the contracted columns and one row per frame
        let csv = std::fs::read_to_string(out.join("curve.csv")).unwrap();
        let header = csv.lines().next().unwrap();
        for col in [
            "frame",
            "time_s",
            "distance_m",
            "angular_radius_rad",
            "regime",
            "radiance_w_m2_sr",
            "error_estimate_w_m2_sr",
        ] {
            assert!(
                header.split(',').any(|c| c == col),
                "{}: column {col} missing",
                cfg.display()
            );
        }
        let json = read_json(&out.join("run.json"));
        let frames = json["frames"].as_u64().unwrap();
        assert_eq!(csv.lines().count() as u64, frames + 1);
        assert_eq!(json["all_checks_passed"], true);
        assert!(json["checks"].as_array().unwrap().len() >= 3);
        // check: exit 0, writes nothing
        let before: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        expect_exit(
            lunacam().args(["check", cfg.to_str().unwrap(), "--quiet"]),
            0,
        );
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), before.len());
    }
}
