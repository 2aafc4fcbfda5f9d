//! The scalar types the kernels run in.

use nalgebra::RealField;

/// A floating-point scalar: `f32` (Cortex-M4F class boards, single-precision FPU)
/// or `f64` (host, Cortex-M7 with a double-precision FPU).
///
/// Every kernel in ergo-core is generic over `Real`; literature constants are
/// stored as `f64` and converted with [`real`].
pub trait Real: RealField + Copy {}

impl<T: RealField + Copy> Real for T {}

/// Converts an `f64` constant to the kernel scalar (rounding to nearest for `f32`).
#[inline]
pub fn real<T: Real>(x: f64) -> T {
    nalgebra::convert(x)
}
