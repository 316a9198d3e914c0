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
    /// Power.
    fn powf(self, e: Self) -> Self;
    /// Whether finite.
    fn is_finite(self) -> bool;
}

macro_rules! real {
    ($t:ty) => {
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
                <$t>::powf(self, e)
            }
            #[inline(always)]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
        }
    };
}
real!(f32);
real!(f64);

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
