//! Derivative machinery: the [`Scalar`] trait and a recorded tape of scalar operations that gives
//! exact sparse Jacobians and Hessians of any function written against it.

pub mod scalar;

pub use scalar::Scalar;

#[cfg(test)]
mod coherence_probe {
    use super::Scalar;
    #[derive(Clone, Copy, Debug)]
    struct Probe(f64);
    impl std::ops::Add for Probe { type Output = Self; fn add(self, o: Self) -> Self { Probe(self.0 + o.0) } }
    impl std::ops::Sub for Probe { type Output = Self; fn sub(self, o: Self) -> Self { Probe(self.0 - o.0) } }
    impl std::ops::Mul for Probe { type Output = Self; fn mul(self, o: Self) -> Self { Probe(self.0 * o.0) } }
    impl std::ops::Div for Probe { type Output = Self; fn div(self, o: Self) -> Self { Probe(self.0 / o.0) } }
    impl std::ops::Neg for Probe { type Output = Self; fn neg(self) -> Self { Probe(-self.0) } }
    impl std::ops::Add<f64> for Probe { type Output = Self; fn add(self, o: f64) -> Self { Probe(self.0 + o) } }
    impl std::ops::Sub<f64> for Probe { type Output = Self; fn sub(self, o: f64) -> Self { Probe(self.0 - o) } }
    impl std::ops::Mul<f64> for Probe { type Output = Self; fn mul(self, o: f64) -> Self { Probe(self.0 * o) } }
    impl std::ops::Div<f64> for Probe { type Output = Self; fn div(self, o: f64) -> Self { Probe(self.0 / o) } }
    impl std::ops::AddAssign for Probe { fn add_assign(&mut self, o: Self) { self.0 += o.0 } }
    impl std::ops::SubAssign for Probe { fn sub_assign(&mut self, o: Self) { self.0 -= o.0 } }
    impl std::ops::MulAssign for Probe { fn mul_assign(&mut self, o: Self) { self.0 *= o.0 } }
    impl Scalar for Probe {
        fn constant(c: f64) -> Self { Probe(c) }
        fn value(self) -> f64 { self.0 }
        fn sin(self) -> Self { Probe(self.0.sin()) }
        fn cos(self) -> Self { Probe(self.0.cos()) }
        fn sqrt(self) -> Self { Probe(self.0.sqrt()) }
    }
    fn sq<T: Scalar>(x: T) -> T { x * x + 1.0 }
    #[test]
    fn all_three_kinds() {
        assert_eq!(sq(2.0_f64), 5.0);
        assert_eq!(sq(Probe(2.0)).0, 5.0);
        let d = sq(num_dual::Dual64::new(2.0, 1.0));
        assert_eq!(d.eps, 4.0);
    }
}
