//! `lunacam stress`: a built-in table of extreme cases — distances from a hair above the
//! surface to 1e15 radii, pixels from 1e-9 to 1e3 focal lengths, the limb exactly on a
//! pixel's edge and corner and one ulp either side, phase angles 0 … 180°, radiance scales
//! 1e-300 … 1e300 — each with every weighting, computed by the code under test and compared
//! with a reference that shares none of its code (see [`crate::integrate::dd_reference`],
//! computed in double-double, [`crate::numeric::dd`]).
//!
//! [`cases`] is the table, [`run`] evaluates it (in parallel; about a second on two cores),
//! and [`csv`](fn@csv), [`markdown`] and [`summary`] render the result. A case passes when its value
//! is finite, non-negative and within the tolerance of the reference; a reference of exactly
//! 0 (the dark side) demands a value of exactly 0.

use crate::integrate::dd_reference as reference;

use crate::camera::regime::{Regime, SphereView};
use crate::camera::{Rect, Weighting};
use crate::integrate::exact::coverage;
use crate::integrate::footprint::Footprint;
use crate::integrate::method::{IntegratorMethod, IntegratorPlan, Sampler};
use crate::numeric::dd::DD;
use crate::scene::surface::Surface;
use crate::scene::Sun;
use rayon::prelude::*;
use reference::{RefView, RefWeighting};
use serde::Serialize;

/// Relative tolerance every method must meet against the reference (the 1e-10).
pub const TOLERANCE: f64 = 1e-10;
/// Tolerance requested from the adaptive quadrature (a margin of 100 below [`TOLERANCE`]).
pub const ADAPTIVE_REQUEST: f64 = 1e-12;
/// Points of the Gauss–Legendre product rule (32 × 32), used where the integrand is smooth.
pub const GL_SAMPLES: u64 = 32 * 32;
/// Gauss–Legendre nodes per panel of the double-double references.
const REF_NODES: usize = 20;

/// What the sphere's surface is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Body {
    /// A uniformly bright sphere.
    Uniform {
        /// Its radiance [W m⁻² sr⁻¹].
        radiance: f64,
    },
    /// A sunlit Lambertian sphere.
    Lambert {
        /// Its albedo.
        albedo: f64,
        /// Solar irradiance at the body [W m⁻²].
        irradiance: f64,
        /// Sun phase angle \[deg\].
        phase_deg: f64,
    },
}

/// Which independent reference a case is checked against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum RefKind {
    /// The uniform-sphere closed forms of PHYSICS.md in double-double.
    ClosedForm,
    /// Sunlit sphere wholly inside the pixel: 1-D surface integral in double-double.
    WholeDisk,
    /// Sunlit pixel bounded by limb, edges and at most the line x = 0: image-plane
    /// Gauss–Legendre in double-double.
    ImagePlane,
    /// Lambert's far-field disk-integrated phase law (d/R = 1e15: O(1e-15)).
    FarField,
    /// Radiance of the sub-camera point, A·E/π·cos g (a footprint so small that the
    /// curvature terms are below 1e-20).
    SubCamera,
    /// The pixel sees only the night side: exactly 0.
    Zero,
}

impl RefKind {
    /// The weighting's name in the table.
    pub fn label(self) -> &'static str {
        match self {
            RefKind::ClosedForm => "closed form (DD)",
            RefKind::WholeDisk => "surface integral (DD)",
            RefKind::ImagePlane => "image-plane GL (DD)",
            RefKind::FarField => "far-field phase law",
            RefKind::SubCamera => "sub-camera radiance",
            RefKind::Zero => "exactly 0",
        }
    }
}

/// One scene of the table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Scene {
    /// Sphere radius \[m\].
    pub radius_m: f64,
    /// Camera distance from the sphere's centre \[m\].
    pub distance_m: f64,
    /// u = a/f
    pub half_pitch: f64,
    #[serde(skip)]
    /// How the pixel weights directions.
    pub weighting: Weighting,
    /// What the sphere's surface is.
    pub body: Body,
}

/// One row-producing entry of the table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Case {
    /// The table group the case belongs to.
    pub group: &'static str,
    /// Short name, e.g. "d/R = 1e15".
    pub name: String,
    /// The scene.
    pub scene: Scene,
    /// Which reference the case is checked against.
    pub reference: RefKind,
    /// The integrator methods run on it.
    pub methods: Vec<IntegratorMethod>,
}

/// One result row (one case, one method).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// The table group.
    pub group: &'static str,
    /// The case's short name.
    pub case: String,
    /// The scene's parameters, in words.
    pub parameters: String,
    /// The integrator method.
    pub method: &'static str,
    /// The method's value.
    pub value: f64,
    /// The reference value.
    pub reference: f64,
    /// Which reference it is.
    pub reference_kind: &'static str,
    /// Error relative to the reference.
    pub rel_error: f64,
    /// The tolerance of the relative error.
    pub tolerance: f64,
    /// Whether the error is within the tolerance.
    pub passed: bool,
}

fn ref_weighting(w: Weighting) -> RefWeighting {
    match w {
        Weighting::Irradiance => RefWeighting::Irradiance,
        Weighting::FilmArea => RefWeighting::FilmArea,
        Weighting::SolidAngle => RefWeighting::SolidAngle,
    }
}

/// Format a number for the parameters column: shortest round-trip form.
fn num(x: f64) -> String {
    crate::numeric::fmt::fmt_f64(x)
}

impl Scene {
    fn surface(&self) -> Surface {
        match self.body {
            Body::Uniform { radiance } => Surface::Uniform {
                radiance_w_m2_sr: radiance,
            },
            Body::Lambert {
                albedo, irradiance, ..
            } => Surface::Lambertian {
                albedo,
                irradiance_w_m2: irradiance,
            },
        }
    }

    fn sun(&self) -> Option<glam::DVec3> {
        match self.body {
            Body::Uniform { .. } => None,
            Body::Lambert {
                irradiance,
                phase_deg,
                ..
            } => Some(
                Sun {
                    irradiance_w_m2: irradiance,
                    phase_angle_deg: phase_deg,
                }
                .direction(),
            ),
        }
    }

    /// How the sphere looks from the camera.
    pub fn view(&self) -> SphereView {
        SphereView::new(self.radius_m, self.distance_m)
    }

    /// The regime of the scene.
    pub fn regime(&self) -> Regime {
        Regime::classify(self.view().tan_alpha, self.half_pitch)
    }

    /// The scene's parameters, in words (for the table).
    pub fn parameters(&self) -> String {
        let body = match self.body {
            Body::Uniform { radiance } => format!("uniform L0={}", num(radiance)),
            Body::Lambert {
                albedo,
                irradiance,
                phase_deg,
            } => format!(
                "lambertian A={} E={} g={}°",
                num(albedo),
                num(irradiance),
                num(phase_deg)
            ),
        };
        format!(
            "R={} d={} a/f={} {} {} ({})",
            num(self.radius_m),
            num(self.distance_m),
            num(self.half_pitch),
            self.weighting.as_str(),
            body,
            self.regime().as_str()
        )
    }

    /// The code under test.
    pub fn value(&self, method: IntegratorMethod) -> f64 {
        let view = self.view();
        let surface = self.surface();
        let fp = Footprint {
            view,
            rect: Rect::centred(self.half_pitch),
            weighting: self.weighting,
            surface: &surface,
            sun: self.sun(),
        };
        let closed_form = || match self.body {
            Body::Uniform { radiance } => {
                Some(radiance * coverage(self.weighting, self.half_pitch, &view))
            }
            Body::Lambert { .. } => None,
        };
        if method == IntegratorMethod::Exact && closed_form().is_none() {
            return f64::NAN; // no closed form: `exact` does not fall back here
        }
        // the methods' own dispatch, with the stress budgets
        let plan = IntegratorPlan {
            method,
            tolerance: ADAPTIVE_REQUEST,
            samples: GL_SAMPLES,
            replicas: 1,
            seed: 0,
        };
        plan.pixel_value(&fp, closed_form).value
    }

    /// The reference for all three weightings at once where that saves work (the image-plane
    /// rule: one pass over its nodes), indexed by `RefWeighting as usize`.
    fn reference_all(&self, kind: RefKind) -> Option<[f64; 3]> {
        let Body::Lambert {
            albedo,
            irradiance,
            phase_deg,
        } = self.body
        else {
            return None;
        };
        if kind != RefKind::ImagePlane {
            return None;
        }
        let v = RefView::new(self.radius_m, self.distance_m);
        let scale = DD::from_f64(albedo) * irradiance / DD::PI;
        let all = reference::sunlit_image_plane_all(&v, self.half_pitch, phase_deg, REF_NODES);
        let u = DD::from_f64(self.half_pitch);
        let mut out = [0.0; 3];
        for w in Weighting::ALL {
            let rw = ref_weighting(w);
            out[rw as usize] = (all[rw as usize] / reference::pixel_weight(rw, u) * scale).to_f64();
        }
        Some(out)
    }

    /// The independent reference value.
    pub fn reference(&self, kind: RefKind) -> f64 {
        let v = RefView::new(self.radius_m, self.distance_m);
        let w = ref_weighting(self.weighting);
        let u = self.half_pitch;
        let (scale, phase) = match self.body {
            Body::Uniform { radiance } => (DD::from_f64(radiance), None),
            Body::Lambert {
                albedo,
                irradiance,
                phase_deg,
            } => (DD::from_f64(albedo) * irradiance / DD::PI, Some(phase_deg)),
        };
        let shape = match kind {
            RefKind::ClosedForm => reference::uniform_coverage(w, u, &v),
            RefKind::WholeDisk => {
                reference::sunlit_whole_disk(w, &v, phase, REF_NODES)
                    / reference::pixel_weight(w, DD::from_f64(u))
            }
            RefKind::ImagePlane => {
                reference::sunlit_image_plane(w, &v, u, phase.unwrap_or(0.0), REF_NODES)
                    / reference::pixel_weight(w, DD::from_f64(u))
            }
            RefKind::FarField => reference::far_field_lambert(w, &v, u, phase.unwrap_or(0.0)),
            RefKind::SubCamera => reference::sun_direction(phase.unwrap_or(0.0)).1,
            RefKind::Zero => DD::ZERO,
        };
        (shape * scale).to_f64()
    }
}

/// Evaluate one case: one row per method.
pub fn run_case(case: &Case) -> Vec<Row> {
    let reference = case.scene.reference(case.reference);
    rows_of(case, reference)
}

/// Whether two cases differ only in the weighting (the table lists the three in a row).
fn same_scene(a: &Case, b: &Case) -> bool {
    let (x, y) = (&a.scene, &b.scene);
    a.group == b.group
        && a.name == b.name
        && a.reference == b.reference
        && x.radius_m == y.radius_m
        && x.distance_m == y.distance_m
        && x.half_pitch == y.half_pitch
        && x.body == y.body
}

/// Evaluate cases that share a scene, computing a shared reference once.
fn run_scene(cases: &[Case]) -> Vec<Row> {
    let shared = cases[0].scene.reference_all(cases[0].reference);
    cases
        .iter()
        .flat_map(|c| {
            let reference = match shared {
                Some(all) => all[ref_weighting(c.scene.weighting) as usize],
                None => c.scene.reference(c.reference),
            };
            rows_of(c, reference)
        })
        .collect()
}

fn rows_of(case: &Case, reference: f64) -> Vec<Row> {
    let parameters = case.scene.parameters();
    case.methods
        .iter()
        .map(|&m| {
            let value = case.scene.value(m);
            let (rel_error, passed) = judge(value, reference, TOLERANCE);
            Row {
                group: case.group,
                case: case.name.clone(),
                parameters: parameters.clone(),
                method: m.as_str(),
                value,
                reference,
                reference_kind: case.reference.label(),
                rel_error,
                tolerance: TOLERANCE,
                passed,
            }
        })
        .collect()
}

/// Relative error and verdict. A value must be finite and ≥ 0; a zero reference demands
/// exactly 0 (rel_error 0 if so, ∞ otherwise).
pub fn judge(value: f64, reference: f64, tol: f64) -> (f64, bool) {
    if !value.is_finite() || value < 0.0 {
        return (f64::INFINITY, false);
    }
    if reference == 0.0 {
        return if value == 0.0 {
            (0.0, true)
        } else {
            (f64::INFINITY, false)
        };
    }
    let rel = ((value - reference) / reference).abs();
    (rel, rel <= tol)
}

/// The whole table's results, in table order.
#[derive(Debug, Clone, Serialize)]
pub struct StressReport {
    /// Every row, in table order.
    pub rows: Vec<Row>,
    /// Wall time of the table \[s\].
    pub wall_time_s: f64,
    /// Whether every row passed.
    pub all_passed: bool,
}

/// Run every case of [`cases`].
pub fn run() -> StressReport {
    run_with_progress(&indicatif::ProgressBar::hidden())
}

/// [`run`], advancing `bar` by one per scene of cases.
pub fn run_with_progress(bar: &indicatif::ProgressBar) -> StressReport {
    let start = std::time::Instant::now();
    let table = cases();
    let scenes: Vec<&[Case]> = table.chunk_by(same_scene).collect();
    bar.set_length(scenes.len() as u64);
    // after a stop (Ctrl-C) no further scene starts; the caller discards the table
    let rows: Vec<Row> = scenes
        .par_iter()
        .flat_map_iter(|c| {
            let rows = if crate::cancel::requested() {
                Vec::new()
            } else {
                run_scene(c)
            };
            bar.inc(1);
            rows
        })
        .collect();
    let all_passed = rows.iter().all(|r| r.passed);
    StressReport {
        rows,
        wall_time_s: start.elapsed().as_secs_f64(),
        all_passed,
    }
}

/// stress.csv: `case, parameters, method, value, reference, rel_error, status`.
pub fn csv(report: &StressReport) -> anyhow::Result<Vec<u8>> {
    use crate::output::csv::{table_bytes, Cell};
    let header = [
        "case",
        "parameters",
        "method",
        "value",
        "reference",
        "rel_error",
        "status",
    ];
    let rows = report.rows.iter().map(|r| {
        vec![
            format!("{}: {}", r.group, r.case).into(),
            r.parameters.clone().into(),
            r.method.to_string().into(),
            Cell::F64(r.value),
            Cell::F64(r.reference),
            Cell::F64(r.rel_error),
            if r.passed { "pass" } else { "FAIL" }.into(),
        ]
    });
    Ok(table_bytes(&header, rows)?)
}

/// Per group and method: rows, failures, worst relative error and where.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupSummary {
    /// The table group.
    pub group: &'static str,
    /// The integrator method.
    pub method: &'static str,
    /// Rows of the group and method.
    pub rows: usize,
    /// Rows that failed.
    pub failed: usize,
    /// Worst relative error.
    pub worst_rel_error: f64,
    /// The case with the worst relative error.
    pub worst_case: String,
}

/// Per group and method, in first-appearance order: rows, failures, worst error and where.
fn group_summaries(report: &StressReport) -> Vec<GroupSummary> {
    let mut out: Vec<GroupSummary> = Vec::new();
    for r in &report.rows {
        let i = match out
            .iter()
            .position(|g| g.group == r.group && g.method == r.method)
        {
            Some(i) => i,
            None => {
                out.push(GroupSummary {
                    group: r.group,
                    method: r.method,
                    rows: 0,
                    failed: 0,
                    worst_rel_error: 0.0,
                    worst_case: String::new(),
                });
                out.len() - 1
            }
        };
        let g = &mut out[i];
        g.rows += 1;
        g.failed += usize::from(!r.passed);
        if r.rel_error > g.worst_rel_error || g.worst_case.is_empty() {
            g.worst_rel_error = r.rel_error;
            g.worst_case = format!("{} — {}", r.case, r.parameters);
        }
    }
    out
}

fn sci(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.is_finite() {
        format!("{x:.2e}")
    } else {
        format!("{x}")
    }
}

/// The terminal table: one line per group and method, then every failing row.
pub fn summary(report: &StressReport) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "lunacam stress — {} rows, tolerance {:e} relative (exactly 0 on the night side)\n",
        report.rows.len(),
        TOLERANCE
    ));
    s.push_str(&format!(
        "  {:<12} {:<15} {:>5} {:>6} {:>10}  worst case\n",
        "group", "method", "rows", "failed", "worst rel"
    ));
    for g in group_summaries(report) {
        s.push_str(&format!(
            "  {:<12} {:<15} {:>5} {:>6} {:>10}  {}\n",
            g.group,
            g.method,
            g.rows,
            g.failed,
            sci(g.worst_rel_error),
            g.worst_case
        ));
    }
    let failed: Vec<&Row> = report.rows.iter().filter(|r| !r.passed).collect();
    if failed.is_empty() {
        s.push_str("  all rows pass\n");
    } else {
        s.push_str(&format!("  {} rows FAIL:\n", failed.len()));
        for r in failed {
            s.push_str(&format!(
                "    {}: {} [{}] value {} reference {} rel {}\n",
                r.group,
                r.parameters,
                r.method,
                num(r.value),
                num(r.reference),
                sci(r.rel_error)
            ));
        }
    }
    s.push_str(&format!("  time      {:.2} s\n", report.wall_time_s));
    s
}

/// stress.md: the group summary and the full table.
pub fn markdown(report: &StressReport) -> String {
    let mut s = String::new();
    s.push_str("# lunacam stress\n\n");
    s.push_str(&format!(
        "Generated by `lunacam stress` ({} rows; every row must be within {:e} relative of its reference, and exactly 0 where the reference is). Regenerate with `cargo run --release -- stress --out DIR`.\n\n",
        report.rows.len(),
        TOLERANCE
    ));
    s.push_str("## Worst relative error per group\n\n");
    s.push_str("| group | method | rows | failed | worst rel_error | worst case |\n|---|---|---:|---:|---:|---|\n");
    for g in group_summaries(report) {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            g.group,
            g.method,
            g.rows,
            g.failed,
            sci(g.worst_rel_error),
            g.worst_case
        ));
    }
    s.push_str("\n## Worst relative error per case (over the three weightings)\n\n");
    s.push_str(
        "| case | reference | method | worst rel_error | status |\n|---|---|---|---:|---|\n",
    );
    let mut i = 0;
    while i < report.rows.len() {
        let r = &report.rows[i];
        let mut j = i;
        while j < report.rows.len()
            && report.rows[j].group == r.group
            && report.rows[j].case == r.case
            && report.rows[j].reference_kind == r.reference_kind
        {
            j += 1;
        }
        // one line per method within the case
        let mut methods: Vec<&'static str> = Vec::new();
        for q in &report.rows[i..j] {
            if !methods.contains(&q.method) {
                methods.push(q.method);
            }
        }
        for m in methods {
            let mut worst = 0.0f64;
            let mut ok = true;
            for q in report.rows[i..j].iter().filter(|q| q.method == m) {
                worst = worst.max(q.rel_error);
                ok &= q.passed;
            }
            s.push_str(&format!(
                "| {}: {} | {} | {} | {} | {} |\n",
                r.group,
                r.case,
                r.reference_kind,
                m,
                sci(worst),
                if ok { "pass" } else { "**FAIL**" }
            ));
        }
        i = j;
    }
    s.push_str("\n## Every row\n\n");
    s.push_str("| case | parameters | method | value | reference | reference from | rel_error | status |\n|---|---|---|---:|---:|---|---:|---|\n");
    for r in &report.rows {
        s.push_str(&format!(
            "| {}: {} | {} | {} | {} | {} | {} | {} | {} |\n",
            r.group,
            r.case,
            r.parameters,
            r.method,
            num(r.value),
            num(r.reference),
            r.reference_kind,
            sci(r.rel_error),
            if r.passed { "pass" } else { "**FAIL**" }
        ));
    }
    s
}

// ---------------------------------------------------------------------------
// The table
// ---------------------------------------------------------------------------

/// The distance giving outline radius ρ (f = 1, R = 1): d = √(1 + 1/ρ²).
fn distance_for_rho(rho: f64) -> f64 {
    (1.0 + 1.0 / (rho * rho)).sqrt()
}

/// The next f64 above / below a positive finite x.
fn ulp_up(x: f64) -> f64 {
    f64::from_bits(x.to_bits() + 1)
}
fn ulp_down(x: f64) -> f64 {
    f64::from_bits(x.to_bits() - 1)
}

const MOON_R: f64 = 1737.4e3;
const LAMBERT_A: f64 = 0.12;
const SOLAR_E: f64 = 1361.0;

fn lambert(g: f64) -> Body {
    Body::Lambert {
        albedo: LAMBERT_A,
        irradiance: SOLAR_E,
        phase_deg: g,
    }
}

fn uniform(l0: f64) -> Body {
    Body::Uniform { radiance: l0 }
}

/// The reference that applies to a sunlit scene, chosen by geometry.
fn sunlit_reference(radius: f64, distance: f64, u: f64, g: f64) -> RefKind {
    let v = RefView::new(radius, distance);
    let whole_disk = v.rho.to_f64() < u; // with margin of the rounding of ρ: strictly inside
    if g == 180.0 {
        return RefKind::Zero;
    }
    if whole_disk {
        return RefKind::WholeDisk;
    }
    if reference::image_plane_applies(&v, g) {
        if g > 90.0 {
            return RefKind::Zero; // the terminator misses the disk and the disk is dark
        }
        return RefKind::ImagePlane;
    }
    panic!("no independent reference for a sunlit pixel at d={distance}, u={u}, g={g}")
}

/// Every case of the table.
/// The cases of one group, pushed three times each (once per weighting).
struct CaseList(Vec<Case>);

impl CaseList {
    /// Add a case for every weighting; `reference` None: the closed form for a uniform body,
    /// else the sunlit reference that fits the geometry.
    #[allow(clippy::too_many_arguments)]
    fn push(
        &mut self,
        group: &'static str,
        name: String,
        radius_m: f64,
        distance_m: f64,
        half_pitch: f64,
        body: Body,
        reference: Option<RefKind>,
        methods: &[IntegratorMethod],
    ) {
        let out = &mut self.0;
        for w in Weighting::ALL {
            let reference = reference.unwrap_or_else(|| match body {
                Body::Uniform { .. } => RefKind::ClosedForm,
                Body::Lambert { phase_deg, .. } => {
                    sunlit_reference(radius_m, distance_m, half_pitch, phase_deg)
                }
            });
            out.push(Case {
                group,
                name: name.clone(),
                scene: Scene {
                    radius_m,
                    distance_m,
                    half_pitch,
                    weighting: w,
                    body,
                },
                reference,
                methods: methods.to_vec(),
            });
        }
    }
}

const BOTH: [IntegratorMethod; 2] = [IntegratorMethod::Exact, IntegratorMethod::Adaptive];
const ADAPTIVE: [IntegratorMethod; 1] = [IntegratorMethod::Adaptive];

/// Every case of the table, in table order.
pub fn cases() -> Vec<Case> {
    let mut c = CaseList(Vec::new());
    distance_cases(&mut c);
    pixel_cases(&mut c);
    boundary_cases(&mut c);
    phase_cases(&mut c);
    radiance_cases(&mut c);
    c.0
}

/// From a hair above the surface to 1e15 radii.
fn distance_cases(c: &mut CaseList) {
    // distance: from a hair above the surface to 1e15 radii, the Moon's radius in metres
    for (label, k) in [
        ("1 + 1e-12", 1.0 + 1e-12),
        ("1 + 1e-6", 1.0 + 1e-6),
        ("1e3", 1e3),
        ("1e8", 1e8),
        ("1e12", 1e12),
        ("1e15", 1e15),
    ] {
        let d = MOON_R * k;
        for u in [1e-4, 0.5] {
            let name = format!("d/R = {label}, a/f = {}", num(u));
            c.push(
                "distance",
                name.clone(),
                MOON_R,
                d,
                u,
                uniform(100.0),
                None,
                &BOTH,
            );
            c.push(
                "distance",
                name,
                MOON_R,
                d,
                u,
                lambert(0.0),
                None,
                &ADAPTIVE,
            );
        }
    }
}

/// Pixels from 1e-9 rad to tens of degrees, in each regime.
fn pixel_cases(c: &mut CaseList) {
    // pixel size: tiny to very wide, in each regime; and one so wide that the sphere sits
    // inside it from d/R = 1 + 1e-6
    for u in [1e-9, 1e-2, 0.5, 2.0] {
        for (regime, k) in [
            ("falloff", 0.7),
            ("transition", 1.2),
            ("transition", 1.4),
            ("plateau", 3.0),
        ] {
            let d = distance_for_rho(k * u);
            let name = format!("a/f = {}, ρ = {k}·a ({regime})", num(u));
            c.push("pixel", name.clone(), 1.0, d, u, uniform(1.0), None, &BOTH);
            c.push("pixel", name, 1.0, d, u, lambert(90.0), None, &ADAPTIVE);
        }
    }
    for body in [uniform(1.0), lambert(0.0), lambert(90.0)] {
        let methods: &[IntegratorMethod] = if matches!(body, Body::Uniform { .. }) {
            &BOTH
        } else {
            &ADAPTIVE
        };
        c.push(
            "pixel",
            "a/f = 1e3 (179.9°), d/R = 1 + 1e-6: sphere inside".into(),
            1.0,
            1.0 + 1e-6,
            1e3,
            body,
            None,
            methods,
        );
    }
}

/// The regime boundaries exactly and one ulp either side.
fn boundary_cases(c: &mut CaseList) {
    // boundaries: the limb on the edge (ρ = a) and through the corner (ρ = √2·a), with a
    // taken equal to the code's own ρ (so the regime test sits exactly on its boundary)
    // and one ulp either side; and the distance one ulp either side
    for u0 in [1e-9, 1e-2, 2.0] {
        let d_edge = distance_for_rho(u0);
        let rho = SphereView::new(1.0, d_edge).tan_alpha;
        let corner = rho / std::f64::consts::SQRT_2;
        let mut variants: Vec<(String, f64, f64)> = vec![
            ("ρ = a, a − 1 ulp".into(), d_edge, ulp_down(rho)),
            ("ρ = a exactly".into(), d_edge, rho),
            ("ρ = a, a + 1 ulp".into(), d_edge, ulp_up(rho)),
            ("ρ = a, d − 1 ulp".into(), ulp_down(d_edge), rho),
            ("ρ = a, d + 1 ulp".into(), ulp_up(d_edge), rho),
            ("ρ = √2·a, a − 1 ulp".into(), d_edge, ulp_down(corner)),
            ("ρ = √2·a".into(), d_edge, corner),
            ("ρ = √2·a, a + 1 ulp".into(), d_edge, ulp_up(corner)),
        ];
        for (name, d, u) in variants.drain(..) {
            let name = format!("a/f ≈ {}: {name}", num(u0));
            c.push(
                "boundary",
                name.clone(),
                1.0,
                d,
                u,
                uniform(1.0),
                None,
                &BOTH,
            );
            c.push("boundary", name, 1.0, d, u, lambert(90.0), None, &ADAPTIVE);
        }
    }
}

/// Phase angles where the terminator crosses the pixel, to 180°.
fn phase_cases(c: &mut CaseList) {
    // phase angle, where the terminator crosses the pixel (or, for g near 180°, where the
    // thin lit crescent is visible at all: d/R > 1/(180° − g) in radians ≈ 5.7e4)
    for g in [0.0, 1e-9, 90.0, 179.999, 180.0] {
        // a 1e-9 pixel a hair above the surface: a footprint of ~1e-15 R
        let r = if g == 0.0 || g == 1e-9 {
            Some(RefKind::SubCamera)
        } else {
            None
        };
        for (label, d) in [("1 + 1e-12", 1.0 + 1e-12), ("1 + 1e-6", 1.0 + 1e-6)] {
            c.push(
                "phase",
                format!("g = {}°, a/f = 1e-9, d/R = {label}", num(g)),
                1.0,
                d,
                1e-9,
                lambert(g),
                r,
                // the product rule only where the integrand is smooth over the pixel (at 90° the
                // terminator is a kink through the pixel's centre: algebraic convergence)
                if g == 90.0 {
                    &ADAPTIVE
                } else {
                    &[
                        IntegratorMethod::Adaptive,
                        IntegratorMethod::Sampled(Sampler::GaussLegendre),
                    ]
                },
            );
        }
        c.push(
            "phase",
            format!("g = {}°, a/f = 1e-2, ρ = 1.2·a", num(g)),
            1.0,
            distance_for_rho(1.2e-2),
            1e-2,
            lambert(g),
            None,
            &ADAPTIVE,
        );
        for (label, d, u) in [
            ("1e3", 1e3, 1e-2),
            ("1e8", 1e8, 0.5),
            ("1e12", 1e12, 0.5),
            ("1e15", 1e15, 0.5),
        ] {
            c.push(
                "phase",
                format!("g = {}°, a/f = {}, d/R = {label}", num(g), num(u)),
                1.0,
                d,
                u,
                lambert(g),
                None,
                &ADAPTIVE,
            );
        }
    }
    for g in [0.0, 90.0] {
        c.push(
            "phase",
            format!("g = {}°, d/R = 1e15: far-field phase law", num(g)),
            1.0,
            1e15,
            0.5,
            lambert(g),
            Some(RefKind::FarField),
            &ADAPTIVE,
        );
    }
}

/// Radiance scales at the ends of the f64 range.
fn radiance_cases(c: &mut CaseList) {
    // radiance scale: no overflow or underflow in intermediate products
    for l0 in [1e-300, 1e300] {
        for (name, d, u) in [
            ("a/f = 1e-9, ρ = 1.2·a", distance_for_rho(1.2e-9), 1e-9),
            ("a/f = 2, ρ = 1.2·a", distance_for_rho(2.4), 2.0),
            ("a/f = 1e3, d/R = 1 + 1e-6", 1.0 + 1e-6, 1e3),
            ("a/f = 0.5, d/R = 1e3", 1e3, 0.5),
        ] {
            c.push(
                "radiance",
                format!("L0 = {l0:e}, {name}"),
                1.0,
                d,
                u,
                uniform(l0),
                None,
                &BOTH,
            );
            for (a, e) in [(1.0, l0), (0.0, SOLAR_E)] {
                let body = Body::Lambert {
                    albedo: a,
                    irradiance: e,
                    phase_deg: 90.0,
                };
                let r = if a == 0.0 { Some(RefKind::Zero) } else { None };
                c.push(
                    "radiance",
                    format!("A = {a}, E = {e:e}, g = 90°, {name}"),
                    1.0,
                    d,
                    u,
                    body,
                    r,
                    &ADAPTIVE,
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_zero_reference_demands_exactly_zero() {
        assert_eq!(judge(0.0, 0.0, 1e-10), (0.0, true));
        assert!(!judge(1e-300, 0.0, 1e-10).1);
        assert!(!judge(-1e-300, 1.0, 1e-10).1);
        assert!(!judge(f64::NAN, 1.0, 1e-10).1);
        assert!(judge(1.0 + 1e-11, 1.0, 1e-10).1);
    }
}

/// `lunacam stress`: run the built-in table of extreme cases against independent references,
/// print the summary and write stress.csv and stress.md to outputs/stress/: exit 1 if any
/// fails.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Write here instead of outputs/stress/
    #[arg(long, value_name = "DIR")]
    pub out: Option<std::path::PathBuf>,
    /// Replace the files lunacam writes in an existing output folder
    #[arg(long)]
    pub force: bool,
    /// Print nothing but errors
    #[arg(long, short)]
    pub quiet: bool,
}

/// Run the command; the exit code on success (0, or 1 when a row failed).
pub fn execute(args: Args) -> anyhow::Result<i32> {
    let target = args
        .out
        .unwrap_or_else(|| std::path::Path::new("outputs").join("stress"));
    let dir = crate::output::OutputDir::prepare(
        &target,
        "stress",
        args.force,
        false,
        &["stress.csv", "stress.md"],
    )?;
    let _cancel = super::cancel_flag();
    let bar = crate::output::term::progress(0, "scenes", !args.quiet);
    let report = run_with_progress(&bar);
    bar.finish_and_clear();
    super::check_interrupt("during the stress table")?;
    dir.write("stress.csv", &csv(&report)?)?;
    dir.write("stress.md", markdown(&report).as_bytes())?;
    let written = dir.commit()?;
    if !args.quiet {
        crate::output::term::print(&format!(
            "{}  wrote     {}/ (stress.csv, stress.md)\n",
            summary(&report),
            written.display()
        ))?;
    }
    Ok(super::verdict(report.all_passed))
}
