//! The scalar abstraction that every model and constraint function is generic over.
//!
//! A function written once against [`Scalar`] runs on plain `f64` (fast evaluation), on the
//! recording type [`crate::ad::AVar`] (to build a [`crate::ad::Tape`] with exact derivatives), and on any of
//! num-dual's dual numbers (an independent, exact oracle for derivative tests).

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

use num_dual::DualNum;

/// A real number type: the arithmetic, the few elementary functions the dynamics need, and a way
/// back to the primal value.
pub trait Scalar:
    Copy
    + Debug
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
{
    /// A constant (carries no derivative).
    fn constant(c: f64) -> Self;
    /// The primal value.
    fn value(self) -> f64;
    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Zero.
    fn zero() -> Self {
        Self::constant(0.0)
    }
    /// One.
    fn one() -> Self {
        Self::constant(1.0)
    }
    /// Sine and cosine together.
    fn sin_cos(self) -> (Self, Self) {
        (self.sin(), self.cos())
    }
}

impl<T: DualNum<f64> + Copy> Scalar for T {
    fn constant(c: f64) -> Self {
        T::from(c)
    }
    fn value(self) -> f64 {
        self.re()
    }
    fn sin(self) -> Self {
        DualNum::sin(&self)
    }
    fn cos(self) -> Self {
        DualNum::cos(&self)
    }
    fn sqrt(self) -> Self {
        DualNum::sqrt(&self)
    }
}
