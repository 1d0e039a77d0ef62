//! Photometry, the new surface models and `compare` through the binary: the full Moon from the
//! Earth against the real world, what each model gives there, and the configuration contract.

mod common;
use common::{cell, expect_exit, lunacam, read_csv, read_json, ConfigBuilder};

const R: f64 = 1737.4e3;
const D_EARTH: f64 = 3.844e8;
const E_SUN: f64 = 1361.0;
/// Krisciunas & Schaefer (1991, PASP 103, 1033, eq. 20), the Moon's illuminance above the
/// atmosphere at mean distance: I = 10^(−0.4(3.84 + 0.026|α| + 4e-9 α⁴)) foot-candles, at
/// α = 0 (their fit to observations; it leaves out the narrow opposition surge).
fn krisciunas_schaefer_lux(alpha_deg: f64) -> f64 {
    let a = alpha_deg.abs();
    10f64.powf(-0.4 * (3.84 + 0.026 * a + 4e-9 * a.powi(4))) * 10.763_910_4
}

#[test]
fn the_full_moon_from_the_earth_gives_a_third_of_a_lux_above_the_atmosphere() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    common::run(&common::config("full-moon-from-earth"), &out, &[]);
    let (h, rows) = read_csv(&out.join("curve.csv"));
    let last = rows.last().unwrap();
    assert_eq!(cell(&h, last, "distance_m"), D_EARTH);
    let json = read_json(&out.join("run.json"));
    let k = json["photometry"]["luminous_efficacy_lm_w"]
        .as_f64()
        .unwrap();
    assert!((k - 97.591).abs() < 5e-4, "K = {k}");

    let lux = cell(&h, last, "body_illuminance_lux");
    let irr = cell(&h, last, "body_irradiance_w_m2");
    assert!((lux / (k * irr) - 1.0).abs() < 1e-15);
    // Geometric albedo p = 0.12 by definition: far-field flux p·E·(R/d)², plus the O(R/d)
    // correction of a camera at finite distance, (2/3)·R/d for lunar-Lambert at phase 0
    // (3.0e-3 here; what is left is O((R/d)²)).
    let far = 0.12 * E_SUN * k * (R / D_EARTH).powi(2);
    assert!(
        (lux / (far * (1.0 + 2.0 / 3.0 * R / D_EARTH)) - 1.0).abs() < 2e-4,
        "{lux} vs {far}"
    );
    // The real world: a fraction of a lux, 0.327 lx here; Krisciunas & Schaefer's fit gives
    // 0.313 lx at α = 0. (Quoted ranges such as 0.1–0.3 lx are for the ground, after the
    // atmosphere; p = 0.12 includes the opposition surge at α → 0.)
    assert!((0.1..0.35).contains(&lux), "{lux} lx");
    let ks = krisciunas_schaefer_lux(0.0);
    assert!((lux / ks - 1.0).abs() < 0.1, "{lux} lx vs K&S {ks} lx");
    // From here the Moon still covers the pixel: the disk's luminance, p·K·E/π.
    let lum = cell(&h, last, "luminance_cd_m2");
    assert!((lum / (k * cell(&h, last, "radiance_w_m2_sr")) - 1.0).abs() < 1e-15);
    let disk = 0.12 * k * E_SUN / std::f64::consts::PI;
    assert!((lum / disk - 1.0).abs() < 1e-6, "{lum} vs {disk} cd/m²");
    eprintln!("full Moon from 384,400 km: {lux:.4} lx (K&S 1991: {ks:.4} lx), disk {lum:.1} cd/m²");
}

#[test]
fn compare_gives_every_model_the_same_full_moon_at_equal_geometric_albedo() {
    let dir = tempfile::tempdir().unwrap();
    let run = |albedo: &str| -> (Vec<String>, Vec<String>) {
        let out = dir.path().join(albedo);
        expect_exit(
            lunacam()
                .args([
                    "compare",
                    common::config("full-moon-from-earth").to_str().unwrap(),
                ])
                .args(["--models", "lambertian,lommel-seeliger,lunar-lambert"])
                .args([
                    "--albedo",
                    albedo,
                    "--out",
                    out.to_str().unwrap(),
                    "--quiet",
                ]),
            0,
        );
        for f in ["compare.csv", "compare.png", "compare.svg", "compare.json"] {
            assert!(out.join(f).is_file(), "{f}");
        }
        let (h, rows) = read_csv(&out.join("compare.csv"));
        (h, rows.last().unwrap().clone())
    };
    // Same geometric albedo: the same flux at phase 0 by definition, up to the O(R/d) terms
    // (0.75·R/d for Lambert, (2/3)·R/d for the others: 4e-4 apart).
    let (h, last) = run("geometric");
    let lux: Vec<f64> = ["lambertian", "lommel-seeliger", "lunar-lambert"]
        .iter()
        .map(|m| cell(&h, &last, &format!("{m}_body_illuminance_lux")))
        .collect();
    for l in &lux {
        assert!((l / lux[2] - 1.0).abs() < 1e-3, "{lux:?}");
    }
    eprintln!("same geometric albedo 0.12: {lux:?} lx");
    // Same albedo parameter A = 0.12: p = 2A/3, A/8, A.
    let (h, last) = run("parameter");
    let lux: Vec<f64> = ["lambertian", "lommel-seeliger", "lunar-lambert"]
        .iter()
        .map(|m| cell(&h, &last, &format!("{m}_body_illuminance_lux")))
        .collect();
    assert!(
        (lux[0] / lux[2] / (2.0 / 3.0) - 1.0).abs() < 1e-3,
        "{lux:?}"
    );
    assert!((lux[1] / lux[2] * 8.0 - 1.0).abs() < 1e-3, "{lux:?}");
    eprintln!("same albedo parameter 0.12: {lux:?} lx");
}

#[test]
fn compare_refuses_what_it_cannot_compare_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let cmp = |cfg: &str, models: &str| {
        let cfg = common::config(cfg);
        expect_exit(
            lunacam()
                .args(["compare", cfg.to_str().unwrap(), "--models", models])
                .args(["--out", out.to_str().unwrap()]),
            2,
        )
        .1
    };
    let err = cmp("lecture", "lambertian");
    assert!(
        err.contains("compare needs a sunlit configuration"),
        "{err}"
    );
    let err = cmp("half-moon", "lambertian,phong");
    assert!(
        err.contains("phong") && err.contains("lommel-seeliger"),
        "{err}"
    );
    assert!(!out.exists(), "nothing written on bad input");
    // an existing comparison is not overwritten without --force
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("compare.csv"), "x").unwrap();
    let err = cmp("half-moon", "lambertian");
    assert!(err.contains("--force"), "{err}");
}

/// `lunacam check` of `config`, written to a temporary folder, expecting bad input (exit 2);
/// returns stderr.
fn refused(config: &ConfigBuilder) -> String {
    let dir = tempfile::tempdir().unwrap();
    let p = config.write(dir.path(), "bad.toml");
    expect_exit(lunacam().args(["check", p.to_str().unwrap(), "--quiet"]), 2).1
}

#[test]
fn the_configuration_says_what_each_surface_model_and_photometry_accept() {
    type Edit = fn(ConfigBuilder) -> ConfigBuilder;
    let cases: [(&str, &str, Edit, &str); 11] = [
        // every allowed model is listed
        (
            "half-moon",
            "model hapke",
            |b| b.set("surface.model", "\"hapke\""),
            concat!(
                "allowed: \"uniform\" (self-luminous), ",
                "\"lambertian\", \"lommel-seeliger\", \"lunar-lambert\" (sunlit)"
            ),
        ),
        (
            "half-moon",
            "albedo and geometric_albedo",
            |b| {
                b.set("surface.model", "\"lommel-seeliger\"")
                    .set("surface.geometric_albedo", "0.12")
            },
            "key `surface.geometric_albedo`: give either `albedo`",
        ),
        (
            "half-moon",
            "Lommel-Seeliger geometric_albedo 0.2",
            |b| {
                b.set("surface.model", "\"lommel-seeliger\"")
                    .remove("surface.albedo")
                    .set("surface.geometric_albedo", "0.2")
            },
            "reaches at most 0.125",
        ),
        (
            "half-moon",
            "radiance for lunar-lambert",
            |b| {
                b.set("surface.model", "\"lunar-lambert\"")
                    .set("surface.radiance_w_m2_sr", "3.0")
                    .set("surface.albedo", "0.1")
            },
            "`radiance_w_m2_sr` is not used by surface model `lunar-lambert`",
        ),
        (
            "lecture",
            "geometric_albedo for uniform",
            |b| b.set("surface.geometric_albedo", "0.1"),
            "`geometric_albedo` is not used by surface model `uniform`",
        ),
        // photometry
        (
            "lecture",
            "photometry for uniform",
            |b| b.set("photometry.enabled", "true"),
            "key `photometry`: surface model `uniform` is self-luminous",
        ),
        (
            "half-moon",
            "spectrum when disabled",
            |b| {
                b.set("photometry.enabled", "false")
                    .set("photometry.spectrum", "\"astm-e490\"")
            },
            "`spectrum` is not used by `[photometry]` with enabled = false",
        ),
        (
            "half-moon",
            "efficacy for lambertian",
            |b| {
                b.set("photometry.enabled", "true")
                    .set("photometry.luminous_efficacy_lm_w", "90.0")
            },
            "`luminous_efficacy_lm_w` is not used by surface model `lambertian`",
        ),
        (
            "half-moon",
            "spectrum d65",
            |b| {
                b.set("photometry.enabled", "true")
                    .set("photometry.spectrum", "\"d65\"")
            },
            "allowed: \"astm-e490\"",
        ),
        (
            "lecture",
            "efficacy 700",
            |b| {
                b.set("photometry.enabled", "true")
                    .set("photometry.luminous_efficacy_lm_w", "700.0")
            },
            "at most 683 lm/W",
        ),
        (
            "half-moon",
            "unknown photometry key",
            |b| {
                b.set("photometry.enabled", "true")
                    .set("photometry.efficacy", "90.0")
            },
            "unknown field `efficacy`",
        ),
    ];
    for (base, what, edit, want) in cases {
        let err = refused(&edit(ConfigBuilder::from_shipped(base)));
        assert!(err.contains(want), "{base}, {what}: {err}");
    }
}

#[test]
fn photometry_columns_appear_only_when_enabled_and_a_uniform_emitter_names_its_spectrum() {
    let dir = tempfile::tempdir().unwrap();
    let lecture = ConfigBuilder::from_shipped("lecture");
    let run = |config: &ConfigBuilder, name: &str| {
        let p = config.write(dir.path(), &format!("{name}.toml"));
        let out = dir.path().join(name);
        common::run(&p, &out, &[]);
        read_csv(&out.join("curve.csv"))
    };
    // without [photometry]: the radiometric columns only, body irradiance = L₀·π·sin²α
    let (h, rows) = run(&lecture, "plain");
    assert_eq!(h.last().map(String::as_str), Some("body_irradiance_w_m2"));
    assert!(!h.iter().any(|c| c.contains("lux") || c.contains("cd_m2")));
    for r in &rows {
        let sa = R / cell(&h, r, "distance_m");
        let want = 100.0 * std::f64::consts::PI * sa * sa;
        assert!((cell(&h, r, "body_irradiance_w_m2") / want - 1.0).abs() < 1e-15);
    }
    // a sunlight-coloured emitter: K of the E-490 table; the 5772 K fallback: ≈ 92 lm/W
    for (spectrum, k_lo, k_hi) in [("astm-e490", 97.58, 97.60), ("blackbody-5772k", 92.0, 92.1)] {
        let config = lecture
            .clone()
            .set("photometry.enabled", "true")
            .set("photometry.spectrum", &format!("\"{spectrum}\""));
        let (h, rows) = run(&config, spectrum);
        for r in &rows {
            let k = cell(&h, r, "luminance_cd_m2") / cell(&h, r, "radiance_w_m2_sr");
            assert!(k > k_lo && k < k_hi, "{spectrum}: {k}");
            let kb = cell(&h, r, "body_illuminance_lux") / cell(&h, r, "body_irradiance_w_m2");
            assert!((kb / k - 1.0).abs() < 1e-15);
        }
    }
}
