//! `lunacam convergence`: error against run time for every way of integrating the pixel
//! footprint, on one representative frame of each regime of the configured scene.
//!
//! For each (regime, method, budget) point: the wall time per frame (median of repeats,
//! repeated until the total is long enough to time reliably), the absolute and relative
//! error against an independent reference, and the integrator's own error estimate.
//!
//! The reference shares no integration code with the methods studied: for a uniform emitter
//! PHYSICS.md's closed forms in double-double (accurate to 1e-31·(1 + (f/a)²)); otherwise
//! the checks' Cartesian iterated Gauss–Legendre rule ([`crate::pipeline::check::reference`]),
//! whose 20- vs 30-node difference is its confirmed accuracy. "Time to 1e-12" is reported
//! only where that accuracy is below 1e-13.

use crate::camera::regime::{Regime, SphereView};
use crate::config::Plan;
use crate::integrate::footprint::PixelValue;
use crate::integrate::method::{IntegratorMethod, IntegratorPlan, Sampler};
use crate::output::plot::{ConvergencePanel, ConvergenceSeries};
use crate::pipeline::evaluator::PixelEvaluator;
use serde::Serialize;
use std::time::Instant;

/// One measured point of the study.
#[derive(Debug, Clone, Serialize)]
pub struct ConvergencePoint {
    /// The regime of the frame.
    pub regime: Regime,
    /// The integrator method.
    pub method: String,
    /// The tolerance asked for (`adaptive`; none for the other methods).
    pub tolerance: Option<f64>,
    /// The sample budget asked for (sampling methods; none for `adaptive` and `exact`).
    pub samples: Option<u64>,
    /// Radiance evaluations actually spent (rays for sampling methods).
    pub evaluations: u64,
    /// Wall time of one computation of the pixel \[s\] (from `time_per_call`).
    pub wall_s: f64,
    /// Absolute error against the reference [W m⁻² sr⁻¹].
    pub abs_error: f64,
    /// Error relative to the reference.
    pub rel_error: f64,
    /// The method's own error estimate [W m⁻² sr⁻¹].
    pub error_estimate: f64,
}

/// The frame chosen for a regime and its reference value.
#[derive(Debug, Clone, Serialize)]
pub struct RegimeFrame {
    /// The regime.
    pub regime: Regime,
    /// Index in the configured frames, or None when no configured frame is in this regime
    /// (a synthetic distance in the regime is used then).
    pub frame: Option<u64>,
    /// Camera distance from the body's centre \[m\].
    pub distance_m: f64,
    /// ρ/a at this frame.
    pub rho_over_a: f64,
    /// Reference radiance [W m⁻² sr⁻¹].
    pub reference: f64,
    /// How the reference was computed.
    pub reference_method: String,
    /// Agreement of the reference with the adaptive quadrature at tolerance 1e-14 (relative).
    pub reference_confirmation: f64,
    /// The reference's own confirmed accuracy (relative): the double-double rounding bound,
    /// or the quadrature reference's 20- vs 30-node difference + 16ε.
    pub reference_accuracy: f64,
}

/// Below this confirmed reference accuracy the table reports the time to 1e-12.
pub const REFERENCE_FOR_1E12: f64 = 1e-13;

/// Options of the study.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// Largest sample budget: 2^max_log2_samples.
    pub max_log2_samples: u32,
    /// Least total time spent timing each point \[s\].
    pub min_time_s: f64,
    /// Independent replicas of each sampling point.
    pub replicas: u32,
    /// Seed of the sampling methods.
    pub seed: u64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            max_log2_samples: 24,
            min_time_s: 0.05,
            replicas: 16,
            seed: 1,
        }
    }
}

/// Median wall time of one call of `f`, repeating until `min_total` seconds have passed.
pub fn time_per_call<T>(mut f: impl FnMut() -> T, min_total: f64) -> (f64, T) {
    let t0 = Instant::now();
    let mut out = f();
    let first = t0.elapsed().as_secs_f64();
    // batch calls so that one timed batch lasts ≥ 1 ms
    let batch = ((1e-3 / first.max(1e-9)).ceil() as usize).clamp(1, 1_000_000);
    let mut per_call = vec![first];
    let start = Instant::now();
    while (start.elapsed().as_secs_f64() < min_total || per_call.len() < 3) && per_call.len() < 1000
    {
        if crate::cancel::requested() {
            break; // a stop: the caller reports the interruption
        }
        let t = Instant::now();
        for _ in 0..batch {
            out = std::hint::black_box(f());
        }
        per_call.push(t.elapsed().as_secs_f64() / batch as f64);
        if first > min_total && per_call.len() >= 3 {
            break;
        }
    }
    per_call.sort_by(f64::total_cmp);
    (per_call[per_call.len() / 2], out)
}

/// ρ/a targets for the representative frames.
fn target_rho_over_a(r: Regime) -> f64 {
    match r {
        Regime::Plateau => 3.0,
        Regime::Transition => 1.2,
        Regime::Falloff => 0.3,
    }
}

/// Pick the configured frame of each regime closest (in ln ρ/a) to its target, or a
/// synthetic distance in the regime when no frame falls there.
pub fn representative_frames(
    plan: &Plan,
) -> Result<Vec<(Regime, Option<u64>, f64)>, crate::trajectory::TrajectoryError> {
    let u = plan.camera.half_pitch();
    let mut best: [(f64, Option<u64>, f64); 3] = [(f64::INFINITY, None, 0.0); 3];
    let cancel = std::sync::atomic::AtomicBool::new(false);
    // walk the frames with a closed-form-only copy of the plan (cheap)
    let mut geometry_only = plan.clone();
    geometry_only.surface = crate::scene::surface::Surface::Uniform {
        radiance_w_m2_sr: 1.0,
    };
    geometry_only.integrator.method = IntegratorMethod::Exact;
    crate::pipeline::sequence::run_frames::<crate::trajectory::TrajectoryError>(
        &geometry_only,
        &cancel,
        |r| {
            let k = r.regime as usize;
            let view = SphereView::new(plan.radius_m, r.distance_m);
            let score = ((view.tan_alpha / u) / target_rho_over_a(r.regime))
                .ln()
                .abs();
            if score < best[k].0 {
                best[k] = (score, Some(r.frame), r.distance_m);
            }
            Ok(())
        },
    )?;
    let mut out = Vec::new();
    for (k, regime) in [Regime::Plateau, Regime::Transition, Regime::Falloff]
        .into_iter()
        .enumerate()
    {
        if best[k].1.is_some() {
            out.push((regime, best[k].1, best[k].2));
        } else {
            let rho = target_rho_over_a(regime) * u;
            out.push((
                regime,
                None,
                plan.radius_m * (1.0 + 1.0 / (rho * rho)).sqrt(),
            ));
        }
    }
    Ok(out)
}

/// The whole study.
pub fn study(
    plan: &Plan,
    opt: Options,
) -> Result<(Vec<RegimeFrame>, Vec<ConvergencePoint>), crate::trajectory::TrajectoryError> {
    study_with_progress(plan, opt, &indicatif::ProgressBar::hidden())
}

/// [`study`], advancing `bar` by one per measured point.
pub fn study_with_progress(
    plan: &Plan,
    opt: Options,
    bar: &indicatif::ProgressBar,
) -> Result<(Vec<RegimeFrame>, Vec<ConvergencePoint>), crate::trajectory::TrajectoryError> {
    let per_regime = 1 + 7 + Sampler::ALL.len() as u64 * (opt.max_log2_samples as u64 / 2 + 1);
    bar.set_length(3 * per_regime);
    let eval = PixelEvaluator::new(plan);
    let mut frames = Vec::new();
    let mut points = Vec::new();
    for (regime, frame, d) in representative_frames(plan)? {
        if crate::cancel::requested() {
            break; // a stop: the caller reports the interruption
        }
        bar.set_message(regime.as_str().to_string());
        let view = eval.view(d);
        let fp = eval.footprint(view);
        let u = plan.camera.half_pitch();
        // the reference
        let q = fp.quadrature_value(1e-14).value;
        let (reference, reference_method, accuracy) = match plan.surface.uniform_radiance() {
            Some(l0) => {
                use crate::integrate::dd_reference as dd;
                let w = match plan.camera.weighting {
                    crate::camera::Weighting::Irradiance => dd::RefWeighting::Irradiance,
                    crate::camera::Weighting::FilmArea => dd::RefWeighting::FilmArea,
                    crate::camera::Weighting::SolidAngle => dd::RefWeighting::SolidAngle,
                };
                let c = dd::uniform_coverage(w, u, &dd::RefView::new(plan.radius_m, d));
                (
                    l0 * c.to_f64(),
                    "closed form in double-double".to_string(),
                    1e-31 * (1.0 + 1.0 / (u * u)) + f64::EPSILON / 2.0,
                )
            }
            None => {
                let r = crate::pipeline::check::reference::pixel_value(
                    &crate::pipeline::check::reference::Problem {
                        view,
                        rect: fp.rect,
                        weighting: fp.weighting,
                        surface: fp.surface,
                        sun: fp.sun,
                    },
                );
                (
                    r.value,
                    "Cartesian iterated Gauss–Legendre (checks' reference)".to_string(),
                    r.error / r.value.abs().max(f64::MIN_POSITIVE),
                )
            }
        };
        let confirmation = rel(q, reference);
        frames.push(RegimeFrame {
            regime,
            frame,
            distance_m: d,
            rho_over_a: view.tan_alpha / u,
            reference,
            reference_method,
            reference_confirmation: confirmation,
            reference_accuracy: accuracy,
        });
        let mut record = |method: &str,
                          tolerance: Option<f64>,
                          samples: Option<u64>,
                          wall: f64,
                          v: PixelValue| {
            bar.inc(1);
            points.push(ConvergencePoint {
                regime,
                method: method.to_string(),
                tolerance,
                samples,
                evaluations: v.evaluations,
                wall_s: wall,
                abs_error: (v.value - reference).abs(),
                rel_error: rel(v.value, reference),
                error_estimate: v.error,
            });
        };
        // every point through the one dispatch, with its own budget
        let at = |method, tolerance, samples, replicas| IntegratorPlan {
            method,
            tolerance,
            samples,
            replicas,
            seed: opt.seed,
        };
        if eval.exact(&view).is_some() {
            let it = at(IntegratorMethod::Exact, 0.0, 0, 1);
            let (w, v) =
                time_per_call(|| it.pixel_value(&fp, || eval.exact(&view)), opt.min_time_s);
            record(it.method.as_str(), None, None, w, v);
        }
        for k in 1..=7 {
            let tol = 10f64.powi(-2 * k);
            let it = at(IntegratorMethod::Adaptive, tol, 0, 1);
            let (w, v) = time_per_call(|| it.pixel_value(&fp, || None), opt.min_time_s);
            record(it.method.as_str(), Some(tol), None, w, v);
        }
        for s in Sampler::ALL {
            for l in (0..=opt.max_log2_samples).step_by(2) {
                if crate::cancel::requested() {
                    break;
                }
                let budget = 1u64 << l;
                let replicas = if s.is_random() {
                    opt.replicas.min(budget.max(2) as u32).max(2)
                } else {
                    1
                };
                let it = at(IntegratorMethod::Sampled(s), 0.0, budget, replicas);
                let (w, v) = time_per_call(|| it.pixel_value(&fp, || None), opt.min_time_s);
                record(s.as_str(), None, Some(budget), w, v);
            }
        }
    }
    Ok((frames, points))
}

fn rel(v: f64, reference: f64) -> f64 {
    if reference != 0.0 {
        (v - reference).abs() / reference.abs()
    } else {
        v.abs()
    }
}

/// The theoretical slope of relative error against time drawn as a guide.
pub fn guide_slope(method: &str) -> Option<f64> {
    match method {
        "random" => Some(-0.5),
        "stratified" => Some(-0.75),
        "sobol" => Some(-1.0),
        _ => None,
    }
}

/// Least-squares slope of ln(rel_error) against ln(wall_s) over the points with a usable
/// error (above 1e-15, so rounding-limited points do not flatten the fit) and, for sampling
/// methods, at least 1024 samples (below that, fixed per-call costs, not samples, set the
/// time and the slope against time says nothing about the method).
pub fn fitted_slope(points: &[&ConvergencePoint]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.method == "adaptive" || p.evaluations >= 1024)
        .filter(|p| p.rel_error > 1e-15 && p.wall_s > 0.0 && p.rel_error.is_finite())
        .map(|p| (p.wall_s.ln(), p.rel_error.ln()))
        .collect();
    if pts.len() < 3 {
        return None;
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// Time from which a method stays at or below relative error `target`: the cheapest point
/// such that every costlier point of the ladder is also within the target (a lucky
/// single-seed point of a noisy method does not count as reaching it).
pub fn time_to_reach(points: &[&ConvergencePoint], target: f64) -> Option<f64> {
    let mut pts: Vec<(f64, f64)> = points.iter().map(|p| (p.wall_s, p.rel_error)).collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut reached = None;
    for &(w, e) in pts.iter().rev() {
        if e <= target {
            reached = Some(w);
        } else {
            break;
        }
    }
    reached
}

/// Methods in plot order.
pub fn methods(points: &[ConvergencePoint]) -> Vec<String> {
    let mut m: Vec<String> = Vec::new();
    for p in points {
        if !m.contains(&p.method) {
            m.push(p.method.clone());
        }
    }
    m
}

/// convergence.csv
pub fn csv(points: &[ConvergencePoint]) -> std::io::Result<Vec<u8>> {
    use crate::output::csv::{table_bytes, Cell};
    let header = [
        "regime",
        "method",
        "tolerance",
        "samples",
        "evaluations",
        "wall_s",
        "abs_error",
        "rel_error",
        "error_estimate",
    ];
    let rows = points.iter().map(|p| {
        vec![
            p.regime.as_str().into(),
            p.method.clone().into(),
            p.tolerance.map_or(Cell::Empty, Cell::F64),
            p.samples.map_or(Cell::Empty, Cell::U64),
            p.evaluations.into(),
            p.wall_s.into(),
            p.abs_error.into(),
            p.rel_error.into(),
            Cell::F64(p.error_estimate),
        ]
    });
    table_bytes(&header, rows)
}

/// The plot panels.
pub fn panels(points: &[ConvergencePoint]) -> Vec<ConvergencePanel> {
    let mut out = Vec::new();
    for regime in [Regime::Plateau, Regime::Transition, Regime::Falloff] {
        let mut series = Vec::new();
        for m in methods(points) {
            let pts: Vec<_> = points
                .iter()
                .filter(|p| p.regime == regime && p.method == m)
                .collect();
            if pts.is_empty() {
                continue;
            }
            series.push(ConvergenceSeries {
                method: m.clone(),
                wall_s: pts.iter().map(|p| p.wall_s).collect(),
                rel_error: pts.iter().map(|p| p.rel_error).collect(),
                guide_slope: guide_slope(&m),
            });
        }
        out.push(ConvergencePanel {
            regime: regime.as_str().to_string(),
            series,
        });
    }
    out
}

/// The printed table: per method and regime, the fitted slope and the time to 1e-3, 1e-6,
/// 1e-12.
pub fn table(frames: &[RegimeFrame], points: &[ConvergencePoint]) -> String {
    let mut s = String::new();
    for f in frames {
        s.push_str(&format!(
            "{:<10} {} at d = {:.6e} m (ρ/a = {:.3}); reference {} = {:.15e}, confirmed accurate to {:.1e} relative (adaptive at 1e-14 agrees to {:.1e})\n",
            f.regime.as_str(),
            f.frame.map_or("synthetic frame".to_string(), |i| format!("frame {i}")),
            f.distance_m,
            f.rho_over_a,
            f.reference_method,
            f.reference,
            f.reference_accuracy,
            f.reference_confirmation
        ));
    }
    s.push_str("\n| regime | method | fitted slope | time to 1e-3 | time to 1e-6 | time to 1e-12 |\n|---|---|---|---|---|---|\n");
    let fmt = |t: Option<f64>| t.map_or("not reached".to_string(), |t| format!("{t:.2e} s"));
    for regime in [Regime::Plateau, Regime::Transition, Regime::Falloff] {
        for m in methods(points) {
            let pts: Vec<_> = points
                .iter()
                .filter(|p| p.regime == regime && p.method == m)
                .collect();
            if pts.is_empty() {
                continue;
            }
            let slope = fitted_slope(&pts).map_or("—".to_string(), |v| format!("{v:.2}"));
            let accuracy = frames
                .iter()
                .find(|f| f.regime == regime)
                .map_or(f64::INFINITY, |f| f.reference_accuracy);
            let to_1e12 = if accuracy < REFERENCE_FOR_1E12 {
                fmt(time_to_reach(&pts, 1e-12))
            } else {
                format!("— (reference only to {accuracy:.0e})")
            };
            s.push_str(&format!(
                "| {} | {} | {} | {} | {} | {} |\n",
                regime.as_str(),
                m,
                slope,
                fmt(time_to_reach(&pts, 1e-3)),
                fmt(time_to_reach(&pts, 1e-6)),
                to_1e12
            ));
        }
    }
    s
}

/// `lunacam convergence`: error against run time — every integrator over a ladder of budgets
/// on one representative frame per regime → convergence.csv, convergence.png/.svg,
/// convergence.md, and a printed table.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The TOML configuration, e.g. configs/full-moon-lambert.toml
    pub config: std::path::PathBuf,
    /// Write here instead of `outputs/<name>/`
    #[arg(long, value_name = "DIR")]
    pub out: Option<std::path::PathBuf>,
    /// Replace the files lunacam writes in an existing output folder
    #[arg(long)]
    pub force: bool,
    /// Largest sample budget as a power of two (the ladder is 1, 4, 16, … 2^N)
    #[arg(long, default_value_t = 24, value_parser = clap::value_parser!(u32).range(0..=30))]
    pub max_log2_samples: u32,
    /// Least time spent timing each point \[s\], 0 to 60
    #[arg(long, default_value_t = 0.05, value_parser = super::seconds_in_range::<60>)]
    pub min_time: f64,
    /// Print nothing but errors
    #[arg(long, short)]
    pub quiet: bool,
}

/// Run the command; the exit code on success (0).
pub fn execute(args: Args) -> anyhow::Result<i32> {
    use crate::output::plot;
    let plan = crate::config::load_plan(&args.config)?;
    let target = args.out.unwrap_or_else(|| super::default_out(&plan));
    let files = [
        "convergence.csv",
        "convergence.png",
        "convergence.svg",
        "convergence.md",
    ];
    let dir = crate::output::OutputDir::prepare(&target, "convergence", args.force, false, &files)?;
    let _cancel = super::cancel_flag();
    let opt = Options {
        max_log2_samples: args.max_log2_samples,
        min_time_s: args.min_time.clamp(0.0, 60.0),
        ..Default::default()
    };
    let bar = crate::output::term::progress(0, "points", !args.quiet);
    let (frames, points) = study_with_progress(&plan, opt, &bar)?;
    bar.finish_and_clear();
    super::check_interrupt("during the convergence study")?;
    let table = table(&frames, &points);
    let title = format!("{}: relative error against wall time per frame", plan.name);
    let panels = panels(&points);
    dir.write("convergence.csv", &csv(&points)?)?;
    dir.write(
        "convergence.png",
        &plot::convergence_png(&title, &panels, 1920, 1080)?,
    )?;
    dir.write(
        "convergence.svg",
        plot::convergence_svg(&title, &panels, 1920, 1080)?.as_bytes(),
    )?;
    dir.write("convergence.md", format!("# {title}\n\n{table}").as_bytes())?;
    let written = dir.commit()?;
    if !args.quiet {
        crate::output::term::print(&format!(
            "{table}wrote {}/ ({})\n",
            written.display(),
            files.join(", ")
        ))?;
    }
    Ok(0)
}
