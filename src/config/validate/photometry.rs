//! `[photometry]`: luminance and illuminance next to the radiometric values.

use super::Ctx;
use crate::config::raw::RawPhotometry;
use crate::error::ConfigError;
use crate::photometry::{PhotometryPlan, Spectrum};
use crate::scene::surface::Surface;

/// `[photometry]`: nothing spectral is parsed unless `enabled = true`. Sunlit surfaces reflect
/// the sun's spectrum (`spectrum`, default ASTM E-490); a self-luminous `uniform` surface has no
/// sun to take one from, so it must say which spectrum its radiance has, or give the luminous
/// efficacy directly.
pub(super) fn photometry(
    ctx: &Ctx,
    raw: Option<&RawPhotometry>,
    surface: &Surface,
) -> Result<Option<PhotometryPlan>, ConfigError> {
    let Some(p) = raw else { return Ok(None) };
    if !p.enabled {
        let by = "`[photometry]` with enabled = false (nothing spectral is computed)";
        ctx.unused("photometry.spectrum", p.spectrum.is_some(), by)?;
        ctx.unused(
            "photometry.luminous_efficacy_lm_w",
            p.luminous_efficacy_lm_w.is_some(),
            by,
        )?;
        return Ok(None);
    }
    let spectrum = match p.spectrum.as_deref() {
        None => None,
        Some(name) => Some(Spectrum::parse(name).ok_or_else(|| {
            ctx.err(
                "photometry.spectrum",
                format!("unknown spectrum {name:?}; allowed: {}", Spectrum::NAMES),
            )
        })?),
    };
    let efficacy = if surface.is_sunlit() {
        ctx.unused(
            "photometry.luminous_efficacy_lm_w",
            p.luminous_efficacy_lm_w.is_some(),
            &format!(
                "surface model `{}` (a grey surface reflects the sun's spectrum: choose it with `spectrum`)",
                surface.name()
            ),
        )?;
        None
    } else {
        match (spectrum, p.luminous_efficacy_lm_w) {
            (Some(_), Some(_)) => {
                return Err(ctx.err(
                    "photometry.luminous_efficacy_lm_w",
                    "give either `spectrum` or `luminous_efficacy_lm_w` for a `uniform` surface, not both",
                ))
            }
            (None, None) => {
                return Err(ctx.err(
                    "photometry",
                    "surface model `uniform` is self-luminous, so its light has no sun's spectrum to borrow: say which spectrum its radiance has, spectrum = \"astm-e490\" (sunlight) or \"blackbody-5772k\", or give its luminous efficacy, e.g. luminous_efficacy_lm_w = 683.0 (all at 555 nm); or set enabled = false",
                ))
            }
            (None, Some(k)) => {
                let k = ctx.positive("photometry.luminous_efficacy_lm_w", k, "lm/W")?;
                if k > crate::photometry::KM_LM_PER_W {
                    return Err(ctx.err(
                        "photometry.luminous_efficacy_lm_w",
                        format!("must be at most 683 lm/W, the efficacy of light at 555 nm (no spectrum does better); got {k}"),
                    ));
                }
                Some(k)
            }
            (Some(_), None) => None,
        }
    };
    Ok(Some(match efficacy {
        Some(k) => PhotometryPlan {
            spectrum: None,
            luminous_efficacy_lm_w: k,
        },
        None => PhotometryPlan::for_spectrum(spectrum.unwrap_or(Spectrum::AstmE490)),
    }))
}
