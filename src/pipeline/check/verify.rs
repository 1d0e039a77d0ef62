//! Verification against the independent references: which frames get them (an evenly
//! thinned sample per regime, or every frame in parallel batches), the comparison of one
//! frame's value with its reference ([`Checker::verify_frame`]) and the accumulated verdicts
//! the two verification checks report. Separate from the streaming and from the checks: it is
//! the one place the references are called.

use super::{failing, reference, Checker, FailingFrame, Verify, MAX_LISTED, PER_REGIME};
use crate::camera::regime::SphereView;
use crate::camera::Weighting;
use crate::integrate::dd_reference as ddref;
use crate::pipeline::sequence::FrameRecord;
use rayon::prelude::*;

/// An evenly thinned sample of a stream: keeps every k-th item, doubling k whenever more
/// than 2·PER_REGIME are held, so between PER_REGIME and 2·PER_REGIME items spread evenly
/// (all of them for shorter streams).
#[derive(Debug, Clone, Default)]
pub(super) struct Thinned {
    k: u64,
    seen: u64,
    pub(super) items: Vec<FrameRecord>,
}

impl Thinned {
    pub(super) fn push(&mut self, r: &FrameRecord) {
        if self.k == 0 {
            self.k = 1;
        }
        if self.seen % self.k == 0 {
            self.items.push(*r);
            if self.items.len() > 2 * PER_REGIME {
                self.items = self.items.iter().step_by(2).copied().collect();
                self.k *= 2;
            }
        }
        self.seen += 1;
    }
}

/// The verdict on one frame of one value/reference pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    /// The value checked.
    pub value: f64,
    /// The reference it is compared with.
    pub reference: f64,
    /// The largest |value − reference| allowed.
    pub allowance: f64,
    /// The reference's own error estimate (part of the allowance).
    pub reference_error: f64,
}

impl Pair {
    /// Whether the value lies outside the allowance about the reference (NaN fails).
    pub fn failed(&self) -> bool {
        let diff = (self.value - self.reference).abs();
        diff.is_nan() || self.allowance.is_nan() || diff > self.allowance
    }
    fn rel(&self) -> f64 {
        let scale = self.reference.abs().max(f64::MIN_POSITIVE);
        (self.value - self.reference).abs() / scale
    }
}

/// Accumulated verdicts of one value/reference check.
#[derive(Debug, Clone, Default)]
pub(super) struct PairStats {
    pub(super) checked: u64,
    pub(super) per_regime: [u64; 3],
    pub(super) worst_rel: f64,
    pub(super) worst_allowance_rel: f64,
    pub(super) worst_reference_error_rel: f64,
    pub(super) failures: u64,
    pub(super) failing: Vec<FailingFrame>,
}

impl PairStats {
    pub(super) fn add(&mut self, r: &FrameRecord, p: &Pair) {
        self.checked += 1;
        self.per_regime[r.regime as usize] += 1;
        let scale = p.reference.abs().max(f64::MIN_POSITIVE);
        self.worst_rel = self.worst_rel.max(p.rel());
        self.worst_allowance_rel = self.worst_allowance_rel.max(p.allowance / scale);
        self.worst_reference_error_rel = self
            .worst_reference_error_rel
            .max(p.reference_error / scale);
        if p.failed() {
            self.failures += 1;
            if self.failing.len() < MAX_LISTED {
                self.failing
                    .push(failing(r, p.value, p.reference, p.allowance));
            }
        }
    }
}

fn ref_weighting(w: Weighting) -> ddref::RefWeighting {
    match w {
        Weighting::Irradiance => ddref::RefWeighting::Irradiance,
        Weighting::FilmArea => ddref::RefWeighting::FilmArea,
        Weighting::SolidAngle => ddref::RefWeighting::SolidAngle,
    }
}

/// Units in the last place allowed on top of both error estimates: the rounding of the
/// value's own evaluation (closed forms: a few operations, each ≤ ½ ulp, conditioned near 1).
const ULPS: f64 = 8.0 * f64::EPSILON;
/// The same near the bottom of the f64 range, where a subnormal value has an absolute
/// resolution of 4.9e-324: 8 of those (a radiance scale of 1e-300 puts the far falloff there).
const SUBNORMAL_ULPS: f64 = 8.0 * 5e-324;

impl<'a> Checker<'a> {
    /// Verify the pending frames (in parallel) and fold their verdicts in.
    pub(super) fn flush(&mut self) {
        if self.pending.is_empty() {
            return;
        }
        let t0 = std::time::Instant::now();
        let frames = std::mem::take(&mut self.pending);
        let verdicts: Vec<(Pair, Option<Pair>)> =
            frames.par_iter().map(|r| self.verify_frame(r)).collect();
        for (r, (pixel, body)) in frames.iter().zip(&verdicts) {
            self.pixel_pairs.add(r, pixel);
            if let Some(b) = body {
                self.body_pairs.add(r, b);
            }
        }
        self.verify_seconds += t0.elapsed().as_secs_f64();
    }

    /// The references of one frame: the pixel value, and (sunlit) the whole body's irradiance.
    /// The same comparison the run makes on every frame it verifies.
    pub fn verify_frame(&self, r: &FrameRecord) -> (Pair, Option<Pair>) {
        let plan = self.plan;
        let u = plan.camera.half_pitch();
        let view = SphereView::new(plan.radius_m, r.distance_m);
        let v = r.pixel.value;
        let pixel = match plan.surface.uniform_radiance() {
            Some(l0) => {
                // PHYSICS.md's closed forms as printed there, in double-double
                let rv = ddref::RefView::new(plan.radius_m, r.distance_m);
                let c = ddref::uniform_coverage(ref_weighting(plan.camera.weighting), u, &rv);
                let reference = l0 * c.to_f64();
                // the DD rounding, amplified by the cancellation at u ≪ 1 (module docs)
                let reference_error = reference.abs() * 1e-31 * (1.0 + 1.0 / (u * u));
                Pair {
                    value: v,
                    reference,
                    allowance: self.bar(r.pixel.error)
                        + reference_error
                        + ULPS * v.abs().max(reference.abs())
                        + SUBNORMAL_ULPS,
                    reference_error,
                }
            }
            None => {
                let p = reference::Problem {
                    view,
                    rect: crate::camera::Rect::centred(u),
                    weighting: plan.camera.weighting,
                    surface: &plan.surface,
                    sun: self.sun_dir,
                };
                let rf = reference::pixel_value(&p);
                Pair {
                    value: v,
                    reference: rf.value,
                    allowance: self.bar(r.pixel.error)
                        + rf.error
                        + ULPS * v.abs().max(rf.value.abs())
                        + SUBNORMAL_ULPS,
                    reference_error: rf.error,
                }
            }
        };
        let body = (plan.surface.is_sunlit()).then(|| {
            let b = &r.body_irradiance;
            let rf = reference::body_irradiance(view, &plan.surface, self.sun_dir);
            Pair {
                value: b.value,
                reference: rf.value,
                allowance: b.error
                    + rf.error
                    + ULPS * b.value.abs().max(rf.value.abs())
                    + SUBNORMAL_ULPS,
                reference_error: rf.error,
            }
        });
        (pixel, body)
    }

    pub(super) fn coverage_text(&self, s: &PairStats) -> String {
        let names = ["plateau", "transition", "falloff"];
        let parts: Vec<String> = (0..3)
            .filter(|&k| self.regime_frames[k] > 0)
            .map(|k| {
                let all = if s.per_regime[k] == self.regime_frames[k] {
                    " (all)"
                } else {
                    ""
                };
                format!(
                    "{} {} of {}{all}",
                    names[k], s.per_regime[k], self.regime_frames[k]
                )
            })
            .collect();
        let how = match self.verify {
            Verify::All => "every frame".to_string(),
            Verify::Sample => {
                format!("≥ {PER_REGIME} per regime and the frames beside each boundary")
            }
        };
        format!("{} frames checked ({how}: {})", s.checked, parts.join(", "))
    }
}
