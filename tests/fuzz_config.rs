//! Fuzzing the configuration loader and validation with proptest: arbitrary TOML documents
//! built from lunacam's keys and hostile values (NaN, ±inf, 0, negatives, huge, tiny, wrong
//! types, unknown keys, missing tables), plus arbitrary byte strings. For every input:
//! no panic, no hang; and every *accepted* config yields finite, non-negative pixel values on
//! its first and last frames (no accepted config later produces a NaN).
//!
//! `LUNACAM_FUZZ_CASES=N` sets the number of generated documents (default 1500); the count
//! tried is printed (`--nocapture`) for docs/reliability.md.

use lunacam::config::parse_plan;
use lunacam::pipeline::sequence::PixelEvaluator;
use proptest::prelude::*;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

mod common;
use common::{shipped_configs, ConfigBuilder};

static TRIED: AtomicU64 = AtomicU64::new(0);
static ACCEPTED: AtomicU64 = AtomicU64::new(0);

fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("0.0".to_string()),
        Just("-1.0".to_string()),
        Just("1e308".to_string()),
        Just("1e-308".to_string()),
        Just("5e-324".to_string()),
        Just("\"12\"".to_string()),
        Just("[1, 2]".to_string()),
        Just("true".to_string()),
        (-1e12f64..1e12).prop_map(|v| format!("{v:e}")),
        (-30i32..30).prop_map(|e| format!("1e{e}")),
        (0.0f64..1.0).prop_map(|v| format!("{v}")),
        (-5i64..5_000_000).prop_map(|v| format!("{v}")),
    ]
}

fn word(options: &'static [&'static str]) -> impl Strategy<Value = String> {
    prop_oneof![
        proptest::sample::select(options).prop_map(|s| format!("\"{s}\"")),
        "[a-z\\-]{0,12}".prop_map(|s| format!("\"{s}\"")),
        number(),
    ]
}

/// A key = value line, drawn from a table's known keys (mostly) or a random key.
fn line(
    keys: &'static [&'static str],
    words: &'static [(&'static str, &'static [&'static str])],
) -> impl Strategy<Value = String> {
    let known = proptest::sample::select(keys).prop_flat_map(move |k| {
        let w = words.iter().find(|(wk, _)| *wk == k).map(|(_, o)| *o);
        let value: BoxedStrategy<String> = match w {
            Some(o) => word(o).boxed(),
            None if k == "resolution" => prop_oneof![
                (0i64..8, 0i64..8).prop_map(|(a, b)| format!("[{a}, {b}]")),
                Just("[1, 1]".to_string()),
                Just("[101, 101]".to_string()),
                number()
            ]
            .boxed(),
            None => number().boxed(),
        };
        value.prop_map(move |v| format!("{k} = {v}"))
    });
    prop_oneof![9 => known, 1 => ("[a-z_]{1,10}", number()).prop_map(|(k, v)| format!("{k} = {v}"))]
}

fn table(
    name: &'static str,
    keys: &'static [&'static str],
    words: &'static [(&'static str, &'static [&'static str])],
) -> impl Strategy<Value = String> {
    proptest::collection::vec(line(keys, words), 0..7)
        .prop_map(move |ls| format!("[{name}]\n{}\n", ls.join("\n")))
}

const SURFACE_WORDS: &[(&str, &[&str])] = &[("model", &["uniform", "lambertian"])];
const CAMERA_WORDS: &[(&str, &[&str])] =
    &[("weighting", &["irradiance", "film-area", "solid-angle"])];
const TRAJ_WORDS: &[(&str, &[&str])] = &[("kind", &["linear", "ballistic"])];
const FRAMES_WORDS: &[(&str, &[&str])] = &[("spacing", &["linear", "log"])];
const INT_WORDS: &[(&str, &[&str])] = &[(
    "method",
    &[
        "auto",
        "exact",
        "adaptive",
        "grid",
        "gauss-legendre",
        "random",
        "stratified",
        "sobol",
    ],
)];

/// A whole document written as text, not through `ConfigBuilder`: on purpose, since it must
/// be able to hold what a TOML editor would never write (a key twice in one table, a random
/// `name` with backslashes, tables in any combination).
fn document() -> impl Strategy<Value = String> {
    (
        prop_oneof![
            Just("name = \"fuzz\"\n".to_string()),
            "name = \"[a-z./\\\\]{0,6}\"\n",
            Just(String::new())
        ],
        proptest::option::weighted(0.95, table("body", &["radius_m"], &[])),
        proptest::option::weighted(
            0.95,
            table(
                "surface",
                &["model", "radiance_w_m2_sr", "albedo"],
                SURFACE_WORDS,
            ),
        ),
        proptest::option::weighted(
            0.5,
            table("sun", &["irradiance_w_m2", "phase_angle_deg"], &[]),
        ),
        proptest::option::weighted(
            0.95,
            table(
                "camera",
                &["focal_length_m", "pixel_pitch_m", "resolution", "weighting"],
                CAMERA_WORDS,
            ),
        ),
        proptest::option::weighted(
            0.95,
            table(
                "trajectory",
                &[
                    "kind",
                    "start_distance_m",
                    "speed_m_s",
                    "gm_m3_s2",
                    "tolerance",
                ],
                TRAJ_WORDS,
            ),
        ),
        proptest::option::weighted(
            0.95,
            table(
                "frames",
                &[
                    "count",
                    "spacing",
                    "start_s",
                    "end_s",
                    "from_distance_m",
                    "to_distance_m",
                ],
                FRAMES_WORDS,
            ),
        ),
        proptest::option::weighted(
            0.4,
            table(
                "integrator",
                &["method", "tolerance", "samples", "replicas", "seed"],
                INT_WORDS,
            ),
        ),
    )
        .prop_map(|(n, a, b, c, d, e, f, g)| {
            let mut s = n;
            for t in [a, b, c, d, e, f, g].into_iter().flatten() {
                s.push_str(&t);
            }
            s
        })
}

/// Validate; if accepted, evaluate the first and last frames (cheaply).
fn exercise(text: &str) {
    TRIED.fetch_add(1, Ordering::Relaxed);
    let Ok(mut plan) = parse_plan(text, Path::new("fuzz.toml")) else {
        return;
    };
    ACCEPTED.fetch_add(1, Ordering::Relaxed);
    // keep sampling budgets small so that the fuzzer stays fast
    plan.integrator.samples = plan.integrator.samples.min(4096);
    let eval = PixelEvaluator::new(&plan);
    let mut traj = lunacam::trajectory::Trajectory::new(&plan.trajectory, plan.radius_m).unwrap();
    for i in [0, plan.frames.count - 1] {
        let v = plan.frames.value(i);
        let d = match plan.frames.range {
            lunacam::config::FrameRange::Time { .. } => traj.distance_at(v).unwrap(),
            lunacam::config::FrameRange::Distance { .. } => v,
        };
        assert!(
            d > plan.radius_m && d.is_finite(),
            "frame {i}: distance {d}\n{text}"
        );
        let p = eval.pixel(&eval.view(d));
        assert!(
            p.value.is_finite() && p.value >= 0.0,
            "frame {i}: value {}\n{text}",
            p.value
        );
        assert!(
            p.error.is_finite() && p.error >= 0.0,
            "frame {i}: error {}\n{text}",
            p.error
        );
    }
}

/// The valid configs of configs/, each mutated at one or two keys: the value replaced by a
/// hostile one, or the key removed. About one in ten stays valid (accepted and evaluated), so
/// the evaluation path is exercised on extreme but accepted values.
fn mutated() -> impl Strategy<Value = String> {
    let bases: Vec<String> = shipped_configs()
        .iter()
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    let edits = proptest::collection::vec(
        (
            any::<prop::sample::Index>(),
            prop_oneof![3 => number().prop_map(Some), 1 => Just(None)],
        ),
        1..3,
    );
    (proptest::sample::select(bases), edits).prop_map(|(base, edits)| {
        let mut config = ConfigBuilder::from_shipped(&base);
        for (idx, value) in edits {
            let keys = config.keys();
            if keys.is_empty() {
                break;
            }
            let key = &keys[idx.index(keys.len())];
            config = match value {
                Some(v) => config.set(key, &v),
                None => config.remove(key),
            };
        }
        config.text()
    })
}

fn cases() -> u32 {
    std::env::var("LUNACAM_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1500)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn generated_documents_never_panic_and_accepted_ones_give_finite_values(doc in document()) {
        exercise(&doc);
    }

    #[test]
    fn mutated_valid_configs_never_panic_and_accepted_ones_give_finite_values(doc in mutated()) {
        exercise(&doc);
    }

    #[test]
    fn arbitrary_text_never_panics(text in "(?s).{0,400}") {
        exercise(&text);
    }
}

#[test]
fn zz_report_the_number_of_inputs_tried() {
    // Runs after the property tests when the harness is single-threaded; the figure is
    // informational (docs/reliability.md), the assertions are in the properties above.
    println!(
        "fuzz: {} inputs tried so far in this process, {} accepted and evaluated",
        TRIED.load(Ordering::Relaxed),
        ACCEPTED.load(Ordering::Relaxed)
    );
}

#[test]
fn a_subnormal_sun_gives_finite_values() {
    // Found by the fuzzer: E = 1e-308 made L_max subnormal, 1/L_max overflowed to inf and
    // inf·0 = NaN in the scaled integrand. The integrators now use the law's shape L/L_max.
    let text = ConfigBuilder::from_shipped("full-moon-from-earth")
        .set("sun.irradiance_w_m2", "1e-308")
        .text();
    assert!(text.contains("irradiance_w_m2 = 1e-308"));
    exercise(&text);
}
