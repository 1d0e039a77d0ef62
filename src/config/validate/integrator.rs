//! `[integrator]`: the method and its budget (tolerance, or samples, replicas and seed).

use super::Ctx;
use crate::config::raw::RawIntegrator;
use crate::error::ConfigError;
use crate::integrate::method::{IntegratorMethod, IntegratorPlan};
use crate::scene::surface::Surface;

/// Smallest relative tolerance the adaptive quadrature reaches on the shipped sunlit
/// configurations (half-moon, full-moon-lambert, sunlit-frames): at 1e-13 every frame and
/// pixel converges in under a second; at 3e-14 some frame pixels do not, at 2e-14 and below
/// every frame ends "not converged" after 4–70 s (docs/reliability.md).
pub const MIN_TOLERANCE: f64 = 1e-13;

/// Seconds one ray of a sampling integrator costs on one core (as outputs.rs estimates).
const SECONDS_PER_RAY: f64 = 3e-8;

/// A sampling run's centre-pixel curve: frames × samples rays, refused above
/// `MAX_FRAME_RAYS` with its estimated cost.
pub(super) fn curve_ray_budget(
    ctx: &Ctx,
    frames: u64,
    integrator: &IntegratorPlan,
) -> Result<(), ConfigError> {
    if !integrator.method.is_sampling() {
        return Ok(());
    }
    let rays = frames as f64 * integrator.samples as f64;
    if rays > super::MAX_FRAME_RAYS {
        return Err(ctx.err(
            "integrator.samples",
            format!(
                "{frames} frames × {} rays per pixel = {:.2e} rays, about {:.1} hours on one core; lunacam casts at most {:.0e} rays in a run: lower integrator.samples (or frames.count), or use method \"adaptive\"",
                integrator.samples,
                rays,
                rays * SECONDS_PER_RAY / 3600.0,
                super::MAX_FRAME_RAYS
            ),
        ));
    }
    Ok(())
}

pub(super) fn integrator(
    ctx: &Ctx,
    raw_int: Option<&RawIntegrator>,
    surface: &Surface,
) -> Result<IntegratorPlan, ConfigError> {
    let method = match raw_int.and_then(|i| i.method.as_deref()) {
        None => IntegratorMethod::Auto,
        Some(m) => IntegratorMethod::parse(m).ok_or_else(|| {
            ctx.err(
                "integrator.method",
                format!(
                    "unknown method {m:?}; allowed: {}",
                    IntegratorMethod::names()
                ),
            )
        })?,
    };
    if method == IntegratorMethod::Exact && surface.uniform_radiance().is_none() {
        return Err(ctx.err(
            "integrator.method",
            format!("\"exact\" needs a closed form, which exists only for surface model \"uniform\"; surface model `{}` uses \"adaptive\" (or \"auto\")", surface.name()),
        ));
    }
    let deterministic_exact = matches!(method, IntegratorMethod::Exact)
        || (method == IntegratorMethod::Auto && surface.uniform_radiance().is_some());
    let tol_present = raw_int.and_then(|i| i.tolerance).is_some();
    let samples_present = raw_int.and_then(|i| i.samples).is_some();
    let replicas_present = raw_int.and_then(|i| i.replicas).is_some();
    let seed_present = raw_int.and_then(|i| i.seed).is_some();
    let by = format!("integrator method `{}`", method.as_str());
    if method.is_sampling() {
        ctx.unused("integrator.tolerance", tol_present, &by)?;
    } else {
        ctx.unused("integrator.samples", samples_present, &by)?;
        ctx.unused("integrator.replicas", replicas_present, &by)?;
        ctx.unused("integrator.seed", seed_present, &by)?;
        if deterministic_exact {
            ctx.unused(
                "integrator.tolerance",
                tol_present,
                &format!("{by} for a uniform surface (closed forms are exact)"),
            )?;
        }
    }
    if !method.is_random() {
        ctx.unused("integrator.replicas", replicas_present, &by)?;
        ctx.unused("integrator.seed", seed_present, &by)?;
    }
    let tol = raw_int.and_then(|i| i.tolerance).unwrap_or(1e-10);
    if tol.is_finite() && tol > 0.0 && tol < MIN_TOLERANCE {
        return Err(ctx.err(
            "integrator.tolerance",
            format!(
                "{} is below what the footprint quadrature reaches in double precision: the reachable limit is {} (measured: at 2e-14 every frame of the sunlit configs ends \"not converged\" after seconds of work); allowed: [{}, 0.1]",
                super::num(tol),
                super::num(MIN_TOLERANCE),
                super::num(MIN_TOLERANCE)
            ),
        ));
    }
    let tolerance = ctx.in_range("integrator.tolerance", tol, MIN_TOLERANCE, 0.1, "relative")?;
    let samples = raw_int.and_then(|i| i.samples).unwrap_or(1 << 16);
    if method.is_sampling() && !(1..=(1i64 << 32)).contains(&samples) {
        return Err(ctx.err(
            "integrator.samples",
            format!(
                "must be a whole number from 1 to 2^32 = {} samples per pixel; got {samples}",
                1u64 << 32
            ),
        ));
    }
    let replicas = raw_int.and_then(|i| i.replicas).unwrap_or(16);
    if !(2..=1024).contains(&replicas) {
        return Err(ctx.err("integrator.replicas", format!("must be a whole number from 2 to 1024 (independent replicas give the standard error); got {replicas}")));
    }
    let seed = raw_int.and_then(|i| i.seed).unwrap_or(0);
    if seed < 0 {
        return Err(ctx.err(
            "integrator.seed",
            format!("must be a whole number ≥ 0; got {seed}"),
        ));
    }
    let integrator = IntegratorPlan {
        method,
        tolerance,
        samples: samples as u64,
        replicas: replicas as u32,
        seed: seed as u64,
    };

    Ok(integrator)
}
