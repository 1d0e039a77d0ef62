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

    /// The pixel value by the configured method (closed form, adaptive or sampling). A pixel
    /// that contains the whole disk with the irradiance weighting is the body irradiance
    /// over ∫ W dA (see [`Self::pixel_from_body`]), computed here by the same one quadrature.
    pub fn pixel(&self, view: &SphereView) -> PixelValue {
        if self.pixel_is_body(view) {
            let body = self.body_irradiance(view);
            if let Some(p) = self.pixel_from_body(view, &body) {
                return PixelValue {
                    evaluations: body.evaluations,
                    ..p
                };
            }
        }
        self.pixel_by_method(view)
    }

    /// The pixel value and the body irradiance of one frame. Where the pixel contains the
    /// whole disk (irradiance weighting, quadrature method) the pixel is derived from the
    /// body irradiance, and the one quadrature's evaluations are counted once, on the body
    /// irradiance (the pixel's are then 0). The values are those of [`Self::pixel`] and
    /// [`Self::body_irradiance`] bit for bit.
    pub fn pixel_and_body(&self, view: &SphereView) -> (PixelValue, PixelValue) {
        let body = self.body_irradiance(view);
        if self.pixel_is_body(view) {
            if let Some(p) = self.pixel_from_body(view, &body) {
                return (p, body);
            }
        }
        (self.pixel_by_method(view), body)
    }

    /// The pixel by the plan's method, without the whole-disk shortcut.
    fn pixel_by_method(&self, view: &SphereView) -> PixelValue {
        self.plan
            .integrator
            .pixel_value(&self.footprint(*view), || self.exact(view))
    }

    /// Whether the pixel's value is the body irradiance over ∫ W dA: irradiance weighting
    /// (whose W dA is cos θ dω, the body irradiance's measure), a quadrature method (auto or
    /// adaptive; a sampler samples the pixel), no closed form, and the pixel containing the
    /// whole disk (its footprint integral is then the whole disk's).
    fn pixel_is_body(&self, view: &SphereView) -> bool {
        use crate::integrate::method::IntegratorMethod as M;
        let fp = self.footprint(*view);
        let rho = view.tan_alpha;
        let r = fp.rect;
        fp.weighting == crate::camera::Weighting::Irradiance
            && matches!(self.plan.integrator.method, M::Auto | M::Adaptive)
            && self.plan.surface.uniform_radiance().is_none()
            && r.x0 <= -rho
            && r.x1 >= rho
            && r.y0 <= -rho
            && r.y1 >= rho
    }

    /// The pixel as `body`/∫ W dA (evaluations 0: they are the body irradiance's), where the
    /// quotient keeps its digits: None when `body` is not a normal number with room to spare
    /// (a scale near the ends of the f64 range; the pixel is then integrated on its own,
    /// in the scaled form that never forms the product of the scales).
    fn pixel_from_body(&self, view: &SphereView, body: &PixelValue) -> Option<PixelValue> {
        let norm = self
            .plan
            .camera
            .weighting
            .rect_integral(&self.footprint(*view).rect);
        let value = body.value / norm;
        let normal = |v: f64| v == 0.0 || (v.is_finite() && v.abs() >= 1e-280 && v.abs() <= 1e280);
        (normal(body.value) && normal(value) && normal(body.error / norm)).then(|| PixelValue {
            value,
            error: body.error / norm,
            evaluations: 0,
            converged: body.converged,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::parse_plan;
    use std::path::Path;

    fn plan(law: &str, g: f64) -> Plan {
        let toml = format!(
            "name = \"t\"\n[body]\nradius_m = 1.0\n[surface]\nmodel = \"{law}\"\nalbedo = 0.12\n[sun]\nirradiance_w_m2 = 1361.0\nphase_angle_deg = {g}\n[camera]\nfocal_length_m = 0.05\npixel_pitch_m = 1.0e-3\n[trajectory]\nkind = \"linear\"\nstart_distance_m = 2.0\nspeed_m_s = 1.0\n[frames]\ncount = 2\nstart_s = 1.0\nend_s = 2.0\n[integrator]\nmethod = \"adaptive\"\ntolerance = 1e-12\n"
        );
        parse_plan(&toml, Path::new("t.toml")).unwrap()
    }

    #[test]
    fn a_pixel_containing_the_disk_is_the_body_irradiance_and_agrees_with_its_own_quadrature() {
        // Falloff (the pixel, half-width 0.01, contains the disk for d/R > 100): the pixel
        // from the body irradiance against the pixel's own footprint quadrature at 1e-12:
        // within 1e-12 relative and within the two estimates; pixel() and pixel_and_body()
        // the same bits; and outside the falloff pixel_and_body leaves the pixel alone.
        for law in crate::scene::surface::Surface::SUNLIT_NAMES {
            for &g in &[0.0, 30.0, 90.0, 150.0] {
                let p = plan(law, g);
                let eval = PixelEvaluator::new(&p);
                for &d in &[100.5, 300.0, 1e4, 1e8] {
                    let view = eval.view(d);
                    assert!(eval.pixel_is_body(&view), "{law} g={g} d={d}");
                    let (pixel, body) = eval.pixel_and_body(&view);
                    let own = eval.pixel_by_method(&view);
                    let alone = eval.pixel(&view);
                    assert_eq!(pixel.value.to_bits(), alone.value.to_bits());
                    assert_eq!(body, eval.body_irradiance(&view));
                    assert_eq!(pixel.evaluations, 0);
                    let diff = (pixel.value - own.value).abs();
                    let floor = 8.0 * f64::EPSILON * own.value.abs();
                    let case = format!("{law} g={g} d={d}: {} vs {}", pixel.value, own.value);
                    assert!(diff <= 1e-12 * own.value.abs() + floor, "{case}");
                    assert!(diff <= pixel.error + own.error + floor, "{case}");
                }
                let view = eval.view(50.0);
                assert!(!eval.pixel_is_body(&view));
                let (pixel, _) = eval.pixel_and_body(&view);
                assert_eq!(pixel, eval.pixel_by_method(&view));
            }
        }
    }
}
