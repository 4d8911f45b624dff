//! The world a mission is flown in: the PTEM threat map ([`ptem`], Eq. 3.10–3.38), hard zones
//! ([`zones`], parry2d-f64) and the targets' motion ([`target`]). Terrain is the prediction's
//! ([`crate::predict`]), the only stage that uses it.

pub mod ptem;
pub mod target;
pub mod zones;
