//! The dimension abstraction: the solver is generic over `DVec2` (2D) and `DVec3` (3D),
//! monomorphised so that hot loops never branch on the dimension.

use glam::{DVec2, DVec3};
use std::fmt::Debug;
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// A position / velocity vector of the simulated space.
pub trait Vector:
    Copy
    + Send
    + Sync
    + Default
    + Debug
    + PartialEq
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<f64, Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + serde::Serialize
    + serde::de::DeserializeOwned
    + 'static
{
    /// Number of spatial dimensions (2 or 3).
    const DIM: usize;
    /// The zero vector.
    const ZERO: Self;
    /// Dot product.
    fn dot(self, other: Self) -> f64;
    /// Component `axis` (0 = x, 1 = y, 2 = z).
    fn get(self, axis: usize) -> f64;
    /// Sets component `axis`.
    fn set(&mut self, axis: usize, value: f64);
    /// Builds a vector from its first `DIM` components.
    fn from_slice(c: &[f64]) -> Self;
    /// Squared length.
    #[inline(always)]
    fn length_squared(self) -> f64 {
        self.dot(self)
    }
    /// Length.
    #[inline(always)]
    fn length(self) -> f64 {
        self.dot(self).sqrt()
    }
    /// The vector padded with zeros to three components.
    fn to_array3(self) -> [f64; 3] {
        let mut a = [0.0; 3];
        for (k, v) in a.iter_mut().enumerate().take(Self::DIM) {
            *v = self.get(k);
        }
        a
    }
    /// True when every component is finite.
    fn is_finite_vec(self) -> bool {
        (0..Self::DIM).all(|k| self.get(k).is_finite())
    }
}

/// `Vector` for a glam vector type of `dim` components, built by `new` from a slice.
macro_rules! glam_vector {
    ($t:ident, $dim:literal, |$c:ident| $new:expr) => {
        impl Vector for $t {
            const DIM: usize = $dim;
            const ZERO: Self = $t::ZERO;
            #[inline(always)]
            fn dot(self, other: Self) -> f64 {
                $t::dot(self, other)
            }
            #[inline(always)]
            fn get(self, axis: usize) -> f64 {
                self[axis]
            }
            #[inline(always)]
            fn set(&mut self, axis: usize, value: f64) {
                self[axis] = value;
            }
            fn from_slice($c: &[f64]) -> Self {
                $new
            }
        }
    };
}

glam_vector!(DVec2, 2, |c| DVec2::new(c[0], c[1]));
glam_vector!(DVec3, 3, |c| DVec3::new(c[0], c[1], c[2]));
