//! `lunacam compare`: the same camera and trajectory with several sunlit surface models, one
//! after the other, every run checked; then compare.csv (one row per frame, a block of columns
//! per model), compare.json (what each model was given and how its checks went) and
//! compare.png/svg.
//!
//! Albedo semantics: by default every model gets the albedo parameter that gives the sphere the
//! configuration's geometric albedo (`AlbedoSemantics::Geometric`), so the models agree on how
//! bright the full Moon is and differ only in how the light is spread over the disk and over
//! phase. `AlbedoSemantics::Parameter` gives every model the configuration's albedo parameter
//! as it stands (then Lommel–Seeliger is 8 times fainter than lunar-Lambert at phase 0).

use crate::camera::regime::Regime;
use crate::config::{line_of, Plan};
use crate::error::ConfigError;
use crate::output::plot::{self, ComparePlot, CompareSeries};
use crate::output::OutputDir;
use crate::pipeline::check::{CheckResult, Checker};
use crate::pipeline::sequence::run_frames;
use crate::scene::surface::Surface;
use anyhow::{Context, Result};
use serde::Serialize;
use std::sync::atomic::AtomicBool;

/// The files compare writes (an existing folder is refused only when it holds one of them).
pub const FILES: [&str; 4] = ["compare.csv", "compare.png", "compare.svg", "compare.json"];

/// compare keeps every frame of every model in memory (for the wide CSV and the figure).
pub const MAX_COMPARE_FRAMES: u64 = 1_000_000;

/// How the configuration's albedo is carried over to the other models.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum AlbedoSemantics {
    /// Every model gets the configured sphere's geometric albedo (its albedo parameter differs).
    Geometric,
    /// Every model gets the configured albedo parameter as it is.
    Parameter,
}

/// One model's run.
#[derive(Debug, Clone, Serialize)]
pub struct ModelRun {
    /// The model's name.
    pub model: String,
    /// The surface it models.
    pub surface: Surface,
    /// Its albedo (NaN where the model has none).
    pub albedo: f64,
    /// Its geometric albedo (NaN where the model has none).
    pub geometric_albedo: f64,
    /// Every check and its outcome.
    pub checks: Vec<CheckResult>,
    /// Whether every check passed.
    pub all_checks_passed: bool,
    /// The centre pixel relative to its first frame at the last plateau frame (the droop).
    pub plateau_end_over_start: Option<f64>,
    #[serde(skip)]
    /// Centre pixel radiance per frame [W m⁻² sr⁻¹].
    pub radiance: Vec<f64>,
    #[serde(skip)]
    /// Integrator error estimate per frame [W m⁻² sr⁻¹].
    pub error: Vec<f64>,
    #[serde(skip)]
    /// Irradiance the whole body delivers at the camera per frame [W m⁻²].
    pub body_irradiance: Vec<f64>,
}

/// What compare did.
#[derive(Debug, Clone, Serialize)]
pub struct CompareReport {
    /// The lunacam version that ran (`CARGO_PKG_VERSION`).
    pub lunacam_version: &'static str,
    /// The configuration's name.
    pub name: String,
    /// Path of the configuration file.
    pub config_file: String,
    /// What the configured albedo means.
    pub albedo_semantics: AlbedoSemantics,
    /// Sun phase angle \[deg\].
    pub phase_angle_deg: f64,
    /// Luminous efficacy [lm W⁻¹], when photometry is enabled.
    pub luminous_efficacy_lm_w: Option<f64>,
    /// Each model's run.
    pub models: Vec<ModelRun>,
    /// Whether every check of every model passed.
    pub all_checks_passed: bool,
    /// Whether the run was interrupted before the last frame.
    pub interrupted: bool,
    #[serde(skip)]
    frames: Frames,
}

#[derive(Debug, Clone, Default)]
struct Frames {
    time_s: Vec<f64>,
    distance_m: Vec<f64>,
    angular_radius_rad: Vec<f64>,
    regime: Vec<Regime>,
}

fn config_error(plan: &Plan, key: &str, message: String) -> ConfigError {
    ConfigError {
        file: plan.source.clone(),
        line: line_of(plan, key),
        key: key.to_string(),
        message,
    }
}

/// The surfaces to compare, refused (as bad input) before any work when they cannot be.
pub fn surfaces(
    plan: &Plan,
    models: &[String],
    semantics: AlbedoSemantics,
) -> Result<Vec<Surface>, ConfigError> {
    let Some(sun) = plan.sun else {
        return Err(config_error(
            plan,
            "surface.model",
            format!(
                "compare needs a sunlit configuration (a [sun] table and a model among {}); surface model `{}` is self-luminous",
                Surface::SUNLIT_NAMES.join(", "),
                plan.surface.name()
            ),
        ));
    };
    if plan.frames.count > MAX_COMPARE_FRAMES {
        return Err(config_error(
            plan,
            "frames.count",
            format!(
                "compare keeps every frame of every model in memory and takes at most {MAX_COMPARE_FRAMES} frames; got {} (use `lunacam run` per model for longer runs)",
                plan.frames.count
            ),
        ));
    }
    let albedo = plan.surface.albedo().expect("a sunlit surface");
    let p = plan.surface.geometric_albedo().expect("a sunlit surface");
    let mut out: Vec<Surface> = Vec::new();
    for m in models {
        let law =
            Surface::sunlit(m, 1.0, sun.irradiance_w_m2, sun.phase_angle_deg).ok_or_else(|| {
                config_error(
                    plan,
                    "surface.model",
                    format!(
                        "compare takes sunlit models only; unknown model {m:?}, allowed: {}",
                        Surface::SUNLIT_NAMES.join(", ")
                    ),
                )
            })?;
        if out.iter().any(|s| s.name() == law.name()) {
            continue;
        }
        let a = match semantics {
            AlbedoSemantics::Parameter => albedo,
            AlbedoSemantics::Geometric => {
                let f = law.geometric_albedo_factor().expect("sunlit");
                let a = p / f;
                if a > 1.0 {
                    // name the key the configuration wrote
                    let given_geometric = plan
                        .source_text
                        .parse::<toml::Table>()
                        .ok()
                        .and_then(|t| t.get("surface")?.get("geometric_albedo").cloned())
                        .is_some();
                    let key = if given_geometric {
                        "surface.geometric_albedo"
                    } else {
                        "surface.albedo"
                    };
                    return Err(config_error(
                        plan,
                        key,
                        format!(
                            "model `{m}` reaches at most geometric albedo {f:.4} (albedo 1), below this configuration's {p:.4}; allowed for every compared model: geometric albedo in [0, {f:.4}]; lower `{key}`, or pass --albedo parameter to give every model the same albedo parameter"
                        ),
                    ));
                }
                a
            }
        };
        out.push(law.with_albedo(a));
    }
    Ok(out)
}

/// Run every surface on the plan's camera and trajectory; with `out`, write the results there.
pub fn compare(
    plan: &Plan,
    surfaces: &[Surface],
    semantics: AlbedoSemantics,
    out: Option<&OutputDir>,
    cancel: &AtomicBool,
) -> Result<CompareReport> {
    let hidden = indicatif::ProgressBar::hidden();
    compare_with_progress(plan, surfaces, semantics, out, cancel, &hidden)
}

/// [`compare`], advancing `bar` by one per frame of each model.
pub fn compare_with_progress(
    plan: &Plan,
    surfaces: &[Surface],
    semantics: AlbedoSemantics,
    out: Option<&OutputDir>,
    cancel: &AtomicBool,
    bar: &indicatif::ProgressBar,
) -> Result<CompareReport> {
    bar.set_length(plan.frames.count * surfaces.len() as u64);
    let mut frames = Frames::default();
    let mut models = Vec::new();
    let mut interrupted = false;
    for (k, surface) in surfaces.iter().enumerate() {
        let mut p = plan.clone();
        p.surface = *surface;
        let mut checker = Checker::new(&p);
        let mut run = ModelRun {
            model: surface.name().to_string(),
            surface: *surface,
            albedo: surface.albedo().unwrap_or(f64::NAN),
            geometric_albedo: surface.geometric_albedo().unwrap_or(f64::NAN),
            checks: Vec::new(),
            all_checks_passed: false,
            plateau_end_over_start: None,
            radiance: Vec::new(),
            error: Vec::new(),
            body_irradiance: Vec::new(),
        };
        let mut plateau = None;
        bar.set_message(surface.name().to_string());
        let stats = run_frames::<anyhow::Error>(&p, cancel, |r| {
            bar.inc(1);
            checker.observe(r);
            if k == 0 {
                frames.time_s.push(r.time_s);
                frames.distance_m.push(r.distance_m);
                frames.angular_radius_rad.push(r.angular_radius_rad);
                frames.regime.push(r.regime);
            }
            if r.regime == Regime::Plateau {
                let (first, _) = plateau.get_or_insert((r.pixel.value, r.pixel.value));
                plateau = Some((*first, r.pixel.value));
            }
            run.radiance.push(r.pixel.value);
            run.error.push(r.pixel.error);
            run.body_irradiance.push(r.body_irradiance.value);
            Ok(())
        })?;
        run.checks = checker.finish();
        run.all_checks_passed = run.checks.iter().all(|c| c.passed) && !stats.interrupted;
        run.plateau_end_over_start = plateau.filter(|p| p.0 > 0.0).map(|(a, b)| b / a);
        models.push(run);
        if stats.interrupted {
            interrupted = true;
            break;
        }
    }
    let report = CompareReport {
        lunacam_version: env!("CARGO_PKG_VERSION"),
        name: plan.name.clone(),
        config_file: plan.source.display().to_string(),
        albedo_semantics: semantics,
        phase_angle_deg: plan.sun.map_or(f64::NAN, |s| s.phase_angle_deg),
        luminous_efficacy_lm_w: plan.photometry.map(|p| p.luminous_efficacy_lm_w),
        all_checks_passed: !interrupted && models.iter().all(|m| m.all_checks_passed),
        models,
        interrupted,
        frames,
    };
    if let (Some(o), false) = (out, report.interrupted) {
        write_csv(&report, o)?;
        write_plots(plan, &report, o)?;
        o.write(
            "compare.json",
            serde_json::to_string_pretty(&report)?.as_bytes(),
        )?;
    }
    Ok(report)
}

/// A model's name as a column-name prefix: an identifier of `[a-z0-9_]` (numpy and pandas
/// mangle or reject hyphens).
pub fn column_name(model: &str) -> String {
    model
        .chars()
        .map(|c| match c.to_ascii_lowercase() {
            c @ ('a'..='z' | '0'..='9') => c,
            _ => '_',
        })
        .collect()
}

/// compare.csv: the frame columns of curve.csv, then per model `<model>_radiance_w_m2_sr`,
/// `<model>_error_estimate_w_m2_sr`, `<model>_body_irradiance_w_m2` and, with photometry,
/// `<model>_luminance_cd_m2`, `<model>_body_illuminance_lux`.
fn write_csv(r: &CompareReport, out: &OutputDir) -> Result<()> {
    use crate::output::csv::{table_bytes, Cell};
    let mut header: Vec<String> = [
        "frame",
        "time_s",
        "distance_m",
        "angular_radius_rad",
        "regime",
    ]
    .map(String::from)
    .to_vec();
    for m in &r.models {
        // column names are identifiers ([a-z0-9_]): `lommel-seeliger` → `lommel_seeliger`
        let n = &column_name(&m.model);
        header.extend([
            format!("{n}_radiance_w_m2_sr"),
            format!("{n}_error_estimate_w_m2_sr"),
            format!("{n}_body_irradiance_w_m2"),
        ]);
        if r.luminous_efficacy_lm_w.is_some() {
            header.extend([
                format!("{n}_luminance_cd_m2"),
                format!("{n}_body_illuminance_lux"),
            ]);
        }
    }
    let fr = &r.frames;
    let n = r
        .models
        .iter()
        .map(|m| m.radiance.len())
        .fold(fr.distance_m.len(), usize::min);
    let rows = (0..n).map(|i| {
        let mut row: Vec<Cell> = vec![
            (i as u64).into(),
            fr.time_s[i].into(),
            fr.distance_m[i].into(),
            fr.angular_radius_rad[i].into(),
            fr.regime[i].as_str().into(),
        ];
        for m in &r.models {
            row.extend([m.radiance[i], m.error[i], m.body_irradiance[i]].map(Cell::from));
            if let Some(k) = r.luminous_efficacy_lm_w {
                row.extend([k * m.radiance[i], k * m.body_irradiance[i]].map(Cell::from));
            }
        }
        row
    });
    out.write(
        "compare.csv",
        &table_bytes(&header, rows).context("writing compare.csv")?,
    )?;
    Ok(())
}

fn write_plots(plan: &Plan, r: &CompareReport, out: &OutputDir) -> Result<()> {
    let series = r
        .models
        .iter()
        .map(|m| {
            let beta = match m.surface {
                Surface::LunarLambert { beta, .. } => format!(", β = {beta:.3}"),
                _ => String::new(),
            };
            // the droop, where the plateau starts on a lit sub-camera point (not a half Moon)
            let droop = m
                .plateau_end_over_start
                .filter(|x| (0.2..5.0).contains(x))
                .map(|x| format!("; plateau ends at {x:.3}× its start"))
                .unwrap_or_default();
            CompareSeries {
                label: format!("{} (A = {:.4}{beta}{droop})", m.model, m.albedo),
                value: &m.radiance,
            }
        })
        .collect();
    let same = match r.albedo_semantics {
        AlbedoSemantics::Geometric => format!(
            "same geometric albedo p = {:.4}",
            r.models.first().map_or(f64::NAN, |m| m.geometric_albedo)
        ),
        AlbedoSemantics::Parameter => format!(
            "same albedo parameter A = {}",
            r.models.first().map_or(f64::NAN, |m| m.albedo)
        ),
    };
    let p = ComparePlot {
        title: format!(
            "{}: surface models at phase {}°, {same}",
            plan.name, r.phase_angle_deg
        ),
        subtitle: format!(
            "f = {} mm, pixel pitch = {} µm, R = {} km, {} weighting; one run per model, every check passed: {}",
            plan.camera.focal_length_m * 1e3,
            plan.camera.pixel_pitch_m * 1e6,
            plan.radius_m / 1e3,
            plan.camera.weighting.as_str(),
            if r.all_checks_passed { "yes" } else { "NO" }
        ),
        distance_m: &r.frames.distance_m,
        regime: &r.frames.regime,
        series,
        radius_m: plan.radius_m,
        plateau_end_distance_m: crate::camera::regime::plateau_end_distance(
            plan.radius_m,
            plan.camera.half_pitch(),
        ),
        falloff_start_distance_m: crate::camera::regime::falloff_start_distance(
            plan.radius_m,
            plan.camera.half_pitch(),
        ),
        value_label: "centre-pixel radiance [W m⁻² sr⁻¹]".into(),
        secondary: r
            .luminous_efficacy_lm_w
            .map(|k| ("luminance [cd m⁻²]".to_string(), k)),
    };
    out.write("compare.png", &plot::compare_png(&p, 1600, 1000)?)?;
    out.write("compare.svg", plot::compare_svg(&p, 1600, 1000)?.as_bytes())?;
    Ok(())
}

/// The terminal summary of a comparison.
pub fn summary(r: &CompareReport, written: Option<&std::path::Path>) -> String {
    let mut s = format!(
        "lunacam {} — compare {} (phase {}°, albedo semantics: {})\n",
        r.lunacam_version,
        r.name,
        r.phase_angle_deg,
        match r.albedo_semantics {
            AlbedoSemantics::Geometric => "same geometric albedo",
            AlbedoSemantics::Parameter => "same albedo parameter",
        }
    );
    for m in &r.models {
        let failed: Vec<&str> = m
            .checks
            .iter()
            .filter(|c| !c.passed)
            .map(|c| c.name.as_str())
            .collect();
        let last = m.radiance.len().checked_sub(1);
        let body = last.map_or(f64::NAN, |i| m.body_irradiance[i]);
        s.push_str(&format!(
            "  {:<16} A = {:<8.4} p = {:<7.4} plateau end/start {}  last frame: pixel {:.5e} W m⁻² sr⁻¹, body {:.5e} W m⁻²{}  checks {}\n",
            m.model,
            m.albedo,
            m.geometric_albedo,
            m.plateau_end_over_start
                .map_or("—".to_string(), |x| format!("{x:.4}")),
            last.map_or(f64::NAN, |i| m.radiance[i]),
            body,
            r.luminous_efficacy_lm_w
                .map(|k| format!(" ({:.5e} lx)", k * body))
                .unwrap_or_default(),
            if failed.is_empty() {
                "pass".to_string()
            } else {
                format!("FAIL ({})", failed.join(", "))
            }
        ));
    }
    if r.interrupted {
        s.push_str("  INTERRUPTED: not every model was computed\n");
    }
    if let Some(w) = written {
        s.push_str(&format!(
            "  wrote     {}/ (compare.csv, compare.png, compare.svg, compare.json)\n",
            w.display()
        ));
    }
    s
}

/// `lunacam compare`: run the same camera and trajectory with several sunlit surface models
/// and write `outputs/<name>-compare/` (compare.csv, compare.png, compare.svg, compare.json).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A sunlit TOML configuration, e.g. configs/full-moon-lambert.toml
    pub config: std::path::PathBuf,
    /// Comma-separated sunlit models
    #[arg(long, value_delimiter = ',', required = true,
          value_parser = clap::builder::PossibleValuesParser::new(Surface::SUNLIT_NAMES))]
    pub models: Vec<String>,
    /// `geometric`: every model gets the configuration's geometric albedo (its albedo
    /// parameter differs); `parameter`: every model gets the configured albedo parameter
    #[arg(long, value_enum, default_value = "geometric")]
    pub albedo: AlbedoSemantics,
    /// Write here instead of `outputs/<name>-compare/`
    #[arg(long, value_name = "DIR")]
    pub out: Option<std::path::PathBuf>,
    /// Replace the files lunacam writes in an existing output folder
    #[arg(long)]
    pub force: bool,
    /// Print nothing but errors
    #[arg(long, short)]
    pub quiet: bool,
}

/// Run the command; the exit code on success (0, or 1 when a check failed).
pub fn execute(args: Args) -> Result<i32> {
    let plan = crate::config::load_plan(&args.config)?;
    let surfaces = surfaces(&plan, &args.models, args.albedo)?;
    let target = args
        .out
        .unwrap_or_else(|| std::path::Path::new("outputs").join(format!("{}-compare", plan.name)));
    let dir = OutputDir::prepare(&target, "compare", args.force, false, &FILES)?;
    let cancel = super::cancel_flag();
    let bar = crate::output::term::progress(0, "frames", !args.quiet);
    let report = compare_with_progress(&plan, &surfaces, args.albedo, Some(&dir), &cancel, &bar)?;
    bar.finish_and_clear();
    if report.interrupted {
        dir.abandon();
        return Err(super::interrupted(format!(
            "interrupted; nothing was written and the previous results in {} are untouched",
            target.display()
        )));
    }
    let written = dir.commit()?;
    if !args.quiet {
        crate::output::term::print(&summary(&report, Some(&written)))?;
    }
    Ok(super::verdict(report.all_checks_passed))
}
