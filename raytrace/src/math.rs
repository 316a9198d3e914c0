//! Scalar maths generic over the precision: `Real` (f32 or f64) and the vector `V3<R>`.
//!
//! The tracer is written once over `Real`, so that the fast techniques run in f32 and the
//! reference runs the very same code in f64.

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// A floating-point precision the tracer runs in.
pub trait Real:
    Copy
    + Debug
    + PartialOrd
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
{
    /// Zero.
    const ZERO: Self;
    /// One.
    const ONE: Self;
    /// Positive infinity.
    const INFINITY: Self;
    /// Machine epsilon (the gap after 1).
    const EPSILON: Self;
    /// Converts from f64 (rounding).
    fn of(x: f64) -> Self;
    /// Widens to f64 (exact).
    fn f64(self) -> f64;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// The larger (NaN-ignoring, as `f64::max`).
    fn max(self, o: Self) -> Self;
    /// The smaller (NaN-ignoring, as `f64::min`).
    fn min(self, o: Self) -> Self;
    /// `self * a + b`, one rounding.
    fn mul_add(self, a: Self, b: Self) -> Self;
    /// Power: in f32 `multic::pow::pow_f32` (the kernel language's `pow`, within one unit in
    /// the last place), in f64 `f64::powf`.
    fn powf(self, e: Self) -> Self;
    /// Whether finite.
    fn is_finite(self) -> bool;
}

macro_rules! real {
    ($t:ty, $pow:path) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const INFINITY: Self = <$t>::INFINITY;
            const EPSILON: Self = <$t>::EPSILON;
            #[inline(always)]
            fn of(x: f64) -> Self {
                x as $t
            }
            #[inline(always)]
            fn f64(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                <$t>::sqrt(self)
            }
            #[inline(always)]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline(always)]
            fn max(self, o: Self) -> Self {
                <$t>::max(self, o)
            }
            #[inline(always)]
            fn min(self, o: Self) -> Self {
                <$t>::min(self, o)
            }
            #[inline(always)]
            fn mul_add(self, a: Self, b: Self) -> Self {
                <$t>::mul_add(self, a, b)
            }
            #[inline(always)]
            fn powf(self, e: Self) -> Self {
                $pow(self, e)
            }
            #[inline(always)]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
        }
    };
}
real!(f32, multic::pow::pow_f32);
real!(f64, f64::powf);

/// A three-component vector of `R`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct V3<R> {
    /// x
    pub x: R,
    /// y
    pub y: R,
    /// z
    pub z: R,
}

impl<R: Real> V3<R> {
    /// A vector.
    #[inline(always)]
    pub fn new(x: R, y: R, z: R) -> V3<R> {
        V3 { x, y, z }
    }
    /// All components `v`.
    #[inline(always)]
    pub fn splat(v: R) -> V3<R> {
        V3 { x: v, y: v, z: v }
    }
    /// From f64 components (rounding).
    #[inline(always)]
    pub fn of(v: [f64; 3]) -> V3<R> {
        V3 { x: R::of(v[0]), y: R::of(v[1]), z: R::of(v[2]) }
    }
    /// To f64 components.
    #[inline(always)]
    pub fn to_f64(self) -> [f64; 3] {
        [self.x.f64(), self.y.f64(), self.z.f64()]
    }
    /// In precision `S` (each component rounded once).
    #[inline(always)]
    pub fn cast<S: Real>(self) -> V3<S> {
        V3::of(self.to_f64())
    }
    /// Dot product.
    #[inline(always)]
    pub fn dot(self, o: V3<R>) -> R {
        self.x.mul_add(o.x, self.y.mul_add(o.y, self.z * o.z))
    }
    /// Cross product.
    #[inline(always)]
    pub fn cross(self, o: V3<R>) -> V3<R> {
        V3::new(self.y * o.z - self.z * o.y, self.z * o.x - self.x * o.z, self.x * o.y - self.y * o.x)
    }
    /// Squared length.
    #[inline(always)]
    pub fn length_squared(self) -> R {
        self.dot(self)
    }
    /// Length.
    #[inline(always)]
    pub fn length(self) -> R {
        self.length_squared().sqrt()
    }
    /// Unit vector.
    #[inline(always)]
    pub fn normalize(self) -> V3<R> {
        self * (R::ONE / self.length())
    }
    /// Component-wise product.
    #[inline(always)]
    pub fn mul_elem(self, o: V3<R>) -> V3<R> {
        V3::new(self.x * o.x, self.y * o.y, self.z * o.z)
    }
    /// Largest absolute component.
    #[inline(always)]
    pub fn max_abs(self) -> R {
        self.x.abs().max(self.y.abs()).max(self.z.abs())
    }
    /// Component `i` (0, 1, 2).
    #[inline(always)]
    pub fn get(self, i: usize) -> R {
        match i {
            0 => self.x,
            1 => self.y,
            _ => self.z,
        }
    }
}

impl<R: Real> Add for V3<R> {
    type Output = V3<R>;
    #[inline(always)]
    fn add(self, o: V3<R>) -> V3<R> {
        V3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}
impl<R: Real> Sub for V3<R> {
    type Output = V3<R>;
    #[inline(always)]
    fn sub(self, o: V3<R>) -> V3<R> {
        V3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}
impl<R: Real> Mul<R> for V3<R> {
    type Output = V3<R>;
    #[inline(always)]
    fn mul(self, s: R) -> V3<R> {
        V3::new(self.x * s, self.y * s, self.z * s)
    }
}
impl<R: Real> Neg for V3<R> {
    type Output = V3<R>;
    #[inline(always)]
    fn neg(self) -> V3<R> {
        V3::new(-self.x, -self.y, -self.z)
    }
}
impl<R: Real> AddAssign for V3<R> {
    #[inline(always)]
    fn add_assign(&mut self, o: V3<R>) {
        *self = *self + o;
    }
}

/// An affine map `p -> m p + t` (`m` row-major).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Affine<R> {
    /// The linear part, rows.
    pub m: [[R; 3]; 3],
    /// The translation.
    pub t: V3<R>,
}

impl<R: Real> Affine<R> {
    /// The identity.
    pub fn identity() -> Affine<R> {
        let (o, z) = (R::ONE, R::ZERO);
        Affine { m: [[o, z, z], [z, o, z], [z, z, o]], t: V3::splat(z) }
    }
    /// The map whose linear part has the given columns (images of x, y, z), then moves by `t`.
    pub fn from_columns(x: V3<R>, y: V3<R>, z: V3<R>, t: V3<R>) -> Affine<R> {
        Affine { m: [[x.x, y.x, z.x], [x.y, y.y, z.y], [x.z, y.z, z.z]], t }
    }
    /// A uniform scale about the origin.
    pub fn scale(s: R) -> Affine<R> {
        let mut a = Affine::identity();
        for i in 0..3 {
            a.m[i][i] = s;
        }
        a
    }
    /// A translation.
    pub fn translate(t: V3<R>) -> Affine<R> {
        Affine { t, ..Affine::identity() }
    }
    /// A rotation by `deg` degrees about the unit `axis` (right-handed).
    pub fn rotate(axis: V3<R>, deg: f64) -> Affine<R> {
        let a = axis.normalize();
        let (s, c) = deg.to_radians().sin_cos();
        let (s, c) = (R::of(s), R::of(c));
        let k = R::ONE - c;
        let (x, y, z) = (a.x, a.y, a.z);
        Affine {
            m: [
                [c + x * x * k, x * y * k - z * s, x * z * k + y * s],
                [y * x * k + z * s, c + y * y * k, y * z * k - x * s],
                [z * x * k - y * s, z * y * k + x * s, c + z * z * k],
            ],
            t: V3::splat(R::ZERO),
        }
    }
    /// `m v` (a direction).
    pub fn vector(&self, v: V3<R>) -> V3<R> {
        let r = |i: usize| self.m[i][0] * v.x + self.m[i][1] * v.y + self.m[i][2] * v.z;
        V3::new(r(0), r(1), r(2))
    }
    /// `m^T v`: maps normals by the inverse transpose when `self` is the inverse map.
    pub fn transpose_vector(&self, v: V3<R>) -> V3<R> {
        let c = |j: usize| self.m[0][j] * v.x + self.m[1][j] * v.y + self.m[2][j] * v.z;
        V3::new(c(0), c(1), c(2))
    }
    /// `m p + t` (a point).
    pub fn point(&self, p: V3<R>) -> V3<R> {
        self.vector(p) + self.t
    }
    /// `self` after `first`: `p -> self(first(p))`.
    pub fn after(&self, first: &Affine<R>) -> Affine<R> {
        let mut m = [[R::ZERO; 3]; 3];
        for (i, row) in m.iter_mut().enumerate() {
            for (j, e) in row.iter_mut().enumerate() {
                *e = self.m[i][0] * first.m[0][j]
                    + self.m[i][1] * first.m[1][j]
                    + self.m[i][2] * first.m[2][j];
            }
        }
        Affine { m, t: self.point(first.t) }
    }
    /// The inverse map, or `None` when the linear part is singular. The matrix is scaled by its
    /// largest entry first, so that tiny or huge (but regular) maps invert without the
    /// determinant under- or overflowing.
    pub fn inverse(&self) -> Option<Affine<R>> {
        // Plain comparisons, not a fold of `max` (`docs/rustc-fold-miscompile/NOTE.md`).
        let big = self.m.iter().flatten().fold(R::ZERO, |a, &v| if v.abs() > a { v.abs() } else { a });
        if big == R::ZERO || !big.is_finite() {
            return None;
        }
        let k = R::ONE / big;
        let m = self.m.map(|row| row.map(|v| v * k));
        let cof = |r0: usize, r1: usize, c0: usize, c1: usize| m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0];
        let det = m[0][0] * cof(1, 2, 1, 2) - m[0][1] * cof(1, 2, 0, 2) + m[0][2] * cof(1, 2, 0, 1);
        if det == R::ZERO || !det.is_finite() {
            return None;
        }
        // inverse(M) = inverse(k M) k.
        let inv = k / det;
        let im = [
            [cof(1, 2, 1, 2) * inv, -cof(0, 2, 1, 2) * inv, cof(0, 1, 1, 2) * inv],
            [-cof(1, 2, 0, 2) * inv, cof(0, 2, 0, 2) * inv, -cof(0, 1, 0, 2) * inv],
            [cof(1, 2, 0, 1) * inv, -cof(0, 2, 0, 1) * inv, cof(0, 1, 0, 1) * inv],
        ];
        if !im.iter().flatten().all(|v| v.is_finite()) {
            return None;
        }
        let a = Affine { m: im, t: V3::splat(R::ZERO) };
        let t = -a.vector(self.t);
        Some(Affine { m: im, t })
    }

    /// The frame of a canonical solid placed along a segment: local y to `axis` (from `base`),
    /// local x and z to unit vectors across it scaled by `r`.
    pub fn axis_frame(base: V3<R>, axis: V3<R>, r: R) -> Affine<R> {
        let y = axis.normalize();
        let x0 = if y.x.abs() < R::of(0.9) {
            V3::new(R::ONE, R::ZERO, R::ZERO)
        } else {
            V3::new(R::ZERO, R::ZERO, R::ONE)
        };
        let e1 = (x0 - y * y.dot(x0)).normalize();
        Affine::from_columns(e1 * r, axis, e1.cross(y) * r, base)
    }

    /// Whether the map can place a solid: finite, with a finite inverse.
    pub fn is_usable(&self) -> bool {
        let finite = self.m.iter().flatten().all(|v| v.is_finite())
            && [self.t.x, self.t.y, self.t.z].iter().all(|v| v.is_finite());
        finite && self.inverse().is_some()
    }

    /// The uniform scale factor when the linear part is `s I` exactly.
    pub fn as_uniform_scale(&self) -> Option<R> {
        let s = self.m[0][0];
        let z = R::ZERO;
        (self.m == [[s, z, z], [z, s, z], [z, z, s]]).then_some(s)
    }
    /// Converts the precision.
    pub fn convert<S: Real>(&self) -> Affine<S> {
        Affine { m: self.m.map(|row| row.map(|e| S::of(e.f64()))), t: self.t.cast() }
    }
}
