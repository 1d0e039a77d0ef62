//! `[integrator]`: the method and its budget (tolerance, or samples, replicas and seed).

use super::Ctx;
use crate::config::raw::RawIntegrator;
use crate::error::ConfigError;
use crate::integrate::method::{IntegratorMethod, IntegratorPlan};
use crate::scene::surface::Surface;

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
    let tolerance = ctx.in_range(
        "integrator.tolerance",
        raw_int.and_then(|i| i.tolerance).unwrap_or(1e-10),
        1e-15,
        0.1,
        "relative",
    )?;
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
