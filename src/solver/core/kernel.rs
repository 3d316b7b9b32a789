//! The five smoothing kernels in 2D and 3D.
//!
//! With q = r/h and W(r, h) = C/h^D f(q):
//! - cubic spline (Monaghan 1992): f = 1 - 1.5q² + 0.75q³ (q<1), 0.25(2-q)³ (q<2);
//!   C = 10/(7π) in 2D, 1/π in 3D; support 2h.
//! - quadratic (Johnson et al. 1996): f = 3/16 q² - 3/4 q + 3/4 (q<2); C = 2/π, 5/(4π); support 2h.
//! - Wendland C2 (Wendland 1995): f = (1 - q/2)⁴ (2q + 1) (q<2); C = 7/(4π), 21/(16π); support 2h.
//! - compact Gaussian: f = exp(-q²) (q<3), renormalised over the truncated support:
//!   C = 1/(π(1 - e⁻⁹)) in 2D, 1/(4π(√π/4 erf 3 - 3/2 e⁻⁹)) in 3D; support 3h.
//! - quintic spline (Morris 1997): f = (3-q)⁵ - 6(2-q)⁵ + 15(1-q)⁵, each term only while its
//!   bracket is positive; C = 7/(478π), 1/(120π); support 3h.
//!
//! The gradient is returned as `F(r) = (dW/dr)/r`, so that ∇_i W_ij = F(r_ij) x_ij. F is
//! finite at r = 0 for every kernel except the quadratic one, whose cusp is given zero
//! gradient there (a pair never sits at zero distance).

use super::lanes::Lanes;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Which kernel function a scene uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum KernelKind {
    /// Monaghan's cubic B-spline, support 2h.
    #[default]
    CubicSpline,
    /// Johnson's quadratic kernel, support 2h.
    Quadratic,
    /// Wendland C2, support 2h.
    WendlandC2,
    /// Gaussian truncated at 3h and renormalised.
    Gaussian,
    /// Morris's quintic spline, support 3h.
    QuinticSpline,
}

impl KernelKind {
    /// All kernels, for tests and benchmarks.
    pub const ALL: [KernelKind; 5] = [
        KernelKind::CubicSpline,
        KernelKind::Quadratic,
        KernelKind::WendlandC2,
        KernelKind::Gaussian,
        KernelKind::QuinticSpline,
    ];

    /// Support radius in units of h.
    pub fn support_factor(self) -> f64 {
        match self {
            KernelKind::Gaussian | KernelKind::QuinticSpline => 3.0,
            _ => 2.0,
        }
    }

    /// Normalisation constant C (W = C/h^D f(q)).
    pub fn norm(self, dim: usize) -> f64 {
        const ERF3: f64 = 0.999_977_909_503_001_4;
        let e9 = (-9.0f64).exp();
        match (self, dim) {
            (KernelKind::CubicSpline, 2) => 10.0 / (7.0 * PI),
            (KernelKind::CubicSpline, _) => 1.0 / PI,
            (KernelKind::Quadratic, 2) => 2.0 / PI,
            (KernelKind::Quadratic, _) => 5.0 / (4.0 * PI),
            (KernelKind::WendlandC2, 2) => 7.0 / (4.0 * PI),
            (KernelKind::WendlandC2, _) => 21.0 / (16.0 * PI),
            (KernelKind::Gaussian, 2) => 1.0 / (PI * (1.0 - e9)),
            (KernelKind::Gaussian, _) => 1.0 / (4.0 * PI * (PI.sqrt() / 4.0 * ERF3 - 1.5 * e9)),
            (KernelKind::QuinticSpline, 2) => 7.0 / (478.0 * PI),
            (KernelKind::QuinticSpline, _) => 1.0 / (120.0 * PI),
        }
    }
}

/// A kernel with its smoothing length, constants precomputed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kernel {
    /// The kernel function.
    pub kind: KernelKind,
    /// Smoothing length h.
    pub h: f64,
    /// Support radius (2h or 3h).
    pub support: f64,
    inv_h: f64,
    /// C/h^D
    w_norm: f64,
    /// C/h^(D+2): factor of the gradient function F(r) = (dW/dr)/r.
    f_norm: f64,
}

impl Kernel {
    /// Kernel `kind` with smoothing length `h` in `dim` dimensions.
    pub fn new(kind: KernelKind, h: f64, dim: usize) -> Self {
        let c = kind.norm(dim);
        Kernel {
            kind,
            h,
            support: kind.support_factor() * h,
            inv_h: 1.0 / h,
            w_norm: c / h.powi(dim as i32),
            f_norm: c / h.powi(dim as i32 + 2),
        }
    }

    /// Σ dx^D W over a full square (cubic) lattice of spacing `dx` around one of its
    /// particles, itself included: the discrete integral of W that a particle in a uniform
    /// region sees (cubic spline at h = 1.3 dx: 0.99995 in 2D, 0.9973 in 3D); the denominator
    /// of the shares that compare a partial support with a full one (porosity, wall contact).
    pub fn lattice_sum(&self, dx: f64, dim: usize) -> f64 {
        let reach = (self.support / dx).ceil() as i64;
        let volume = dx.powi(dim as i32);
        let mut sum = 0.0;
        for k in if dim == 3 { -reach..=reach } else { 0..=0 } {
            for j in -reach..=reach {
                for i in -reach..=reach {
                    let r2 = ((i * i + j * j + k * k) as f64) * dx * dx;
                    if r2 < self.support * self.support {
                        sum += volume * self.w(r2.sqrt());
                    }
                }
            }
        }
        sum
    }

    /// W(r, h).
    #[inline(always)]
    pub fn w(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        let f = match self.kind {
            KernelKind::CubicSpline => {
                if q < 1.0 {
                    1.0 - 1.5 * q * q + 0.75 * q * q * q
                } else if q < 2.0 {
                    let t = 2.0 - q;
                    0.25 * t * t * t
                } else {
                    0.0
                }
            }
            KernelKind::Quadratic => {
                if q < 2.0 {
                    0.1875 * q * q - 0.75 * q + 0.75
                } else {
                    0.0
                }
            }
            KernelKind::WendlandC2 => {
                if q < 2.0 {
                    let t = 1.0 - 0.5 * q;
                    let t2 = t * t;
                    t2 * t2 * (2.0 * q + 1.0)
                } else {
                    0.0
                }
            }
            KernelKind::Gaussian => {
                if q < 3.0 {
                    (-q * q).exp()
                } else {
                    0.0
                }
            }
            KernelKind::QuinticSpline => {
                let p5 = |t: f64| {
                    if t > 0.0 {
                        let t2 = t * t;
                        t2 * t2 * t
                    } else {
                        0.0
                    }
                };
                p5(3.0 - q) - 6.0 * p5(2.0 - q) + 15.0 * p5(1.0 - q)
            }
        };
        self.w_norm * f
    }

    /// F(r) = (dW/dr)/r, so that the gradient with respect to x_i is F(r_ij) x_ij.
    #[inline(always)]
    pub fn grad_factor(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        // g = (df/dq)/q
        let g = match self.kind {
            KernelKind::CubicSpline => {
                if q < 1.0 {
                    -3.0 + 2.25 * q
                } else if q < 2.0 {
                    let t = 2.0 - q;
                    -0.75 * t * t / q
                } else {
                    0.0
                }
            }
            KernelKind::Quadratic => {
                if q > 0.0 && q < 2.0 {
                    0.375 - 0.75 / q
                } else {
                    0.0
                }
            }
            KernelKind::WendlandC2 => {
                if q < 2.0 {
                    let t = 1.0 - 0.5 * q;
                    -5.0 * t * t * t
                } else {
                    0.0
                }
            }
            KernelKind::Gaussian => {
                if q < 3.0 {
                    -2.0 * (-q * q).exp()
                } else {
                    0.0
                }
            }
            KernelKind::QuinticSpline => {
                if q < 1e-8 {
                    // limit of (df/dq)/q at q -> 0
                    -120.0
                } else {
                    let p4 = |t: f64| {
                        if t > 0.0 {
                            let t2 = t * t;
                            t2 * t2
                        } else {
                            0.0
                        }
                    };
                    -5.0 * (p4(3.0 - q) - 6.0 * p4(2.0 - q) + 15.0 * p4(1.0 - q)) / q
                }
            }
        };
        self.f_norm * g
    }
}

impl Kernel {
    /// [`Kernel::w`] on eight distances at once: the same operations lane by lane, so each
    /// lane is bitwise the scalar value.
    #[inline(always)]
    pub fn w_lanes<L: Lanes>(&self, r: L) -> L {
        let q = r.mul(L::splat(self.inv_h));
        let one = L::splat(1.0);
        let two = L::splat(2.0);
        let zero = L::zero();
        let f = match self.kind {
            KernelKind::CubicSpline => {
                let inner = one.sub(L::splat(1.5).mul(q).mul(q)).add(L::splat(0.75).mul(q).mul(q).mul(q));
                let t = two.sub(q);
                let outer = L::splat(0.25).mul(t).mul(t).mul(t);
                L::select(q.lt(one), inner, L::select(q.lt(two), outer, zero))
            }
            KernelKind::Quadratic => {
                let f = L::splat(0.1875).mul(q).mul(q).sub(L::splat(0.75).mul(q)).add(L::splat(0.75));
                L::select(q.lt(two), f, zero)
            }
            KernelKind::WendlandC2 => {
                let t = one.sub(L::splat(0.5).mul(q));
                let t2 = t.mul(t);
                L::select(q.lt(two), t2.mul(t2).mul(two.mul(q).add(one)), zero)
            }
            KernelKind::Gaussian => q.map(|q| if q < 3.0 { (-q * q).exp() } else { 0.0 }),
            KernelKind::QuinticSpline => {
                #[inline(always)]
                fn p5<L: Lanes>(t: L) -> L {
                    let t2 = t.mul(t);
                    L::select(t.gt(L::zero()), t2.mul(t2).mul(t), L::zero())
                }
                p5(L::splat(3.0).sub(q)).sub(L::splat(6.0).mul(p5(two.sub(q)))).add(L::splat(15.0).mul(p5(one.sub(q))))
            }
        };
        L::splat(self.w_norm).mul(f)
    }

    /// [`Kernel::grad_factor`] on eight distances at once, bitwise the scalar value per lane.
    #[inline(always)]
    pub fn grad_factor_lanes<L: Lanes>(&self, r: L) -> L {
        let q = r.mul(L::splat(self.inv_h));
        let one = L::splat(1.0);
        let two = L::splat(2.0);
        let zero = L::zero();
        let g = match self.kind {
            KernelKind::CubicSpline => {
                let inner = L::splat(-3.0).add(L::splat(2.25).mul(q));
                let t = two.sub(q);
                let outer = L::splat(-0.75).mul(t).mul(t).div(q);
                L::select(q.lt(one), inner, L::select(q.lt(two), outer, zero))
            }
            KernelKind::Quadratic => {
                let g = L::splat(0.375).sub(L::splat(0.75).div(q));
                L::select(L::and(q.gt(zero), q.lt(two)), g, zero)
            }
            KernelKind::WendlandC2 => {
                let t = one.sub(L::splat(0.5).mul(q));
                L::select(q.lt(two), L::splat(-5.0).mul(t).mul(t).mul(t), zero)
            }
            KernelKind::Gaussian => q.map(|q| if q < 3.0 { -2.0 * (-q * q).exp() } else { 0.0 }),
            KernelKind::QuinticSpline => {
                #[inline(always)]
                fn p4<L: Lanes>(t: L) -> L {
                    let t2 = t.mul(t);
                    L::select(t.gt(L::zero()), t2.mul(t2), L::zero())
                }
                let sum = p4(L::splat(3.0).sub(q))
                    .sub(L::splat(6.0).mul(p4(two.sub(q))))
                    .add(L::splat(15.0).mul(p4(one.sub(q))));
                let g = L::splat(-5.0).mul(sum).div(q);
                L::select(q.lt(L::splat(1e-8)), L::splat(-120.0), g)
            }
        };
        L::splat(self.f_norm).mul(g)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sum of W over a square (cubic) lattice of spacing dx around a point: the numerical
    /// integral of W, which must be 1.
    fn lattice_integral(k: &Kernel, dim: usize, dx: f64, offset: f64) -> f64 {
        let n = (k.support / dx).ceil() as i64 + 1;
        let mut sum = 0.0;
        let range = -n..=n;
        for i in range.clone() {
            for j in range.clone() {
                let zs: Vec<i64> = if dim == 3 { range.clone().collect() } else { vec![0] };
                for kz in zs {
                    let x = i as f64 * dx + offset;
                    let y = j as f64 * dx + offset * 0.5;
                    let z = if dim == 3 { kz as f64 * dx + offset * 0.25 } else { 0.0 };
                    sum += k.w((x * x + y * y + z * z).sqrt());
                }
            }
        }
        sum * dx.powi(dim as i32)
    }

    #[test]
    fn the_lattice_sum_is_the_integral_of_w_on_a_fine_lattice_and_counts_the_particle_itself() {
        for kind in KernelKind::ALL {
            for dim in [2, 3] {
                let k = Kernel::new(kind, 0.1, dim);
                let fine = k.lattice_sum(0.1 / 4.0, dim);
                assert!((fine - 1.0).abs() < 2e-3, "{kind:?} in {dim}D: {fine}");
                // a lattice as coarse as the support holds only the particle itself
                let alone = k.lattice_sum(k.support, dim);
                assert_eq!(alone, k.support.powi(dim as i32) * k.w(0.0), "{kind:?} in {dim}D");
            }
        }
    }

    #[test]
    fn every_kernel_integrates_to_one_in_2d_and_3d() {
        for kind in KernelKind::ALL {
            for dim in [2, 3] {
                let k = Kernel::new(kind, 0.1, dim);
                let integral = lattice_integral(&k, dim, 0.1 / 12.0, 0.0013);
                assert!((integral - 1.0).abs() < 1e-3, "{kind:?} in {dim}D integrates to {integral}");
            }
        }
    }

    #[test]
    fn gradient_matches_finite_difference() {
        for kind in KernelKind::ALL {
            for dim in [2, 3] {
                let k = Kernel::new(kind, 0.7, dim);
                let mut r = 0.01;
                while r < k.support * 0.999 {
                    let e = 1e-6;
                    let fd = (k.w(r + e) - k.w(r - e)) / (2.0 * e);
                    let an = k.grad_factor(r) * r;
                    let scale = k.w(0.0) / k.h;
                    assert!((fd - an).abs() < 1e-6 * scale, "{kind:?} {dim}D at r={r}: fd {fd} analytic {an}");
                    r += 0.0137;
                }
            }
        }
    }

    /// The lane forms give the scalar values bit for bit, on every implementation.
    #[test]
    fn lane_forms_are_the_scalar_kernel_bit_for_bit() {
        use crate::solver::core::lanes::{Isa, LaneFn, WIDTH, run};
        struct Both<'a>(&'a Kernel, [f64; WIDTH]);
        impl LaneFn for Both<'_> {
            type Output = ([f64; WIDTH], [f64; WIDTH]);
            #[inline(always)]
            fn call<L: Lanes>(self) -> Self::Output {
                let r = L::from_array(self.1);
                (self.0.w_lanes(r).to_array(), self.0.grad_factor_lanes(r).to_array())
            }
        }
        for kind in KernelKind::ALL {
            for dim in [2, 3] {
                let k = Kernel::new(kind, 0.7, dim);
                for isa in Isa::available() {
                    for start in 0..40 {
                        let r: [f64; WIDTH] = std::array::from_fn(|l| (start * WIDTH + l) as f64 * k.support / 300.0);
                        let (w, g) = run(isa, Both(&k, r));
                        for l in 0..WIDTH {
                            assert_eq!(w[l].to_bits(), k.w(r[l]).to_bits(), "{kind:?} {dim}D {isa:?} w({})", r[l]);
                            assert_eq!(
                                g[l].to_bits(),
                                k.grad_factor(r[l]).to_bits(),
                                "{kind:?} {dim}D {isa:?} F({})",
                                r[l]
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn gradient_is_finite_at_zero_and_zero_outside_support() {
        for kind in KernelKind::ALL {
            let k = Kernel::new(kind, 1.0, 2);
            assert!(k.grad_factor(0.0).is_finite(), "{kind:?}");
            assert_eq!(k.w(k.support + 1e-9), 0.0);
            assert_eq!(k.grad_factor(k.support + 1e-9), 0.0);
            assert!(k.w(0.0) > 0.0);
        }
    }
}
