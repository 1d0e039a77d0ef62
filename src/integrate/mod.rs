//! Ways to integrate a pixel's footprint: closed forms, adaptive quadrature, sampling.

pub mod exact;
pub mod footprint;
pub mod footprint_fixed;
pub mod gauss_kronrod;
pub mod sampled;
pub mod sampling;
