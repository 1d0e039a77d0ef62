//! The integrator method a run uses for its pixels, its budget, and the one dispatch from a
//! method to the code that computes a pixel value ([`IntegratorPlan::pixel_value`]).
//!
//! Adding a method: one arm here (in [`IntegratorMethod`] with its name in
//! [`IntegratorMethod::TABLE`], or in [`Sampler`] with its name in [`Sampler::TABLE`]) and the
//! file that implements it.

use super::footprint::{Footprint, PixelValue};
pub use super::sampling::Sampler;
use serde::{Serialize, Serializer};

/// The method of `integrator.method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntegratorMethod {
    /// The closed form where the scene has one, else adaptive quadrature.
    Auto,
    /// The closed form (uniform surfaces only; validation refuses it otherwise).
    Exact,
    /// Adaptive Gauss–Kronrod quadrature of the footprint to the plan's tolerance.
    Adaptive,
    /// Ray casting through points of the pixel chosen by a [`Sampler`].
    Sampled(Sampler),
}

impl IntegratorMethod {
    /// The methods that are not samplers, and their names in a config; with
    /// [`Sampler::TABLE`] the one list that parsing, naming and the allowed values in error
    /// messages come from.
    pub const TABLE: [(IntegratorMethod, &'static str); 3] = [
        (IntegratorMethod::Auto, "auto"),
        (IntegratorMethod::Exact, "exact"),
        (IntegratorMethod::Adaptive, "adaptive"),
    ];

    /// Every method's name, in order: the fixed methods, then the samplers.
    fn all_names() -> impl Iterator<Item = &'static str> {
        Self::TABLE
            .iter()
            .map(|(_, n)| *n)
            .chain(Sampler::TABLE.iter().map(|(_, n)| *n))
    }

    /// The allowed names, quoted and comma-separated, for error messages.
    pub fn names() -> String {
        Self::all_names()
            .map(|n| format!("{n:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The method's name in a config.
    pub fn as_str(self) -> &'static str {
        match self {
            IntegratorMethod::Sampled(s) => s.as_str(),
            m => Self::TABLE
                .iter()
                .find(|(t, _)| *t == m)
                .map(|(_, n)| *n)
                .expect("every fixed method is in IntegratorMethod::TABLE"),
        }
    }

    /// The method named `s` in a config (`integrator.method`), None if no method has that name.
    pub fn parse(s: &str) -> Option<IntegratorMethod> {
        Self::TABLE
            .iter()
            .find(|(_, n)| *n == s)
            .map(|(m, _)| *m)
            .or_else(|| Sampler::parse(s).map(IntegratorMethod::Sampled))
    }

    /// The sampler of a sampling method.
    pub fn sampler(self) -> Option<Sampler> {
        match self {
            IntegratorMethod::Sampled(s) => Some(s),
            IntegratorMethod::Auto | IntegratorMethod::Exact | IntegratorMethod::Adaptive => None,
        }
    }

    /// Whether the method samples points (a [`Sampler`]) rather than integrating exactly or
    /// adaptively.
    pub fn is_sampling(self) -> bool {
        self.sampler().is_some()
    }

    /// Whether the method's points are random: replicas and seed apply, and the error is a
    /// standard error.
    pub fn is_random(self) -> bool {
        self.sampler().is_some_and(Sampler::is_random)
    }
}

impl Serialize for IntegratorMethod {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

/// The `[integrator]` table: the method and its budget.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IntegratorPlan {
    /// Which integrator computes the pixel value.
    pub method: IntegratorMethod,
    /// Relative tolerance of the adaptive quadrature.
    pub tolerance: f64,
    /// Sample budget per pixel (sampling methods).
    pub samples: u64,
    /// Independent replicas for the standard error (random methods).
    pub replicas: u32,
    /// Seed of the random and scrambled samplers; each replica's seed derives from it.
    pub seed: u64,
}

impl IntegratorPlan {
    /// The pixel value of footprint `fp` by the plan's method and budget: the one dispatch
    /// from a method to its code. `exact` gives the closed form where the scene has one
    /// (asked only by `auto` and `exact`).
    pub fn pixel_value(&self, fp: &Footprint, exact: impl FnOnce() -> Option<f64>) -> PixelValue {
        match self.method {
            IntegratorMethod::Auto | IntegratorMethod::Exact => match exact() {
                Some(v) => PixelValue::exact(v),
                None => fp.pixel_value(self.tolerance),
            },
            IntegratorMethod::Adaptive => fp.pixel_value(self.tolerance),
            IntegratorMethod::Sampled(s) => {
                super::sampled::sampled_value(fp, s, self.samples, self.replicas, self.seed)
            }
        }
    }

    /// The integrator actually used, e.g. "exact (closed form)" or "adaptive Gauss–Kronrod
    /// (tolerance 1e-10)"; `uniform_surface`: the surface has a closed form (auto → exact).
    pub fn label(&self, uniform_surface: bool) -> String {
        use IntegratorMethod as M;
        match self.method {
            M::Auto | M::Exact if uniform_surface => "exact (closed form)".into(),
            M::Auto | M::Adaptive | M::Exact => {
                format!("adaptive Gauss–Kronrod (tolerance {:e})", self.tolerance)
            }
            M::Sampled(s) => format!(
                "{} ({} samples, {} replicas, seed {})",
                s.as_str(),
                self.samples,
                self.replicas,
                self.seed
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_names_every_method_once() {
        let names: Vec<&str> = IntegratorMethod::TABLE.iter().map(|(_, n)| *n).collect();
        for (i, (m, n)) in IntegratorMethod::TABLE.iter().enumerate() {
            assert_eq!(IntegratorMethod::parse(n), Some(*m));
            assert_eq!(m.as_str(), *n);
            assert!(!names[..i].contains(n), "{n} twice");
        }
        for s in Sampler::ALL {
            assert!(IntegratorMethod::parse(s.as_str()) == Some(IntegratorMethod::Sampled(s)));
        }
        assert_eq!(
            IntegratorMethod::names(),
            "\"auto\", \"exact\", \"adaptive\", \"grid\", \"gauss-legendre\", \"random\", \"stratified\", \"sobol\""
        );
        assert_eq!(IntegratorMethod::parse("nope"), None);
    }
}
