//! Error against run time: the convergence command, and the honesty of every integrator's
//! own error estimate.

use lunacam::camera::regime::SphereView;
use lunacam::camera::{Rect, Weighting};
use lunacam::integrate::exact::coverage;
use lunacam::integrate::footprint::Footprint;
use lunacam::integrate::method::Sampler;
use lunacam::integrate::sampled::sampled_value;
use lunacam::scene::surface::Surface;
use lunacam::scene::Sun;

mod common;
use common::{expect_exit, lunacam};

fn view_at(rho_over_u: f64, u: f64) -> SphereView {
    let rho = rho_over_u * u;
    SphereView::new(1.0, (1.0 + 1.0 / (rho * rho)).sqrt())
}

#[test]
fn convergence_writes_its_csv_plot_and_table_for_every_regime_and_method() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c");
    let cfg = common::config("full-moon-lambert");
    let (stdout, _) = expect_exit(
        lunacam().args([
            "convergence",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--max-log2-samples",
            "8",
            "--min-time",
            "0",
        ]),
        0,
    );
    assert!(
        stdout.contains("time to 1e-12") && stdout.contains("frame "),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(out.join("convergence.csv")).unwrap();
    assert!(
        csv.starts_with("regime,method,budget,samples,wall_s,abs_error,rel_error,error_estimate\n")
    );
    for regime in ["plateau", "transition", "falloff"] {
        for method in [
            "adaptive",
            "grid",
            "gauss-legendre",
            "random",
            "stratified",
            "sobol",
        ] {
            let prefix = format!("{regime},{method},");
            assert!(
                csv.lines().any(|l| l.starts_with(&prefix)),
                "{prefix} missing"
            );
        }
    }
    // the adaptive quadrature at tolerance 1e-10 is within 1e-10 of the reference on every regime
    for l in csv.lines().filter(|l| l.contains(",adaptive,1e-10,")) {
        let rel: f64 = l.split(',').nth(6).unwrap().parse().unwrap();
        assert!(rel <= 1e-10, "{l}");
    }
    for f in ["convergence.png", "convergence.svg", "convergence.md"] {
        assert!(out.join(f).is_file(), "{f}");
    }
}

#[test]
fn random_standard_errors_cover_the_true_error_at_the_stated_rate() {
    // A transition frame of a uniform sphere (closed-form truth). With 64 replicas the
    // standardised error is close to normal: |error| < 3σ holds with probability ≈ 0.996 per
    // run, so ≥ 98 of 100 seeded runs is the binomial expectation (P(< 98) ≈ 1%). The seeds
    // are fixed: the test is deterministic.
    let surface = Surface::Uniform {
        radiance_w_m2_sr: 1.0,
    };
    let u = 1e-2;
    let view = view_at(1.2, u);
    let fp = Footprint {
        view,
        rect: Rect::centred(u),
        weighting: Weighting::Irradiance,
        surface: &surface,
        sun: None,
    };
    let truth = coverage(Weighting::Irradiance, u, &view);
    for kind in [Sampler::Random, Sampler::Stratified, Sampler::Sobol] {
        let mut covered = 0;
        for seed in 0..100 {
            let v = sampled_value(&fp, kind, 64 * 256, 64, seed);
            if (v.value - truth).abs() < 3.0 * v.error {
                covered += 1;
            }
        }
        assert!(covered >= 98, "{kind:?}: {covered}/100 within 3σ");
    }
}

#[test]
fn the_adaptive_estimate_bounds_the_true_error_at_every_tolerance() {
    // Sunlit Lambert at several phases and regimes: truth = the same quadrature at 1e-14,
    // itself checked against brute-force ray casting in the unit tests.
    let surface = Surface::Lambertian {
        albedo: 0.12,
        irradiance_w_m2: 1361.0,
    };
    let u = 1e-3;
    for &g in &[0.0, 45.0, 90.0, 135.0] {
        let sun = Sun {
            irradiance_w_m2: 1361.0,
            phase_angle_deg: g,
        }
        .direction();
        for &k in &[3.0, 1.3, 0.5] {
            let fp = Footprint {
                view: view_at(k, u),
                rect: Rect::centred(u),
                weighting: Weighting::Irradiance,
                surface: &surface,
                sun: Some(sun),
            };
            let truth = fp.pixel_value(1e-14).value;
            for tol in [1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12] {
                let v = fp.pixel_value(tol);
                let err = (v.value - truth).abs();
                assert!(
                    err <= v.error + 1e-14 * truth,
                    "g={g} k={k} tol={tol}: error {err:e} > estimate {:e}",
                    v.error
                );
                assert!(
                    err <= tol * truth.max(1e-300),
                    "g={g} k={k} tol={tol}: error {err:e}"
                );
            }
        }
    }
}

#[test]
fn random_sampling_never_hits_a_sphere_far_smaller_than_the_pixel_and_says_zero() {
    // d/R = 1e6, a/f = 1e-2: the disk covers ~3e-9 of the pixel. A renderer's box-filtered
    // Monte Carlo with 1e5 rays sees nothing: value 0 with zero spread (its error bar cannot
    // see what no sample hit). The closed form and the adaptive quadrature see the sphere.
    let surface = Surface::Uniform {
        radiance_w_m2_sr: 100.0,
    };
    let u = 1e-2;
    let view = SphereView::new(1.0, 1e6);
    let fp = Footprint {
        view,
        rect: Rect::centred(u),
        weighting: Weighting::Irradiance,
        surface: &surface,
        sun: None,
    };
    let mc = sampled_value(&fp, Sampler::Random, 1 << 17, 16, 7);
    assert_eq!(mc.value, 0.0);
    assert_eq!(mc.error, 0.0);
    let exact = 100.0 * coverage(Weighting::Irradiance, u, &view);
    let q = fp.pixel_value(1e-10);
    assert!(
        exact > 0.0 && (q.value / exact - 1.0).abs() < 1e-10,
        "{} vs {exact}",
        q.value
    );
}
