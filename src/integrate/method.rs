//! The integrator method a run uses for its pixels, its budget, and the one dispatch from a
//! method to the code that computes a pixel value ([`IntegratorPlan::pixel_value`]).
//!
//! Adding a method: one arm here (in [`IntegratorMethod`] or [`Sampler`], with its name in
//! [`IntegratorMethod::TABLE`]) and the file that implements it.

use super::footprint::{Footprint, PixelValue};
use serde::{Serialize, Serializer};

/// How a sampling method chooses its points (see [`super::sampling`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampler {
    /// n×n midpoint rule, n = ⌊√samples⌋.
    Grid,
    /// n×n Gauss–Legendre product rule, n = ⌊√samples⌋.
    GaussLegendre,
    /// Independent uniform points (plain Monte Carlo).
    Random,
    /// Jittered n×n stratification per replica.
    Stratified,
    /// Owen-scrambled 2-D Sobol' net per replica, power-of-two count.
    Sobol,
}

impl Sampler {
    /// Every sampler, in the order of [`IntegratorMethod::TABLE`].
    pub const ALL: [Sampler; 5] = [
        Sampler::Grid,
        Sampler::GaussLegendre,
        Sampler::Random,
        Sampler::Stratified,
        Sampler::Sobol,
    ];

    /// Whether the points are random (replicas and seed apply; the error is a standard error).
    pub fn is_random(self) -> bool {
        match self {
            Sampler::Grid | Sampler::GaussLegendre => false,
            Sampler::Random | Sampler::Stratified | Sampler::Sobol => true,
        }
    }

    /// The method's name in a config, e.g. "gauss-legendre".
    pub fn as_str(self) -> &'static str {
        IntegratorMethod::Sampled(self).as_str()
    }
}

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
    /// Every method and its name in a config: the one list that parsing, naming and the
    /// allowed values in error messages come from.
    pub const TABLE: [(IntegratorMethod, &'static str); 8] = [
        (IntegratorMethod::Auto, "auto"),
        (IntegratorMethod::Exact, "exact"),
        (IntegratorMethod::Adaptive, "adaptive"),
        (IntegratorMethod::Sampled(Sampler::Grid), "grid"),
        (
            IntegratorMethod::Sampled(Sampler::GaussLegendre),
            "gauss-legendre",
        ),
        (IntegratorMethod::Sampled(Sampler::Random), "random"),
        (IntegratorMethod::Sampled(Sampler::Stratified), "stratified"),
        (IntegratorMethod::Sampled(Sampler::Sobol), "sobol"),
    ];

    /// The allowed names, quoted and comma-separated, for error messages.
    pub fn names() -> String {
        Self::TABLE
            .iter()
            .map(|(_, n)| format!("{n:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The method's name in a config.
    pub fn as_str(self) -> &'static str {
        Self::TABLE
            .iter()
            .find(|(m, _)| *m == self)
            .map(|(_, n)| *n)
            .expect("every method is in IntegratorMethod::TABLE")
    }

    /// The method named `s` in a config (`integrator.method`), None if no method has that name.
    pub fn parse(s: &str) -> Option<IntegratorMethod> {
        Self::TABLE.iter().find(|(_, n)| *n == s).map(|(m, _)| *m)
    }

    /// The sampler of a sampling method.
    pub fn sampler(self) -> Option<Sampler> {
        match self {
            IntegratorMethod::Sampled(s) => Some(s),
            IntegratorMethod::Auto | IntegratorMethod::Exact | IntegratorMethod::Adaptive => None,
        }
    }

    pub fn is_sampling(self) -> bool {
        self.sampler().is_some()
    }

    pub fn is_random(self) -> bool {
        self.sampler().is_some_and(Sampler::is_random)
    }
}

impl Serialize for IntegratorMethod {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IntegratorPlan {
    pub method: IntegratorMethod,
    /// Relative tolerance of the adaptive quadrature.
    pub tolerance: f64,
    /// Sample budget per pixel (sampling methods).
    pub samples: u64,
    /// Independent replicas for the standard error (random methods).
    pub replicas: u32,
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
