//! Numerical building blocks that know nothing of cameras or spheres: Chebyshev
//! interpolation ([`chebyshev`]), double-double
//! arithmetic ([`dd`]), compensated summation ([`sum`]), random streams ([`rng`]),
//! scrambled Sobol' points ([`sobol`]), Gauss–Legendre rules ([`gauss_legendre`]) and number
//! formatting ([`fmt`]).

pub mod chebyshev;
pub mod dd;
pub mod fmt;
pub mod gauss_legendre;
pub mod rng;
pub mod series;
pub mod sobol;
pub mod sum;
