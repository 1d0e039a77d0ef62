//! The integrator method a run uses for its pixels, and its budget.

use serde::Serialize;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum IntegratorMethod {
    Auto,
    Exact,
    Adaptive,
    Grid,
    GaussLegendre,
    Random,
    Stratified,
    Sobol,
}

impl IntegratorMethod {
    pub const NAMES: &'static str = "\"auto\", \"exact\", \"adaptive\", \"grid\", \"gauss-legendre\", \"random\", \"stratified\", \"sobol\"";
    pub fn as_str(self) -> &'static str {
        match self {
            IntegratorMethod::Auto => "auto",
            IntegratorMethod::Exact => "exact",
            IntegratorMethod::Adaptive => "adaptive",
            IntegratorMethod::Grid => "grid",
            IntegratorMethod::GaussLegendre => "gauss-legendre",
            IntegratorMethod::Random => "random",
            IntegratorMethod::Stratified => "stratified",
            IntegratorMethod::Sobol => "sobol",
        }
    }
    /// The method named `s` in a config (`integrator.method`), None if no method has that name.
    pub fn parse(s: &str) -> Option<IntegratorMethod> {
        Some(match s {
            "auto" => IntegratorMethod::Auto,
            "exact" => IntegratorMethod::Exact,
            "adaptive" => IntegratorMethod::Adaptive,
            "grid" => IntegratorMethod::Grid,
            "gauss-legendre" => IntegratorMethod::GaussLegendre,
            "random" => IntegratorMethod::Random,
            "stratified" => IntegratorMethod::Stratified,
            "sobol" => IntegratorMethod::Sobol,
            _ => return None,
        })
    }
    pub fn is_sampling(self) -> bool {
        matches!(
            self,
            IntegratorMethod::Grid
                | IntegratorMethod::GaussLegendre
                | IntegratorMethod::Random
                | IntegratorMethod::Stratified
                | IntegratorMethod::Sobol
        )
    }
    pub fn is_random(self) -> bool {
        matches!(
            self,
            IntegratorMethod::Random | IntegratorMethod::Stratified | IntegratorMethod::Sobol
        )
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
    /// The integrator actually used, e.g. "exact (closed form)" or "adaptive Gauss–Kronrod
    /// (tolerance 1e-10)"; `uniform_surface`: the surface has a closed form (auto → exact).
    pub fn label(&self, uniform_surface: bool) -> String {
        use IntegratorMethod as M;
        match self.method {
            M::Auto | M::Exact if uniform_surface => "exact (closed form)".into(),
            M::Auto | M::Adaptive | M::Exact => {
                format!("adaptive Gauss–Kronrod (tolerance {:e})", self.tolerance)
            }
            m => format!(
                "{} ({} samples, {} replicas, seed {})",
                m.as_str(),
                self.samples,
                self.replicas,
                self.seed
            ),
        }
    }
}
