//! `[surface]`: the law and its parameters; a sunlit law also needs `[sun]` ([`super::sun`]).

use super::Ctx;
use crate::config::raw::{RawSun, RawSurface};
use crate::error::ConfigError;
use crate::scene::surface::Surface;
use crate::scene::Sun;

/// The surface law, and the sun that lights it (none for a self-luminous `uniform` surface).
pub(super) fn surface_and_sun(
    ctx: &Ctx,
    s: &RawSurface,
    raw_sun: Option<&RawSun>,
) -> Result<(Surface, Option<Sun>), ConfigError> {
    let (surface, sun) = match s.model.as_str() {
        "uniform" => {
            ctx.unused("surface.albedo", s.albedo.is_some(), "surface model `uniform`")?;
            ctx.unused(
                "surface.geometric_albedo",
                s.geometric_albedo.is_some(),
                "surface model `uniform` (a self-luminous emitter)",
            )?;
            if raw_sun.is_some() {
                return Err(ctx.err(
                    "sun",
                    "a `[sun]` table is not used by surface model `uniform` (a self-luminous emitter); remove it, or choose a sunlit model such as \"lambertian\"",
                ));
            }
            let l = ctx.required(
                "surface.radiance_w_m2_sr",
                s.radiance_w_m2_sr,
                "surface model `uniform` needs its radiance in W m⁻² sr⁻¹, e.g. radiance_w_m2_sr = 100.0",
            )?;
            let l = ctx.positive("surface.radiance_w_m2_sr", l, "W m⁻² sr⁻¹")?;
            (Surface::Uniform { radiance_w_m2_sr: l }, None)
        }
        name if Surface::SUNLIT_NAMES.contains(&name) => {
            let by = format!("surface model `{name}`");
            ctx.unused(
                "surface.radiance_w_m2_sr",
                s.radiance_w_m2_sr.is_some(),
                &format!("{by} (its radiance follows from albedo and sun)"),
            )?;
            // the law's own albedo parameter, or the sphere's geometric albedo (converted)
            let factor = Surface::sunlit(name, 1.0, 1.0, 0.0)
                .and_then(|l| l.geometric_albedo_factor())
                .expect("a sunlit name");
            let albedo = match (s.albedo, s.geometric_albedo) {
                (Some(_), Some(_)) => {
                    return Err(ctx.err(
                        "surface.geometric_albedo",
                        "give either `albedo` (the law's parameter) or `geometric_albedo` (the sphere's brightness at phase 0), not both",
                    ))
                }
                (None, None) => {
                    return Err(ctx.err(
                        "surface.albedo",
                        format!("is missing; {by} needs an albedo in [0, 1], e.g. albedo = 0.12, or the sphere's geometric albedo, e.g. geometric_albedo = 0.12"),
                    ))
                }
                (Some(a), None) => ctx.in_range("surface.albedo", a, 0.0, 1.0, "dimensionless")?,
                (None, Some(p)) => {
                    let why = format!("dimensionless; {by} reaches at most {factor:.6} at albedo 1");
                    let p = ctx.in_range("surface.geometric_albedo", p, 0.0, factor, &why)?;
                    (p / factor).min(1.0)
                }
            };
            let sun = super::sun::sun(ctx, raw_sun, &by)?;
            let (e, g) = (sun.irradiance_w_m2, sun.phase_angle_deg);
            let surface = Surface::sunlit(name, albedo, e, g).expect("a sunlit name");
            (surface, Some(sun))
        }
        other => {
            return Err(ctx.err(
                "surface.model",
                format!(
                    "unknown surface model {other:?}; allowed: \"uniform\" (self-luminous), {} (sunlit)",
                    Surface::SUNLIT_NAMES.map(|n| format!("{n:?}")).join(", ")
                ),
            ))
        }
    };
    Ok((surface, sun))
}
