//! Words follow the scene: the demo on every shipped config, every caption it shows checked
//! against the data it describes (the curve points of its band, or its view's distance and
//! sub-pixel values).

use lunacam::commands::demo::{demo, Claim};
use std::sync::atomic::AtomicBool;

mod common;

#[test]
fn every_demo_caption_is_true_of_its_frames() {
    let configs = common::shipped_configs();
    assert!(configs.len() >= 6, "{configs:?}");
    for path in configs {
        let plan = lunacam::config::load_plan(&path).unwrap();
        let d = demo(&plan, &AtomicBool::new(false)).unwrap();
        assert!(!d.captions.is_empty(), "{}", path.display());
        // figure8.svg stays small enough to open and to mail (issue #14: at most 1 MB)
        assert!(
            d.figure8_svg.len() <= 1_000_000,
            "{}: figure8.svg is {} bytes",
            path.display(),
            d.figure8_svg.len()
        );
        let mut bands = 0;
        for c in &d.captions {
            assert!(
                c.holds(),
                "{}: {} says \"{}\", which its data do not bear out",
                path.display(),
                c.place,
                c.text
            );
            if let Claim::Band { value, .. } = &c.claim {
                bands += 1;
                // the lecture's sentences only where they are true
                if c.text.starts_with("plateau") {
                    let (lo, hi) = value
                        .iter()
                        .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(*v), b.max(*v)));
                    assert!(hi - lo <= 1e-6 * hi, "{}: {}", path.display(), c.text);
                }
            }
        }
        assert!(bands >= 1, "{}", path.display());
        // every GIF frame and every Figure 8 view has its caption
        let views = d.captions.len() - bands;
        assert_eq!(views, d.gif_frames + 6, "{}", path.display());
    }
}

/// The curve figure's regime legend (curve.png, curve.svg) says what the curve does in each
/// band; on every shipped config each label is true of the frames the figure draws (the
/// frames `run` keeps for its plots), and the lecture's names appear only where they hold.
#[test]
fn curve_band_labels_are_true_of_the_curve() {
    use lunacam::camera::Regime;
    use lunacam::pipeline::sequence::run_frames;
    use lunacam::trajectory::TrajectoryError;
    let configs = common::shipped_configs();
    assert!(configs.len() >= 6, "{configs:?}");
    for path in configs {
        let plan = lunacam::config::load_plan(&path).unwrap();
        let stride = plan
            .frames
            .count
            .div_ceil(lunacam::commands::run::PLOT_POINTS)
            .max(1);
        let (mut d, mut t, mut v, mut reg) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        run_frames::<TrajectoryError>(&plan, &AtomicBool::new(false), |r| {
            if r.frame % stride == 0 || r.frame + 1 == plan.frames.count {
                d.push(r.distance_m);
                t.push(r.time_s);
                v.push(r.pixel.value);
                reg.push(r.regime);
            }
            Ok(())
        })
        .unwrap();
        let p = lunacam::output::plot::CurvePlot {
            title: String::new(),
            subtitle: String::new(),
            distance_m: &d,
            time_s: &t,
            value: &v,
            exact: None,
            regime: &reg,
            radius_m: plan.radius_m,
            plateau_end_distance_m: f64::NAN,
            falloff_start_distance_m: f64::NAN,
            value_label: String::new(),
            secondary: None,
            altitude_axis: false,
            plateau_inset: false,
            sensor: None,
        };
        let words = lunacam::output::plot::curve_band_words(&p);
        let present: Vec<Regime> = {
            let mut r = reg.clone();
            r.sort();
            r.dedup();
            r
        };
        assert_eq!(
            words.iter().map(|w| w.regime).collect::<Vec<_>>(),
            present,
            "{}: one label per regime with frames",
            path.display()
        );
        for w in &words {
            // the band's points, selected here from the frames themselves
            let (bd, bv): (Vec<f64>, Vec<f64>) = d
                .iter()
                .zip(&v)
                .zip(&reg)
                .filter(|(_, g)| **g == w.regime)
                .map(|((d, v), _)| (*d, *v))
                .unzip();
            let label = w.legend();
            assert!(
                w.trend.holds(&bd, &bv),
                "{}: curve.png's legend says \"{label}\", which its frames do not bear out",
                path.display()
            );
            let (lo, hi) = bv
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(*x), b.max(*x)));
            if label.starts_with("plateau") {
                assert!(hi - lo <= 1e-6 * hi, "{}: {label}", path.display());
            }
            if label.starts_with("falloff") || label.contains("1/d²") {
                // v·d² constant to 5 %
                let c: Vec<f64> = bd.iter().zip(&bv).map(|(d, v)| v * d * d).collect();
                let (a, b) = c
                    .iter()
                    .fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(*x), b.max(*x)));
                assert!(b - a <= 0.05 * b, "{}: {label}", path.display());
            }
            if label.contains("rises") {
                assert!(bv[bv.len() - 1] > bv[0], "{}: {label}", path.display());
            }
        }
    }
}
