//! Ways to integrate a pixel's footprint: closed forms ([`exact`]), adaptive quadrature
//! ([`footprint`] on [`gauss_kronrod`]), sampling ([`sampling`], [`sampled`]), and the
//! brute-force ray-casting reference ([`raycast`]), and the double-double references of the
//! closed forms and sunlit integrals ([`dd_reference`]: the stress table and the run checks).
//! The default sunlit path is `footprint_fixed` (fixed rules on exact breakpoints), which hands
//! the ratio laws' centred pixel and whole disk to `footprint_arcs` (the azimuth integral in
//! closed form; its ψ panels and their gradings in `footprint_arcs_grading`), Lambert frames
//! with the irradiance weighting to `footprint_lambert` (closed-form radial integral) but for
//! a centred pixel wholly on the disk (`footprint_arcs` again), and the full frames'
//! off-centre pixels wholly on the day side to `footprint_interior` (a tensor rule in (x, y)).
//! [`method`] names the method a run uses.

pub mod dd_reference;
pub mod exact;
pub mod footprint;
mod footprint_arcs;
mod footprint_arcs_grading;
pub mod footprint_fixed;
mod footprint_interior;
mod footprint_lambert;
pub mod gauss_kronrod;
pub mod method;
pub mod raycast;
pub mod sampled;
pub mod sampling;
