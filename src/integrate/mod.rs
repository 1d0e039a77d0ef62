//! Ways to integrate a pixel's footprint: closed forms ([`exact`]), adaptive quadrature
//! ([`footprint`] on [`gauss_kronrod`]), sampling ([`sampling`], [`sampled`]), and the
//! brute-force ray-casting reference ([`raycast`]), and the double-double references of the
//! closed forms and sunlit integrals ([`dd_reference`]: the stress table and the run checks).
//! [`method`] names the method a run uses.

pub mod dd_reference;
pub mod exact;
pub mod footprint;
pub mod footprint_fixed;
mod footprint_interior;
mod footprint_lambert;
pub mod gauss_kronrod;
pub mod method;
pub mod raycast;
pub mod sampled;
pub mod sampling;
