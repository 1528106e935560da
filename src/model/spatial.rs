//! Small fixed-size algebra for the generic dynamics: 3-vectors over any [`Scalar`], constant
//! (`f64`) rotations, joint axes with cheap special cases for the coordinate axes, and spatial
//! motion/force vectors as pairs of 3-vectors. Everything here is branch-free in the scalar
//! values; the only branches are on constant model structure (which axis, identity or not).

use crate::ad::Scalar;

/// A 3-vector.
pub(crate) type V3<T> = [T; 3];

/// A spatial vector `(angular, linear)`: a motion (angular velocity, linear velocity of the frame
/// origin) or a force (moment about the frame origin, force), in body coordinates.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Spatial<T> {
    pub ang: V3<T>,
    pub lin: V3<T>,
}

impl<T: Scalar> Spatial<T> {
    /// The zero vector.
    #[inline]
    pub fn zero() -> Self {
        Spatial { ang: zero3(), lin: zero3() }
    }
}

/// The zero vector.
#[inline]
pub(crate) fn zero3<T: Scalar>() -> V3<T> {
    [T::zero(), T::zero(), T::zero()]
}

/// A constant vector.
#[inline]
pub(crate) fn const3<T: Scalar>(c: &[f64; 3]) -> V3<T> {
    [T::constant(c[0]), T::constant(c[1]), T::constant(c[2])]
}

/// `a + b`.
#[inline]
pub(crate) fn add3<T: Scalar>(a: V3<T>, b: V3<T>) -> V3<T> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `a + c` with a constant `c`.
#[inline]
pub(crate) fn add_const3<T: Scalar>(a: V3<T>, c: &[f64; 3]) -> V3<T> {
    [a[0] + c[0], a[1] + c[1], a[2] + c[2]]
}

/// `a - b`.
#[inline]
pub(crate) fn sub3<T: Scalar>(a: V3<T>, b: V3<T>) -> V3<T> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a s`.
#[inline]
pub(crate) fn scale3<T: Scalar>(a: V3<T>, s: T) -> V3<T> {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// `a c` with a constant `c`.
#[inline]
pub(crate) fn scale_const3<T: Scalar>(a: V3<T>, c: f64) -> V3<T> {
    [a[0] * c, a[1] * c, a[2] * c]
}

/// `a . b`.
#[inline]
pub(crate) fn dot3<T: Scalar>(a: V3<T>, b: V3<T>) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a x b`.
#[inline]
pub(crate) fn cross<T: Scalar>(a: V3<T>, b: V3<T>) -> V3<T> {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// `a x c` with a constant `c`.
#[inline]
pub(crate) fn cross_const<T: Scalar>(a: V3<T>, c: &[f64; 3]) -> V3<T> {
    [a[1] * c[2] - a[2] * c[1], a[2] * c[0] - a[0] * c[2], a[0] * c[1] - a[1] * c[0]]
}

/// `c x a` with a constant `c`.
#[inline]
pub(crate) fn const_cross<T: Scalar>(c: &[f64; 3], a: V3<T>) -> V3<T> {
    [a[2] * c[1] - a[1] * c[2], a[0] * c[2] - a[2] * c[0], a[1] * c[0] - a[0] * c[1]]
}

/// A constant 3x3 matrix, row-major.
pub(crate) type Mat3 = [[f64; 3]; 3];

/// The identity.
pub(crate) const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// `m v` for a constant `m`.
#[inline]
pub(crate) fn mat_vec<T: Scalar>(m: &Mat3, v: V3<T>) -> V3<T> {
    [
        v[0] * m[0][0] + v[1] * m[0][1] + v[2] * m[0][2],
        v[0] * m[1][0] + v[1] * m[1][1] + v[2] * m[1][2],
        v[0] * m[2][0] + v[1] * m[2][1] + v[2] * m[2][2],
    ]
}

/// `m^T v` for a constant `m`.
#[inline]
pub(crate) fn mat_t_vec<T: Scalar>(m: &Mat3, v: V3<T>) -> V3<T> {
    [
        v[0] * m[0][0] + v[1] * m[1][0] + v[2] * m[2][0],
        v[0] * m[0][1] + v[1] * m[1][1] + v[2] * m[2][1],
        v[0] * m[0][2] + v[1] * m[1][2] + v[2] * m[2][2],
    ]
}

/// Product of constant matrices.
pub(crate) fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out = [[0.0; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    out
}

/// Transpose of a constant matrix.
pub(crate) fn transpose(a: &Mat3) -> Mat3 {
    let mut out = [[0.0; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = a[j][i];
        }
    }
    out
}

/// The rotation of URDF's `rpy` (fixed-axis roll, pitch, yaw): `Rz(yaw) Ry(pitch) Rx(roll)`.
pub(crate) fn rpy_matrix(rpy: [f64; 3]) -> Mat3 {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// A constant rotation that is either exactly the identity (then applying it costs nothing) or a
/// general matrix.
#[derive(Clone, Debug)]
pub(crate) enum ConstRotation {
    Identity,
    Matrix(Mat3),
}

impl ConstRotation {
    /// Classifies `m` (identity within 1e-12).
    pub fn new(m: Mat3) -> Self {
        let off = (0..3)
            .flat_map(|i| (0..3).map(move |j| (i, j)))
            .map(|(i, j)| (m[i][j] - IDENTITY[i][j]).abs())
            .fold(0.0, f64::max);
        if off < 1e-12 {
            ConstRotation::Identity
        } else {
            ConstRotation::Matrix(m)
        }
    }

    /// `R v`.
    #[inline]
    pub fn apply<T: Scalar>(&self, v: V3<T>) -> V3<T> {
        match self {
            ConstRotation::Identity => v,
            ConstRotation::Matrix(m) => mat_vec(m, v),
        }
    }

    /// `R^T v`.
    #[inline]
    pub fn apply_inv<T: Scalar>(&self, v: V3<T>) -> V3<T> {
        match self {
            ConstRotation::Identity => v,
            ConstRotation::Matrix(m) => mat_t_vec(m, v),
        }
    }
}

/// A unit joint axis; the coordinate axes get cheaper special cases.
#[derive(Clone, Debug)]
pub(crate) enum Axis {
    X,
    Y,
    Z,
    General([f64; 3]),
}

impl Axis {
    /// Classifies a unit vector.
    pub fn new(a: [f64; 3]) -> Self {
        let near = |e: [f64; 3]| (0..3).all(|k| (a[k] - e[k]).abs() < 1e-12);
        if near([1.0, 0.0, 0.0]) {
            Axis::X
        } else if near([0.0, 1.0, 0.0]) {
            Axis::Y
        } else if near([0.0, 0.0, 1.0]) {
            Axis::Z
        } else {
            Axis::General(a)
        }
    }

    /// The unit vector.
    pub fn vector(&self) -> [f64; 3] {
        match self {
            Axis::X => [1.0, 0.0, 0.0],
            Axis::Y => [0.0, 1.0, 0.0],
            Axis::Z => [0.0, 0.0, 1.0],
            Axis::General(a) => *a,
        }
    }

    /// `s a`.
    #[inline]
    pub fn scaled<T: Scalar>(&self, s: T) -> V3<T> {
        let z = T::zero();
        match self {
            Axis::X => [s, z, z],
            Axis::Y => [z, s, z],
            Axis::Z => [z, z, s],
            Axis::General(a) => [s * a[0], s * a[1], s * a[2]],
        }
    }

    /// `v + s a`.
    #[inline]
    pub fn add_scaled<T: Scalar>(&self, v: V3<T>, s: T) -> V3<T> {
        let [x, y, z] = v;
        match self {
            Axis::X => [x + s, y, z],
            Axis::Y => [x, y + s, z],
            Axis::Z => [x, y, z + s],
            Axis::General(a) => [x + s * a[0], y + s * a[1], z + s * a[2]],
        }
    }

    /// `a . v`.
    #[inline]
    pub fn dot<T: Scalar>(&self, v: V3<T>) -> T {
        match self {
            Axis::X => v[0],
            Axis::Y => v[1],
            Axis::Z => v[2],
            Axis::General(a) => v[0] * a[0] + v[1] * a[1] + v[2] * a[2],
        }
    }

    /// `v x (s a)`.
    #[inline]
    pub fn cross_from_left<T: Scalar>(&self, v: V3<T>, s: T) -> V3<T> {
        let [x, y, z] = v;
        match self {
            Axis::X => [T::zero(), z * s, -(y * s)],
            Axis::Y => [-(z * s), T::zero(), x * s],
            Axis::Z => [y * s, -(x * s), T::zero()],
            Axis::General(a) => scale3(cross_const(v, a), s),
        }
    }

    /// `Rot(a, angle) v`, given `c = cos(angle)`, `s = sin(angle)`.
    #[inline]
    pub fn rotate<T: Scalar>(&self, c: T, s: T, v: V3<T>) -> V3<T> {
        let [x, y, z] = v;
        match self {
            Axis::X => [x, c * y - s * z, s * y + c * z],
            Axis::Y => [c * x + s * z, y, c * z - s * x],
            Axis::Z => [c * x - s * y, s * x + c * y, z],
            Axis::General(a) => rodrigues(a, c, s, v),
        }
    }

    /// `Rot(a, angle)^T v`.
    #[inline]
    pub fn rotate_inv<T: Scalar>(&self, c: T, s: T, v: V3<T>) -> V3<T> {
        let [x, y, z] = v;
        match self {
            Axis::X => [x, c * y + s * z, c * z - s * y],
            Axis::Y => [c * x - s * z, y, s * x + c * z],
            Axis::Z => [c * x + s * y, c * y - s * x, z],
            Axis::General(a) => rodrigues(a, c, -s, v),
        }
    }
}

/// Rodrigues' formula `v c + (a x v) s + a (a . v)(1 - c)`.
#[inline]
fn rodrigues<T: Scalar>(a: &[f64; 3], c: T, s: T, v: V3<T>) -> V3<T> {
    let axv = const_cross(a, v);
    let k = (v[0] * a[0] + v[1] * a[1] + v[2] * a[2]) * (-c + 1.0);
    [v[0] * c + axv[0] * s + k * a[0], v[1] * c + axv[1] * s + k * a[1], v[2] * c + axv[2] * s + k * a[2]]
}
