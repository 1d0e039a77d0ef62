//! Full frames and the demo, through the binary: files where the docs say, EXR values equal to
//! the curve's, the same bytes on one and two threads, a standard EXR reader agreeing, the
//! demo's pictures, and the `[outputs]` refusals.

use exr::prelude::{AnyChannels, FlatSamples, Image, Layers, ReadChannels, ReadLayers};
use std::path::Path;
use std::time::Duration;

mod common;
use common::{
    column, expect_exit, interrupt, lunacam, read_csv, read_json, run, run_on_threads,
    ConfigBuilder,
};

fn sunlit_frames() -> std::path::PathBuf {
    common::config("sunlit-frames")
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

fn f64_attr(img: &FrameExr, name: &str) -> f64 {
    let k = exr::prelude::Text::from(name);
    let v = img
        .attributes
        .other
        .get(&k)
        .or_else(|| img.layer_data[0].attributes.other.get(&k))
        .unwrap_or_else(|| panic!("attribute {name}"));
    match v {
        exr::meta::attribute::AttributeValue::F64(x) => *x,
        other => panic!("{name}: {other:?}"),
    }
}

/// The curve's rows: (frame, time, distance, radiance), from curve.csv.
fn curve(out: &Path) -> Vec<(u64, f64, f64, f64)> {
    let (h, rows) = read_csv(&out.join("curve.csv"));
    let col = |name: &str| column(&h, &rows, name);
    let (f, t, d, v) = (
        col("frame"),
        col("time_s"),
        col("distance_m"),
        col("radiance_w_m2_sr"),
    );
    (0..rows.len())
        .map(|i| (f[i] as u64, t[i], d[i], v[i]))
        .collect()
}

#[test]
fn kept_frames_are_written_as_exr_and_png_and_their_centre_is_the_curve_value() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    run_on_threads(&sunlit_frames(), &out, "2");
    let rows = curve(&out);
    let mut kept = 0;
    for (frame, t, d, v) in rows.iter().copied() {
        let exr_path = out.join(format!("frames/frame_{frame:06}.exr"));
        let png_path = out.join(format!("frames/frame_{frame:06}.png"));
        if frame % 40 != 0 {
            assert!(
                !exr_path.exists() && !png_path.exists(),
                "frame {frame} is not kept"
            );
            continue;
        }
        kept += 1;
        assert!(png_path.is_file(), "{}", png_path.display());
        let img = read_exr(&exr_path);
        assert_eq!(img.layer_data[0].size, exr::prelude::Vec2(101, 101));
        let (y, res) = match (channel(&img, "Y"), channel(&img, "Y_residual")) {
            (FlatSamples::F32(y), FlatSamples::F32(r)) => (y, r),
            _ => panic!("Y and Y_residual are f32"),
        };
        let centre = 50 * 101 + 50;
        // the stored f32 is the curve's f64 value rounded once; with the residual the f64
        // value comes back to 4e-15
        assert_eq!(y[centre].to_bits(), (v as f32).to_bits(), "frame {frame}");
        assert!(
            (y[centre] as f64 + res[centre] as f64 - v).abs() <= 4e-15 * v,
            "frame {frame}"
        );
        assert_eq!(f64_attr(&img, "time_s"), t);
        assert_eq!(f64_attr(&img, "distance_m"), d);
        assert!(matches!(channel(&img, "evaluations"), FlatSamples::U32(_)));
        assert!(matches!(
            channel(&img, "error_estimate"),
            FlatSamples::F32(_)
        ));
    }
    assert_eq!(kept, 10);
    let json = read_json(&out.join("run.json"));
    assert_eq!(json["frame_files"]["frames_written"], 10);
    assert_eq!(json["frame_files"]["centre_mismatches"], 0);
    assert_eq!(json["all_checks_passed"], true);
}

#[test]
fn frames_are_byte_identical_on_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("one"), dir.path().join("two"));
    run_on_threads(&sunlit_frames(), &a, "1");
    run_on_threads(&sunlit_frames(), &b, "2");
    let mut names: Vec<_> = std::fs::read_dir(a.join("frames"))
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    names.sort();
    assert_eq!(names.len(), 20);
    for n in names {
        let x = std::fs::read(a.join("frames").join(&n)).unwrap();
        let y = std::fs::read(b.join("frames").join(&n)).unwrap();
        assert!(x == y, "{n:?} differs between 1 and 2 threads");
    }
}

#[test]
fn a_standard_exr_reader_agrees() {
    // The OpenEXR Python package, only where it is installed (never installed by the test).
    let ok = std::process::Command::new("python3")
        .args(["-c", "import OpenEXR, numpy"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        println!("note: python3 with the OpenEXR package is not available; the cross-check with a standard reader is skipped");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    run_on_threads(&sunlit_frames(), &out, "2");
    let p = out.join("frames/frame_000240.exr");
    let script = r#"
import sys, OpenEXR
with OpenEXR.File(sys.argv[1]) as f:
    h = f.header()
    ch = f.channels()
    y = ch["Y"].pixels
    ev = ch["evaluations"].pixels
    print(y.shape[1], y.shape[0], y.dtype, ev.dtype)
    print(float(h["time_s"][0]).hex(), float(h["distance_m"][0]).hex(), h["scene"], int(h["frame"]))
    print(" ".join(x.hex() for x in y.astype("float64").ravel()))
"#;
    let o = std::process::Command::new("python3")
        .args(["-c", script, p.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "101 101 float32 uint32");
    let img = read_exr(&p);
    let head: Vec<&str> = lines[1].split(' ').collect();
    let from_hex = |s: &str| parse_hex_float(s);
    assert_eq!(from_hex(head[0]), f64_attr(&img, "time_s"));
    assert_eq!(from_hex(head[1]), f64_attr(&img, "distance_m"));
    assert_eq!(head[2], "sunlit-frames");
    assert_eq!(head[3], "240");
    let FlatSamples::F32(y) = channel(&img, "Y") else {
        panic!("Y is f32")
    };
    let theirs: Vec<f64> = lines[2].split(' ').map(from_hex).collect();
    assert_eq!(theirs.len(), y.len());
    for (a, b) in theirs.iter().zip(y) {
        assert_eq!(a.to_bits(), (*b as f64).to_bits());
    }
}

/// Parse Python's float.hex() output ("0x1.8p+3", "-0x0.0p+0").
fn parse_hex_float(s: &str) -> f64 {
    let (neg, s) = s.strip_prefix('-').map_or((false, s), |r| (true, r));
    let s = s.strip_prefix("0x").unwrap();
    let (mant, exp) = s.split_once('p').unwrap();
    let (int, frac) = mant.split_once('.').unwrap_or((mant, ""));
    let mut m = u64::from_str_radix(int, 16).unwrap() as f64;
    let mut scale = 1.0 / 16.0;
    for c in frac.chars() {
        m += c.to_digit(16).unwrap() as f64 * scale;
        scale /= 16.0;
    }
    let v = m * 2f64.powi(exp.parse::<i32>().unwrap());
    if neg {
        -v
    } else {
        v
    }
}

#[test]
fn force_replaces_the_frames_folder_instead_of_mixing_two_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    // an earlier run that kept every 30th frame: frame_000030.exr is not one of the new run's
    let earlier = ConfigBuilder::from_shipped("sunlit-frames")
        .set("outputs.every", "30")
        .write(dir.path(), "every30.toml");
    run(&earlier, &out, &[]);
    assert!(out.join("frames/frame_000030.exr").exists());
    // files of the user's, also inside frames/ (issue 11: lunacam removes only what it wrote)
    std::fs::write(out.join("frames/frame_999999.exr"), "mine").unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    // without --force the existing frames/ is refused
    expect_exit(
        lunacam().args([
            "run",
            sunlit_frames().to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]),
        2,
    );
    run(&sunlit_frames(), &out, &["--force"]);
    // the earlier run's frames are gone, not mixed with the new ones; the user's files stay
    assert!(!out.join("frames/frame_000030.exr").exists());
    assert!(out.join("frames/frame_000000.exr").exists());
    assert!(out.join("frames/frame_000040.exr").exists());
    for f in ["frames/frame_999999.exr", "notes.txt"] {
        assert_eq!(std::fs::read_to_string(out.join(f)).unwrap(), "mine");
    }
}

#[test]
fn demo_writes_the_gif_and_figure8_for_the_lecture_config() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo");
    expect_exit(
        lunacam().args([
            "demo",
            common::config("lecture").to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]),
        0,
    );
    let gif = std::fs::read(out.join("demo.gif")).unwrap();
    assert!(gif.len() < 10_000_000, "{} bytes", gif.len());
    use image::AnimationDecoder;
    let frames = image::codecs::gif::GifDecoder::new(std::io::Cursor::new(&gif))
        .unwrap()
        .into_frames()
        .collect_frames()
        .unwrap();
    assert!(
        (60..=100).contains(&frames.len()),
        "{} frames",
        frames.len()
    );
    let png = image::open(out.join("figure8.png")).unwrap();
    assert_eq!((png.width(), png.height()), (1600, 1000));
    let svg = std::fs::read_to_string(out.join("figure8.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("falloff"));
    // the default config is configs/lecture.toml, relative to the working directory
    let out2 = dir.path().join("default");
    expect_exit(
        lunacam()
            .current_dir(common::root())
            .args(["demo", "--out", out2.to_str().unwrap()]),
        0,
    );
    assert!(out2.join("figure8.svg").is_file());
}

#[test]
fn outputs_table_mistakes_are_refused_with_the_key() {
    type Edit = fn(ConfigBuilder) -> ConfigBuilder;
    let cases: [(&str, &str, Edit, &str); 10] = [
        (
            "[1, 1]",
            "frames for one pixel",
            |b| b.set("outputs.frames", "[\"exr\"]"),
            "key `outputs.frames`: frames are images",
        ),
        (
            "[101, 101]",
            "tiff frames",
            |b| b.set("outputs.frames", "[\"tiff\"]"),
            "unknown frame format \"tiff\"",
        ),
        (
            "[101, 101]",
            "every 0",
            |b| {
                b.set("outputs.frames", "[\"exr\"]")
                    .set("outputs.every", "0")
            },
            "key `outputs.every`: must be a whole number ≥ 1",
        ),
        (
            "[101, 101]",
            "exposure for EXR",
            |b| {
                b.set("outputs.frames", "[\"exr\"]")
                    .set("outputs.exposure_w_m2_sr", "50.0")
            },
            "`exposure_w_m2_sr` is not used by EXR frames",
        ),
        (
            "[101, 101]",
            "unknown png exposure",
            |b| {
                b.set("outputs.frames", "[\"png\"]")
                    .set("outputs.png_exposure", "\"median\"")
            },
            "key `outputs.png_exposure`: unknown PNG exposure \"median\"; allowed: \"auto\"",
        ),
        (
            "[101, 101]",
            "auto exposure with a fixed radiance",
            |b| {
                b.set("outputs.frames", "[\"png\"]")
                    .set("outputs.png_exposure", "\"auto\"")
                    .set("outputs.exposure_w_m2_sr", "50.0")
            },
            "key `outputs.exposure_w_m2_sr`: is not used by png_exposure = \"auto\"",
        ),
        (
            "[101, 101]",
            "png exposure for EXR",
            |b| {
                b.set("outputs.frames", "[\"exr\"]")
                    .set("outputs.png_exposure", "\"fixed\"")
            },
            "`png_exposure` is not used by EXR frames",
        ),
        (
            "[101, 101]",
            "every without frames",
            |b| b.set("outputs.every", "3"),
            "`every` is not used",
        ),
        (
            "[3001, 3001]",
            "huge frames",
            |b| b.set("outputs.frames", "[\"exr\"]"),
            "pixel values (about",
        ),
        (
            "[101, 101]",
            "unknown outputs key",
            |b| {
                b.set("outputs.frames", "[\"exr\"]")
                    .set("outputs.speed", "1")
            },
            "unknown field `speed`",
        ),
    ];
    for (res, what, edit, want) in cases {
        let dir = tempfile::tempdir().unwrap();
        let cfg = edit(ConfigBuilder::from_shipped("lecture").set("camera.resolution", res))
            .write(dir.path(), "bad.toml");
        let out = dir.path().join("out");
        let (_, err) = expect_exit(
            lunacam().args(["run", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()]),
            2,
        );
        assert!(err.contains(want), "{what}: {err}");
        assert!(!out.exists());
    }
}

#[test]
fn a_resolution_without_frames_computes_only_the_centre_pixel() {
    // 2001×2001 and no [outputs]: as fast as 1×1, nothing but the curve written
    let dir = tempfile::tempdir().unwrap();
    let cfg = ConfigBuilder::from_shipped("lecture")
        .set("camera.resolution", "[2001, 2001]")
        .write(dir.path(), "wide.toml");
    let out = dir.path().join("out");
    run_on_threads(&cfg, &out, "2");
    assert!(!out.join("frames").exists());
    let json = read_json(&out.join("run.json"));
    assert!(json["frame_files"].is_null());
    assert_eq!(json["radiance_evaluations"], 0);
}

#[test]
fn an_interrupted_run_with_frames_resumes_to_the_same_frame_files() {
    // ~3 s of frames (240 kept frames of 101×101): long enough to interrupt
    let dir = tempfile::tempdir().unwrap();
    let cfg = ConfigBuilder::from_shipped("sunlit-frames")
        .set("frames.count", "6000")
        .set("outputs.every", "25")
        .set("outputs.frames", "[\"exr\"]")
        .write(dir.path(), "long.toml");
    let (cfg_s, out) = (cfg.to_str().unwrap(), dir.path().join("out"));
    let out_s = out.to_str().unwrap();
    let (code, stderr, _) = interrupt(
        &["run", cfg_s, "--out", out_s, "-q"],
        Duration::from_millis(700),
    );
    assert_eq!(code, Some(3), "{stderr}");
    let partial = out.join(".lunacam/staging-run/frames");
    let before = std::fs::read_dir(&partial).map_or(0, |d| d.count());
    assert!(
        before < 240,
        "the run was interrupted before its last frame"
    );
    run(&cfg, &out, &["--resume"]);
    let clean = dir.path().join("clean");
    run_on_threads(&cfg, &clean, "2");
    let names = |p: &Path| {
        let mut v: Vec<_> = std::fs::read_dir(p)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        v.sort();
        v
    };
    let (a, b) = (names(&out.join("frames")), names(&clean.join("frames")));
    assert_eq!(a, b);
    assert_eq!(a.len(), 240);
    for n in a {
        assert!(
            std::fs::read(out.join("frames").join(&n)).unwrap()
                == std::fs::read(clean.join("frames").join(&n)).unwrap(),
            "{n:?}: a resumed frame differs"
        );
    }
}

/// sRGB encoding of a linear grey in [0, 1] to 8 bits (IEC 61966-2-1), written out here.
fn srgb(v: f64) -> u8 {
    let v = v.clamp(0.0, 1.0);
    let s = if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}

/// The grey of camera pixel (i, j) in a PNG frame of `n`×`n` camera pixels: the middle of
/// its block (the centre pixel's outline lies outside its block).
fn png_grey(png: &image::RgbImage, n: u32, i: u32, j: u32) -> u8 {
    let s = png.width() / n;
    let p = png.get_pixel(i * s + s / 2, j * s + s / 2).0;
    assert!(p[0] == p[1] && p[1] == p[2], "grey");
    p[0]
}

fn exr_y(p: &Path) -> Vec<f64> {
    let img = read_exr(p);
    match (channel(&img, "Y"), channel(&img, "Y_residual")) {
        (FlatSamples::F32(y), FlatSamples::F32(r)) => y
            .iter()
            .zip(r)
            .map(|(&a, &b)| a as f64 + b as f64)
            .collect(),
        _ => panic!("Y and Y_residual are f32"),
    }
}

#[test]
fn png_frames_are_exposed_per_frame_by_default_and_fixed_on_request() {
    // sunlit-frames (101², every 40th of 400 frames, plateau to deep falloff). Default "auto":
    // each frame's brightest pixel is white, so no frame is black and the falloff's one lit
    // pixel is white. With exposure_w_m2_sr = 20 the key keeps its meaning: 20 W m⁻² sr⁻¹ is
    // white in every frame. Every camera pixel's grey is checked against the EXR's radiance
    // (f64 from Y + Y_residual) through the sRGB curve written out above; ±1 of 255 for the
    // rounding of a value that lands on a half step.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("auto");
    run(&sunlit_frames(), &out, &[]);
    let fixed_cfg = ConfigBuilder::from_shipped("sunlit-frames")
        .set("outputs.exposure_w_m2_sr", "20.0")
        .write(dir.path(), "fixed.toml");
    let fixed = dir.path().join("fixed");
    run(&fixed_cfg, &fixed, &[]);
    let mut falloff_seen = 0;
    for (frame, ..) in curve(&out).into_iter().filter(|r| r.0 % 40 == 0) {
        let name = format!("frames/frame_{frame:06}");
        let y = exr_y(&out.join(format!("{name}.exr")));
        let white = y.iter().copied().fold(0.0f64, f64::max);
        assert!(white > 0.0, "frame {frame} has light");
        for (dir, white) in [(&out, white), (&fixed, 20.0)] {
            let png = image::open(dir.join(format!("{name}.png")))
                .unwrap()
                .to_rgb8();
            for j in 0..101 {
                for i in 0..101 {
                    let want = srgb(y[(j * 101 + i) as usize] / white) as i32;
                    let got = png_grey(&png, 101, i, j) as i32;
                    assert!(
                        (got - want).abs() <= 1,
                        "{} frame {frame} pixel ({i}, {j}): {got} vs {want}",
                        dir.display()
                    );
                }
            }
        }
        let auto = image::open(out.join(format!("{name}.png")))
            .unwrap()
            .to_rgb8();
        assert!(
            (0..101).any(|j| (0..101).any(|i| png_grey(&auto, 101, i, j) == 255)),
            "frame {frame}: the brightest pixel is white"
        );
        if y[50 * 101 + 50] == white && y.iter().filter(|&&v| v > 0.0).count() <= 9 {
            falloff_seen += 1;
            assert_eq!(png_grey(&auto, 101, 50, 50), 255, "frame {frame}");
        }
    }
    assert!(falloff_seen >= 2, "falloff frames: {falloff_seen}");
    let j = read_json(&out.join("run.json"));
    assert_eq!(j["frame_files"]["png_exposure"], "auto");
    let range = &j["frame_files"]["auto_white_range_w_m2_sr"];
    assert!(range[0].as_f64().unwrap() < range[1].as_f64().unwrap());
    let j = read_json(&fixed.join("run.json"));
    assert_eq!(j["frame_files"]["png_exposure"], "fixed");
    assert_eq!(j["frame_files"]["exposure_w_m2_sr"], 20.0);
}
