//! Words follow the scene: the demo on every shipped config, every caption it shows checked
//! against the data it describes (the curve points of its band, or its view's distance and
//! sub-pixel values).

use lunacam::commands::demo::{demo, Claim};
use std::sync::atomic::AtomicBool;

mod common;

#[test]
fn every_demo_caption_is_true_of_its_frames() {
    let mut configs: Vec<_> = std::fs::read_dir(common::root().join("configs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    configs.sort();
    assert!(configs.len() >= 6, "{configs:?}");
    for path in configs {
        let plan = lunacam::config::load_plan(&path).unwrap();
        let d = demo(&plan, &AtomicBool::new(false)).unwrap();
        assert!(!d.captions.is_empty(), "{}", path.display());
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
