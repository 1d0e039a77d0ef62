//! The pinhole camera, its pixels and how a pixel weights the radiance over its area.
//!
//! Image-plane coordinates are in units of the focal length: the point (x, y) looks along
//! normalize(x, y, −1), and r² = x² + y², cos θ = 1/√(1 + r²).

//!
//! - [`pinhole`]: the camera and its pixel rectangles;
//! - [`weighting`]: the three ways a pixel weights radiance;
//! - [`regime`]: the sphere as the pinhole sees it, and the regime of the centre pixel;
//! - [`sensor`]: what the camera records, from the pixel's radiance to digital numbers.

pub mod pinhole;
pub mod regime;
pub mod sensor;
pub mod weighting;

pub use pinhole::{Camera, Rect};
pub use regime::{falloff_start_distance, plateau_end_distance, Regime, SphereView};
pub use weighting::Weighting;
