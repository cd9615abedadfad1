//! The numbers under everything else: small dense linear algebra (`linalg`), sines and
//! cosines in lanes (`trig`), the arithmetic a fused kernel is written in, for one `f64` or a
//! pack of four ([`lanes`]), slices in AVX2 registers or plain loops, bit for bit (`simd`), the trial's sample grid ([`grid`]), seeded random streams
//! ([`random`]) and Krylov methods for maps known by their action ([`krylov`]). Nothing here
//! knows of robots.

pub mod grid;
pub mod krylov;
pub mod lanes;
pub(crate) mod linalg;
pub mod random;
pub(crate) mod simd;
pub mod solve;
pub(crate) mod trig;
