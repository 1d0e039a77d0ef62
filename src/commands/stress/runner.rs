//! Running the stress table: every case evaluated (scenes that differ only in the weighting
//! share one reference pass, in parallel), each value judged against its reference, the rows
//! gathered into a [`StressReport`]. Separate from the list of cases and from how the result
//! is rendered.

use super::cases::cases;
use super::scene::{ref_weighting, Case};
use rayon::prelude::*;
use serde::Serialize;

/// Relative tolerance every method must meet against the reference (the 1e-10).
pub const TOLERANCE: f64 = 1e-10;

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
