//! What the camera looks at: the body (a sphere), the sun, and the surface's reflectance law.

pub mod sphere;
pub mod sun;
pub mod surface;

pub use sun::Sun;
pub use surface::Surface;
