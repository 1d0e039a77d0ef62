//! The figures as a user gets them: curve.png/svg's distance axis (`outputs.x_axis`), and
//! the size of every SVG the commands write.

mod common;
use common::{run, ConfigBuilder};

fn curve_svg(cfg: &ConfigBuilder, tag: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(format!("{tag}.toml"));
    std::fs::write(&path, cfg.text()).unwrap();
    let out = dir.path().join("out");
    run(&path, &out, &[]);
    std::fs::read_to_string(out.join("curve.svg")).unwrap()
}

const ALT: &str = "altitude above the surface d − R [km]";
const DIST: &str = "distance to centre d / R";

#[test]
fn near_surface_runs_are_drawn_against_altitude() {
    // the lecture starts 1 km above the surface: auto draws altitude
    let lecture = ConfigBuilder::from_shipped("lecture");
    let svg = curve_svg(&lecture, "auto");
    assert!(svg.contains(ALT) && !svg.contains(DIST));
    // the boundary lines are labelled in altitude, d − R of the closed-form distances
    assert!(svg.contains("h = 1.23×10⁷ km"), "boundary label");
    let svg = curve_svg(
        &lecture.clone().set("outputs.x_axis", "\"distance\""),
        "distance",
    );
    assert!(svg.contains(DIST) && !svg.contains(ALT));
    assert!(svg.contains("d/R = 7071"));
    // starting 0.2 R out (beyond auto's 0.1 R), auto keeps d/R; "altitude" forces it
    let far = lecture.set("trajectory.start_distance_m", "2.08488e6");
    assert!(curve_svg(&far, "far").contains(DIST));
    let svg = curve_svg(&far.set("outputs.x_axis", "\"altitude\""), "forced");
    assert!(svg.contains(ALT));
}

#[test]
fn auto_switches_at_a_tenth_of_the_radius() {
    use lunacam::config::XAxis;
    let r = 1737.4e3;
    assert!(XAxis::Auto.altitude(r + 0.1 * r, r));
    assert!(!XAxis::Auto.altitude((r + 0.1 * r) * (1.0 + 1e-15), r));
    assert!(XAxis::Auto.altitude(r * (1.0 + f64::EPSILON), r));
    assert!(XAxis::Altitude.altitude(100.0 * r, r));
    assert!(!XAxis::Distance.altitude(r, r));
}

#[test]
fn sunlit_plateaus_get_a_linear_inset() {
    const INSET: &str = "plateau, linear: ÷ first frame";
    // the full Moon droops by about 19 % over its plateau: the inset shows it
    let svg = curve_svg(&ConfigBuilder::from_shipped("full-moon-lambert"), "sunlit");
    assert!(svg.contains(INSET));
    // a uniform Moon's plateau is constant (no inset); the half Moon's rises by decades,
    // which the log axis shows itself
    assert!(!curve_svg(&ConfigBuilder::from_shipped("lecture"), "uniform").contains(INSET));
    assert!(!curve_svg(&ConfigBuilder::from_shipped("half-moon"), "half").contains(INSET));
}

#[test]
fn sensor_runs_get_a_dn_panel_with_their_limits() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("lander");
    run(&common::config("lander-camera"), &out, &[]);
    let svg = std::fs::read_to_string(out.join("curve.svg")).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    let pt = &json["sensor"]["photon_transfer"];
    let full = pt["full_scale_dn"].as_f64().unwrap();
    assert!(svg.contains("recorded value [DN]"));
    assert!(svg.contains(&format!("full scale {full} DN")), "full scale");
    assert!(svg.contains("expected DN ± 1σ") && svg.contains("noise floor"));
    // the saturation and SNR = 1 distances of run.json, as altitudes on the panel's axis
    let r = json["plan"]["radius_m"].as_f64().unwrap();
    let lim = &json["sensor"]["limits"];
    for (key, words) in [
        ("saturation_distance_m", "saturated until h = "),
        ("snr1_distance_m", "SNR = 1 at h = "),
    ] {
        let h_km = (lim[key].as_f64().unwrap() - r) / 1e3;
        let e = h_km.log10().floor() as i32;
        let mantissa = format!("{:.2}", h_km / 10f64.powi(e));
        let at = svg.find(words).unwrap_or_else(|| panic!("{words}"));
        let shown: String = svg[at..].chars().take(40).collect();
        assert!(shown.contains(&mantissa), "{words}: {shown} for {h_km} km");
    }
    // a run without a sensor has no DN panel
    let out2 = dir.path().join("lecture");
    run(&common::config("lecture"), &out2, &[]);
    let svg = std::fs::read_to_string(out2.join("curve.svg")).unwrap();
    assert!(!svg.contains("[DN]"));
}

/// Every SVG the commands write, for every shipped config, is at most 1 MB (paths are
/// decimated to what the figure's resolution shows): curve.svg (run), compare.svg (compare,
/// where the config is sunlit) and convergence.svg (convergence, on a shortened ladder:
/// its paths have one point a budget). figure8.svg (demo) is checked in tests/captions.rs,
/// which builds every config's demo anyway.
#[test]
fn every_svg_is_at_most_a_megabyte() {
    const MAX: u64 = 1_000_000;
    let dir = tempfile::tempdir().unwrap();
    let mut checked = 0;
    for (k, cfg) in common::shipped_configs().iter().enumerate() {
        let c = cfg.to_str().unwrap();
        let out = |what: &str| dir.path().join(format!("{k}-{what}"));
        run(cfg, &out("run"), &[]);
        let mut svgs = vec![out("run").join("curve.svg")];
        let compare = common::lunacam()
            .args([
                "compare",
                c,
                "--models",
                "lambertian,lommel-seeliger,lunar-lambert",
            ])
            .args(["--out", out("compare").to_str().unwrap(), "-q"])
            .output()
            .unwrap();
        if compare.status.success() {
            svgs.push(out("compare").join("compare.svg"));
        }
        common::expect_exit(
            common::lunacam()
                .args([
                    "convergence",
                    c,
                    "--max-log2-samples",
                    "10",
                    "--min-time",
                    "0",
                ])
                .args(["--out", out("convergence").to_str().unwrap(), "-q"]),
            0,
        );
        svgs.push(out("convergence").join("convergence.svg"));
        for svg in svgs {
            let len = std::fs::metadata(&svg).unwrap().len();
            assert!(
                len <= MAX,
                "{}: {} is {len} bytes",
                cfg.display(),
                svg.display()
            );
            checked += 1;
        }
    }
    assert!(checked >= 20, "{checked} SVGs");
}

/// full-moon-from-earth stays on the plateau: its six views look alike, so figure8 carries the
/// scene's headline (what the whole disk delivers at the last frame, run.json's
/// `last_frame.body_illuminance_lux`) and each view what the disk delivers there.
#[test]
fn figure8_states_the_headline_of_a_plateau_scene() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fme");
    let cfg = common::config("full-moon-from-earth");
    run(&cfg, &out, &[]);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    let lux = json["last_frame"]["body_illuminance_lux"].as_f64().unwrap();
    let shown = lunacam::pipeline::describe::sig(lux, 3);
    assert_eq!(shown, "0.327", "the config's comment states 0.327 lx");
    let plan = lunacam::config::load_plan(&cfg).unwrap();
    let d =
        lunacam::commands::demo::demo(&plan, &std::sync::atomic::AtomicBool::new(false)).unwrap();
    assert!(
        d.figure8_svg
            .contains(&format!("the whole disk gives {shown} lx")),
        "headline"
    );
    // the six views differ in what the whole disk delivers (it falls as 1/d²)
    assert_eq!(d.figure8_svg.matches("whole disk: ").count(), 6);
    assert!(d.figure8_svg.contains(&format!("whole disk: {shown} lx")));
}
