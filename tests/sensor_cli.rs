//! The sensor through the binary (issue #13): curve.csv's sensor columns against their
//! definitions, run.json's `sensor`, refusals, and `dn` byte-identical across thread counts and
//! across an interrupted-then-resumed run.

use exr::prelude::{AnyChannels, FlatSamples, Image, Layers, ReadChannels, ReadLayers};
use std::path::Path;
use std::time::Duration;

mod common;
use common::{
    cell, column, expect_exit, interrupt_env, lunacam, read_csv, read_json, run, run_command,
    run_on_threads, ConfigBuilder,
};

const H: f64 = 6.626_070_15e-34;
const C: f64 = 299_792_458.0;

/// Photo-electrons per second per W m⁻² sr⁻¹ from the config's numbers, written out here.
fn rate(cfg: &serde_json::Value) -> f64 {
    let cam = &cfg["camera"];
    let s = &cfg["sensor"];
    let f = cam["focal_length_m"].as_f64().unwrap();
    let a = 0.5 * cam["pixel_pitch_m"].as_f64().unwrap();
    let u = a / f;
    let sq = (u * u + 1.0).sqrt();
    let g_pix = 4.0 * (u / sq) * (u / sq).atan();
    let d = f / s["f_number"].as_f64().unwrap();
    std::f64::consts::PI * d * d / 4.0
        * s["transmission"].as_f64().unwrap()
        * g_pix
        * s["quantum_efficiency"].as_f64().unwrap()
        * s["wavelength_m"].as_f64().unwrap()
        / (H * C)
}

fn toml_json(path: &Path) -> serde_json::Value {
    let v: toml::Value = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    serde_json::to_value(v).unwrap()
}

/// Every row's sensor columns against the definitions of the issue.
fn check_columns(cfg: &Path, out: &Path) {
    let c = toml_json(cfg);
    let s = &c["sensor"];
    let (h, rows) = read_csv(&out.join("curve.csv"));
    let k = rate(&c);
    let fw = s["full_well_e"].as_f64().unwrap();
    let g = s["gain_e_per_dn"].as_f64().unwrap();
    let bias = s["bias_dn"].as_f64().unwrap();
    let sr = s["read_noise_e"].as_f64().unwrap();
    let id = s["dark_current_e_s"].as_f64().unwrap();
    let full = (1u64 << s["adc_bits"].as_u64().unwrap()) as f64 - 1.0;
    let psf_or_blur = s.get("psf").is_some_and(|p| p != "none")
        || s.get("motion_blur").is_some_and(|b| b == true);
    for r in &rows {
        let t = cell(&h, r, "exposure_s");
        let l = cell(&h, r, "radiance_w_m2_sr");
        let sig = cell(&h, r, "signal_e");
        if !psf_or_blur {
            assert!(
                (sig / (k * l * t) - 1.0).abs() < 1e-12,
                "signal_e {sig} vs {}",
                k * l * t
            );
        }
        let dark = cell(&h, r, "dark_e");
        assert!((dark - id * t).abs() <= 1e-15 * dark.max(1e-300));
        let noise = (sig + dark + sr * sr + g * g / 12.0).sqrt();
        assert!((cell(&h, r, "noise_e") / noise - 1.0).abs() < 1e-15);
        assert!((cell(&h, r, "snr") / (sig / noise) - 1.0).abs() < 1e-15);
        // bias + FW/g ≥ full scale in the shipped cameras: the formula and the
        // well-clipped one coincide.
        let dn_mean = (bias + (sig + dark) / g).min(full);
        assert!((cell(&h, r, "dn_mean") - dn_mean).abs() <= 1e-12 * dn_mean);
        assert_eq!(
            cell(&h, r, "saturated"),
            if sig + dark >= fw { 1.0 } else { 0.0 }
        );
        let dn = cell(&h, r, "dn");
        assert!(dn == dn.floor() && (0.0..=full).contains(&dn));
    }
}

#[test]
fn lander_camera_columns_match_their_definitions() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["lander-camera", "lander-camera-auto"] {
        let cfg = common::config(name);
        let out = dir.path().join(name);
        run(&cfg, &out, &[]);
        check_columns(&cfg, &out);
        // the DN figure is curve.png's and curve.svg's lower panel; sensor.png (the same
        // panel alone) is the demo's
        let svg = std::fs::read_to_string(out.join("curve.svg")).unwrap();
        assert!(svg.contains("expected DN ± 1σ"), "{name}: the DN panel");
        assert!(out.join("curve.png").is_file(), "{name}: curve.png");
        assert!(
            !out.join("sensor.png").exists(),
            "{name}: run draws no sensor.png"
        );
        let j = read_json(&out.join("run.json"));
        let lim = &j["sensor"]["limits"];
        assert!(
            lim["snr1_distance_m"].as_f64().unwrap() > lim["snr10_distance_m"].as_f64().unwrap()
        );
    }
    // Fixed exposure: the plateau saturates at full scale; far out the DN sinks to the bias.
    let (h, rows) = read_csv(&dir.path().join("lander-camera/curve.csv"));
    assert_eq!(cell(&h, &rows[0], "dn"), 4095.0);
    assert_eq!(cell(&h, &rows[0], "saturated"), 1.0);
    let last = rows.last().unwrap();
    assert!(cell(&h, last, "snr") < 1.0 && (cell(&h, last, "dn") - 100.0).abs() < 30.0);
    let j = read_json(&dir.path().join("lander-camera/run.json"));
    assert_eq!(j["sensor"]["limits"]["method"], "closed-form");
    // Auto exposure: the expected electrons stay at auto_target·FW until the exposure clamps.
    let (h, rows) = read_csv(&dir.path().join("lander-camera-auto/curve.csv"));
    let t = column(&h, &rows, "exposure_s");
    let s = column(&h, &rows, "signal_e");
    let d = column(&h, &rows, "dark_e");
    let mut flat = 0;
    for i in 0..rows.len() {
        if t[i] < 2e-3 && t[i] > 1e-5 {
            // with the PSF the collected value is not L̄, but the target is met all the same
            assert!(((s[i] + d[i]) / (0.5 * 13500.0) - 1.0).abs() < 1e-12);
            flat += 1;
        }
    }
    assert!(flat > 100, "{flat} frames at the target");
    assert_eq!(
        *t.last().unwrap(),
        2e-3,
        "the far frames expose for the longest allowed"
    );
}

#[test]
fn without_a_sensor_nothing_changes() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = ConfigBuilder::from_shipped("lander-camera")
        .remove("sensor")
        .write(dir.path(), "bare.toml");
    run(&cfg, &dir.path().join("o"), &[]);
    let (h, _) = read_csv(&dir.path().join("o/curve.csv"));
    assert!(!h.iter().any(|c| c == "dn" || c == "signal_e"));
    let j = read_json(&dir.path().join("o/run.json"));
    assert!(j.get("sensor").is_none() && j["plan"].get("sensor").is_none());
    assert!(!dir.path().join("o/sensor.png").exists());
    let svg = std::fs::read_to_string(dir.path().join("o/curve.svg")).unwrap();
    assert!(!svg.contains("expected DN"), "no DN panel without a sensor");
}

fn dn_column(out: &Path) -> Vec<String> {
    let (h, rows) = read_csv(&out.join("curve.csv"));
    let i = h.iter().position(|c| c == "dn").unwrap();
    rows.iter().map(|r| r[i].clone()).collect()
}

#[test]
fn dn_is_identical_across_thread_counts() {
    // 5000 frames: three parallel chunks of the sequence; and the PSF + blur camera.
    let dir = tempfile::tempdir().unwrap();
    let long = ConfigBuilder::from_shipped("lander-camera")
        .set("frames.count", "5000")
        .write(dir.path(), "long.toml");
    let short = ConfigBuilder::from_shipped("lander-camera-auto")
        .set("frames.count", "24")
        .write(dir.path(), "short.toml");
    for cfg in [long, short] {
        run_on_threads(&cfg, &dir.path().join("t1"), "1");
        run_on_threads(&cfg, &dir.path().join("t2"), "2");
        let a = std::fs::read(dir.path().join("t1/curve.csv")).unwrap();
        let b = std::fs::read(dir.path().join("t2/curve.csv")).unwrap();
        assert!(
            a == b,
            "{}: curve.csv differs between 1 and 2 threads",
            cfg.display()
        );
        let dn = dn_column(&dir.path().join("t1"));
        assert!(
            dn.iter().collect::<std::collections::BTreeSet<_>>().len() > 10,
            "dn varies"
        );
        std::fs::remove_dir_all(dir.path().join("t1")).unwrap();
        std::fs::remove_dir_all(dir.path().join("t2")).unwrap();
    }
}

#[test]
fn dn_is_identical_after_an_interrupted_and_resumed_run() {
    // The sunlit half Moon (adaptive quadrature, ~2 s for 200000 frames on 2 cores) with a
    // sensor, interrupted early. Frame by frame (LUNACAM_TABLES=off, in every run below):
    // interpolated across the run its frames finish before the signal (tests/integrity.rs
    // kills and resumes a run that interpolates).
    const FRAME_BY_FRAME: [(&str, &str); 1] = [("LUNACAM_TABLES", "off")];
    let dir = tempfile::tempdir().unwrap();
    let mut b = ConfigBuilder::from_shipped("half-moon")
        .set("sun.phase_angle_deg", "60.0")
        .set("frames.count", "200000");
    for (k, v) in [
        ("f_number", "5.6"),
        ("transmission", "0.9"),
        ("quantum_efficiency", "0.6"),
        ("wavelength_m", "550e-9"),
        ("exposure_s", "3e-4"),
        ("full_well_e", "13500.0"),
        ("read_noise_e", "13.0"),
        ("dark_current_e_s", "125.0"),
        ("gain_e_per_dn", "3.3"),
        ("bias_dn", "100"),
        ("adc_bits", "12"),
        ("seed", "7"),
    ] {
        b = b.set(&format!("sensor.{k}"), v);
    }
    let cfg = b.write(dir.path(), "sunlit-sensor.toml");
    let cfg_s = cfg.to_str().unwrap();
    let out = dir.path().join("out");
    let out_s = out.to_str().unwrap();
    let (code, stderr, _) = interrupt_env(
        &["run", cfg_s, "--out", out_s, "-q"],
        Duration::from_millis(300),
        &FRAME_BY_FRAME,
    );
    assert_eq!(code, Some(3), "{stderr}");
    let o = lunacam()
        .args(["run", cfg_s, "--out", out_s, "--resume", "-q"])
        .envs(FRAME_BY_FRAME)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j = read_json(&out.join("run.json"));
    assert!(j["resumed_from_frame"].as_u64().unwrap() > 0);
    let clean = dir.path().join("clean");
    expect_exit(run_command(&cfg, &clean).envs(FRAME_BY_FRAME), 0);
    assert!(
        std::fs::read(out.join("curve.csv")).unwrap()
            == std::fs::read(clean.join("curve.csv")).unwrap(),
        "a resumed curve (dn included) is byte-identical to an uninterrupted one"
    );
    assert_eq!(dn_column(&out).len(), 200_000);
}

#[test]
fn bad_sensor_tables_are_refused_with_their_reason() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, ConfigBuilder, &str); 9] = [
        (
            "film-area",
            ConfigBuilder::from_shipped("lander-camera").set("camera.weighting", "\"film-area\""),
            "irradiance",
        ),
        (
            "unknown key",
            ConfigBuilder::from_shipped("lander-camera").set("sensor.iso", "100"),
            "iso",
        ),
        (
            "auto with exposure_s",
            ConfigBuilder::from_shipped("lander-camera-auto").set("sensor.exposure_s", "1e-3"),
            "exposure_s",
        ),
        (
            "sigma without gaussian",
            ConfigBuilder::from_shipped("lander-camera").set("sensor.psf_sigma_px", "0.7"),
            "psf_sigma_px",
        ),
        (
            "bias above full scale",
            ConfigBuilder::from_shipped("lander-camera").set("sensor.bias_dn", "5000"),
            "bias_dn",
        ),
        (
            "qe above one",
            ConfigBuilder::from_shipped("lander-camera").set("sensor.quantum_efficiency", "1.2"),
            "quantum_efficiency",
        ),
        (
            "blur on a ballistic flight",
            ConfigBuilder::from_shipped("ascent-escape")
                .set("sensor.f_number", "5.6")
                .set("sensor.transmission", "0.9")
                .set("sensor.quantum_efficiency", "0.6")
                .set("sensor.wavelength_m", "550e-9")
                .set("sensor.exposure_s", "1e-3")
                .set("sensor.full_well_e", "1e4")
                .set("sensor.read_noise_e", "5.0")
                .set("sensor.dark_current_e_s", "1.0")
                .set("sensor.gain_e_per_dn", "2.0")
                .set("sensor.bias_dn", "100")
                .set("sensor.adc_bits", "12")
                .set("sensor.motion_blur", "true"),
            "linear",
        ),
        (
            "a radiance exposure for DN frames",
            ConfigBuilder::from_shipped("lander-camera")
                .set("camera.resolution", "[21, 21]")
                .set("outputs.frames", "[\"png\"]")
                .set("outputs.png_exposure", "\"auto\""),
            "key `outputs.png_exposure`: `png_exposure` is not used by PNG frames with `[sensor]`",
        ),
        (
            "missing exposure",
            ConfigBuilder::from_shipped("lander-camera").remove("sensor.exposure_s"),
            "exposure_s",
        ),
    ];
    for (what, b, needle) in cases {
        let cfg = b.write(dir.path(), "bad.toml");
        let (_, stderr) = expect_exit(lunacam().args(["check", cfg.to_str().unwrap()]), 2);
        assert!(stderr.contains(needle), "{what}: {stderr}");
        assert!(
            stderr.contains("bad.toml"),
            "{what} names the file: {stderr}"
        );
    }
}

type FrameExr = Image<Layers<AnyChannels<FlatSamples>>>;

fn read_exr(p: &Path) -> FrameExr {
    exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .from_file(p)
        .unwrap()
}

fn channel<'a>(img: &'a FrameExr, name: &str) -> &'a FlatSamples {
    &img.layer_data[0]
        .channel_data
        .list
        .iter()
        .find(|c| c.name == *name)
        .unwrap_or_else(|| panic!("channel {name}"))
        .sample_data
}

#[test]
fn exr_frames_carry_dn_and_signal_e() {
    // 21×21 frames of the lander camera, every 40th frame: the centre pixel's DN is the
    // curve's (the same key), its signal_e the curve's to f32 (without PSF; with one, the
    // frame's convolution and the curve's stencil are different computations).
    let dir = tempfile::tempdir().unwrap();
    for (name, psf) in [("lander-camera", false), ("lander-camera-auto", true)] {
        let cfg = ConfigBuilder::from_shipped(name)
            .set("camera.resolution", "[21, 21]")
            .set("outputs.frames", "[\"exr\", \"png\"]")
            .set("outputs.every", "40")
            .set("outputs.caption", "true")
            .write(dir.path(), &format!("{name}.toml"));
        let out = dir.path().join(name);
        run(&cfg, &out, &[]);
        let (h, rows) = read_csv(&out.join("curve.csv"));
        let mut seen = 0;
        for (k, r) in rows.iter().enumerate().step_by(40) {
            let img = read_exr(&out.join(format!("frames/frame_{k:06}.exr")));
            let FlatSamples::U32(dn) = channel(&img, "DN") else {
                panic!("DN is u32")
            };
            let FlatSamples::F32(sig) = channel(&img, "signal_e") else {
                panic!("signal_e is f32")
            };
            let centre = 10 * 21 + 10;
            if !psf {
                assert_eq!(dn[centre] as f64, cell(&h, r, "dn"), "frame {k}");
                let s = cell(&h, r, "signal_e");
                assert!(
                    ((sig[centre] as f64) / s - 1.0).abs() < 1e-7 || s == 0.0,
                    "frame {k}"
                );
            }
            assert!(dn.iter().all(|&d| d <= 4095));
            // The PNG shows the DN: grey = (DN − bias)/(4095 − bias), clipped, sRGB-encoded,
            // for every camera pixel (block centres), exactly.
            let png = image::open(out.join(format!("frames/frame_{k:06}.png")))
                .unwrap()
                .to_rgb8();
            let s = png.width() / 21;
            assert!(png.height() > 21 * s, "a caption strip under the picture");
            for (p, &d) in dn.iter().enumerate() {
                let (i, j) = ((p % 21) as u32, (p / 21) as u32);
                let v = ((d as f64 - 100.0) / (4095.0 - 100.0)).clamp(0.0, 1.0);
                let e = if v <= 0.003_130_8 {
                    12.92 * v
                } else {
                    1.055 * v.powf(1.0 / 2.4) - 0.055
                };
                let want = (e * 255.0).round() as i32;
                let got = png.get_pixel(i * s + s / 2, j * s + s / 2).0[0] as i32;
                assert_eq!(got, want, "frame {k} pixel {p} (DN {d})");
            }
            seen += 1;
        }
        assert!(seen >= 5);
    }
}

#[test]
fn demo_shows_the_dn_curve_and_dn_views_with_a_sensor_and_nothing_new_without() {
    use lunacam::config::load_plan;
    use lunacam::pipeline::evaluator::PixelEvaluator;
    let dir = tempfile::tempdir().unwrap();
    // Noise-free lander camera: every DN is the quantised expectation, checked here from the
    // config's numbers (rate() above) and the centre pixel's radiance.
    let cfg = ConfigBuilder::from_shipped("lander-camera")
        .set("sensor.noise", "false")
        .remove("sensor.seed")
        .write(dir.path(), "quiet.toml");
    let plan = load_plan(&cfg).unwrap();
    let demo = lunacam::commands::demo::demo(&plan, &Default::default()).unwrap();
    let sd = demo.sensor.expect("the demo records with the sensor");
    assert!(image::load_from_memory(&sd.curve_png).is_ok());
    assert_eq!(sd.views.len(), 6);
    let c = toml_json(&cfg);
    let k = rate(&c);
    let eval = PixelEvaluator::new(&plan);
    let (mut saturated, mut faint) = (0, 0);
    for (n, v) in sd.views.iter().enumerate() {
        assert_eq!(v.exposure_s, 3.0e-4);
        let l = eval.pixel(&eval.view(v.distance_m)).value;
        let electrons = (k * l * 3.0e-4 + 125.0 * 3.0e-4).min(13500.0);
        let want = ((electrons / 3.3).floor() + 100.0).min(4095.0);
        assert_eq!(v.dn[40], want, "view {n}: centre DN");
        saturated += (want == 4095.0) as u32;
        faint += (want < 4095.0) as u32;
        let png = image::load_from_memory(&v.png).unwrap().to_rgb8();
        let s = lunacam::commands::demo::DN_VIEW_SCALE;
        assert_eq!(png.width(), 9 * s);
        assert!(png.height() > 9 * s, "a caption strip");
        for (p, &d) in v.dn.iter().enumerate() {
            let (i, j) = ((p % 9) as u32, (p / 9) as u32);
            let g = ((d - 100.0) / 3995.0).clamp(0.0, 1.0);
            let e = if g <= 0.003_130_8 {
                12.92 * g
            } else {
                1.055 * g.powf(1.0 / 2.4) - 0.055
            };
            let got = png.get_pixel(i * s + s / 2, j * s + s / 2).0[0];
            assert_eq!(got, (e * 255.0).round() as u8, "view {n} pixel {p}");
        }
    }
    assert!(
        saturated >= 1 && faint >= 1,
        "{saturated} saturated, {faint} not"
    );
    // Through the binary: the sensor's files beside the lecture's.
    let out = dir.path().join("demo");
    let shipped = common::config("lander-camera");
    let mut cmd = lunacam();
    cmd.args([
        "demo",
        shipped.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    expect_exit(&mut cmd, 0);
    for f in [
        "demo.gif",
        "figure8.png",
        "sensor.png",
        "dn_view_1.png",
        "dn_view_6.png",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // Without a sensor nothing is added.
    let plain = load_plan(&common::config("lecture")).unwrap();
    let cancel = Default::default();
    assert!(lunacam::commands::demo::demo(&plain, &cancel)
        .unwrap()
        .sensor
        .is_none());
}
