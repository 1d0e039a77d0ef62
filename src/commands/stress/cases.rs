//! The stress table's case list, in table order: distances, pixel sizes, the regime
//! boundaries to the ulp, phase angles and radiance scales, each case pushed once per
//! weighting with the reference that fits its geometry. Separate from the runner: adding a
//! case touches only this file.

use crate::integrate::dd_reference as reference;

use super::scene::{num, Body, Case, RefKind, Scene};
use crate::camera::regime::SphereView;
use crate::camera::Weighting;
use crate::integrate::method::{IntegratorMethod, Sampler};
use reference::RefView;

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
