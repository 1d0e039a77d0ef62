//! Numerical building blocks that know nothing of cameras or spheres: double-double
//! arithmetic ([`dd`]) and number formatting ([`fmt`]).

pub mod dd;
pub mod fmt;
