//! One case of the stress table: the scene (sphere, pixel, surface), the value the code under
//! test computes for it (through the methods' own dispatch, with the stress budgets) and the
//! independent double-double reference it is held to. Separate from the list of cases and
//! from the runner: it is what a case *is*.

use crate::integrate::dd_reference as reference;

use crate::camera::regime::{Regime, SphereView};
use crate::camera::{Rect, Weighting};
use crate::integrate::exact::coverage;
use crate::integrate::footprint::Footprint;
use crate::integrate::method::{IntegratorMethod, IntegratorPlan};
use crate::numeric::dd::DD;
use crate::scene::surface::Surface;
use crate::scene::Sun;
use reference::{RefView, RefWeighting};
use serde::Serialize;

/// Tolerance requested from the adaptive quadrature (a margin of 100 below
/// [`TOLERANCE`](super::runner::TOLERANCE)).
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

pub(super) fn ref_weighting(w: Weighting) -> RefWeighting {
    match w {
        Weighting::Irradiance => RefWeighting::Irradiance,
        Weighting::FilmArea => RefWeighting::FilmArea,
        Weighting::SolidAngle => RefWeighting::SolidAngle,
    }
}

/// Format a number for the parameters column: shortest round-trip form.
pub(super) fn num(x: f64) -> String {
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
    pub(super) fn reference_all(&self, kind: RefKind) -> Option<[f64; 3]> {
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
