//! Reproducible noise: one ChaCha8 stream per entity, platform-stable Gaussians.
//!
//! Every entity's generator is `ChaCha8Rng::seed_from_u64(mission seed)` with
//! `set_stream(FNV-1a(entity name))`, so adding or reordering entities never changes another's
//! noise. Gaussians use Box–Muller with `libm` (`ln`, `sqrt`, `sincos`), whose results do not
//! depend on the platform's libm, so the bits are the same everywhere.
//!
//! ## Resolutions of ambiguities
//!
//! The crate docs list these with one line and a link each.
//!
//! - **Noise**: ChaCha8Rng seeded with the mission seed, stream = FNV-1a of the entity name;
//!   Box–Muller with libm.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

/// 64-bit FNV-1a of a name: the stream id of an entity.
pub fn stream_id(name: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in name.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// An entity's noise source.
#[derive(Debug, Clone)]
pub struct Noise {
    rng: ChaCha8Rng,
}

impl Noise {
    pub fn new(seed: u64, entity: &str) -> Noise {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream_id(entity));
        Noise { rng }
    }

    /// Uniform in (0, 1].
    fn unit(&mut self) -> f64 {
        ((self.rng.next_u64() >> 11) as f64 + 1.0) * (1.0 / (1u64 << 53) as f64)
    }

    /// Two independent standard normal samples (Box–Muller).
    pub fn normal_pair(&mut self) -> [f64; 2] {
        let u1 = self.unit();
        let u2 = self.unit();
        let r = libm::sqrt(-2.0 * libm::log(u1));
        let (s, c) = libm::sincos(2.0 * std::f64::consts::PI * u2);
        [r * c, r * s]
    }
}
