//! The floating-point type of the networks and the optimiser: float32 by default, as the
//! thesis's TensorFlow code ran, float64 as a setting (the gradient checks use it).
//!
//! Everything around the networks stays float64: observations and the normaliser, the rollout's
//! values, GAE, the loss statistics and every logged number. The parameters, the Adam moments,
//! activations, gradients and the per-sample training columns are `T`; the element-wise parts
//! of the losses (log-probabilities, ratios, softmax, sigmoid) are evaluated in float64 from
//! the network's `T` outputs and their gradients rounded to `T`.

use std::fmt;
use std::iter::Sum;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};
use std::str::FromStr;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// Precision of the networks and the optimiser (`precision = "f32" | "f64"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    /// float32 (default; the original code's TensorFlow default).
    #[default]
    F32,
    /// float64 (reference; the gradient checks run in it).
    F64,
}

impl Precision {
    /// Both precisions, in CLI order.
    pub const ALL: [Precision; 2] = [Precision::F32, Precision::F64];

    /// CLI name (`f32`, `f64`).
    pub fn as_str(self) -> &'static str {
        match self {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        }
    }
}

impl fmt::Display for Precision {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// An unknown precision name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown precision {name:?} (valid: f32, f64)")]
pub struct UnknownPrecision {
    /// The name given.
    pub name: String,
}

impl FromStr for Precision {
    type Err = UnknownPrecision;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL.into_iter().find(|p| p.as_str() == s).ok_or_else(|| UnknownPrecision { name: s.to_string() })
    }
}

/// f32 or f64: the arithmetic the network code needs, conversions to and from f64, and the
/// vectorised tanh of `kernels.rs` for this type.
pub trait Float:
    nalgebra::RealField
    + super::gemm::GemmScalar
    + super::gemm::DirectScalar
    + Copy
    + Default
    + fmt::Debug
    + fmt::Display
    + Send
    + Sync
    + Serialize
    + DeserializeOwned
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + Sum
    + 'static
{
    /// The precision this type stands for.
    const PRECISION: Precision;
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// Nearest value of this type.
    fn of_f64(x: f64) -> Self;
    /// Exact widening (f32) or identity (f64).
    fn as_f64(self) -> f64;
    /// a·b + c with one rounding.
    fn fma(self, b: Self, c: Self) -> Self;
    /// Square root.
    fn root(self) -> Self;
    /// tanh of one value with the kernel's formula (`fused`: with FMA).
    fn tanh_kernel(self, fused: bool) -> Self;
}

/// The two implementations, differing only in the type, its precision and its tanh.
macro_rules! impl_float {
    ($t:ty, $precision:expr, $tanh:path) => {
        impl Float for $t {
            const PRECISION: Precision = $precision;
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            #[inline(always)]
            fn of_f64(x: f64) -> Self {
                x as $t
            }
            #[inline(always)]
            fn as_f64(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn fma(self, b: Self, c: Self) -> Self {
                self.mul_add(b, c)
            }
            #[inline(always)]
            fn root(self) -> Self {
                self.sqrt()
            }
            #[inline(always)]
            fn tanh_kernel(self, fused: bool) -> Self {
                $tanh(self, fused)
            }
        }
    };
}

impl_float!(f32, Precision::F32, super::kernels::tanh_f32);
impl_float!(f64, Precision::F64, super::kernels::tanh_f64);

/// `src` converted element-wise into `dst` (same length).
pub fn convert_into<T: Float>(src: &[f64], dst: &mut [T]) {
    for (d, s) in dst.iter_mut().zip(src) {
        *d = T::of_f64(*s);
    }
}
