//! The centre pixel's value at a distance: the one place a frame's pixel and whole-body values
//! are computed (the sequence, the renderer's centre, the sensor and the checks use it).

use crate::camera::regime::SphereView;
use crate::camera::Rect;
use crate::config::Plan;
use crate::integrate::exact::coverage;
use crate::integrate::footprint::{Footprint, PixelValue};

/// Everything needed to evaluate the centre pixel at a distance.
pub struct PixelEvaluator<'a> {
    /// The run.
    pub plan: &'a Plan,
    sun_dir: Option<glam::DVec3>,
}

impl<'a> PixelEvaluator<'a> {
    /// The evaluator of `plan`'s centre pixel.
    pub fn new(plan: &'a Plan) -> Self {
        PixelEvaluator {
            plan,
            sun_dir: plan.sun.map(|s| s.direction()),
        }
    }

    /// The body seen from `distance_m` (centre to pinhole) \[m\]; must exceed the radius.
    pub fn view(&self, distance_m: f64) -> SphereView {
        SphereView::new(self.plan.radius_m, distance_m)
    }

    /// The footprint problem for the centre pixel at this view.
    pub fn footprint(&self, view: SphereView) -> Footprint<'a> {
        Footprint {
            view,
            rect: Rect::centred(self.plan.camera.half_pitch()),
            weighting: self.plan.camera.weighting,
            surface: &self.plan.surface,
            sun: self.sun_dir,
        }
    }

    /// Closed-form value where one exists.
    pub fn exact(&self, view: &SphereView) -> Option<f64> {
        let l0 = self.plan.surface.uniform_radiance()?;
        Some(
            l0 * coverage(
                self.plan.camera.weighting,
                self.plan.camera.half_pitch(),
                view,
            ),
        )
    }

    /// The full disk's irradiance at the camera, ∫_cap L cos θ dω [W m⁻²]: L₀·π·sin²α for a
    /// uniform surface; otherwise the footprint quadrature over the whole disk (irradiance
    /// weighting, whose W dA is cos θ dω), to the plan's tolerance.
    pub fn body_irradiance(&self, view: &SphereView) -> PixelValue {
        if let Some(l0) = self.plan.surface.uniform_radiance() {
            let sa = view.sin_alpha;
            return PixelValue::exact(l0 * std::f64::consts::PI * sa * sa);
        }
        let e = self
            .footprint(*view)
            .disk_integral(self.plan.integrator.tolerance);
        PixelValue {
            value: e.value,
            error: e.error,
            evaluations: e.evaluations,
            converged: e.converged,
        }
    }

    /// The pixel value by the configured method (closed form, adaptive or sampling).
    pub fn pixel(&self, view: &SphereView) -> PixelValue {
        self.plan
            .integrator
            .pixel_value(&self.footprint(*view), || self.exact(view))
    }
}
