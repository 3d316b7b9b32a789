//! Eight f64 lanes for the pair loops: a neighbour row is processed eight neighbours at a
//! time, each lane one pair, with per-lane masks instead of branches.
//!
//! Three implementations of the same lane arithmetic, chosen at run time
//! ([`Isa::detect`]): AVX-512 (one 512-bit register), AVX2 (two 256-bit registers) and
//! portable Rust (an array). The width is eight in all three, the operations are the same
//! IEEE operations in the same order (no fused multiply-add, a fixed reduction tree), so the
//! three give **bitwise identical** results: the release binary runs on any x86-64 and a run
//! does not depend on the machine's vector unit.
//!
//! A pass written on [`Lanes`] is instantiated once per implementation; the AVX entry points
//! ([`run`]) carry `#[target_feature]` and are called only after the CPU was checked.
//! Inside a lane pass, loops are plain `for`/`while` over indices: iterator adapters
//! (`skip`, `[T; N]::map`, closures handed to a library function) are compiled outside the
//! entry point, so they are calls per neighbour group and the intrinsics in them calls too.

use super::vector::Vector;
#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

/// Number of lanes.
pub const WIDTH: usize = 8;

/// Which implementation of the lanes a run uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Isa {
    /// Portable Rust.
    Portable,
    /// AVX2: two 256-bit registers per lane group.
    Avx2,
    /// AVX-512F: one 512-bit register per lane group.
    Avx512,
}

impl Isa {
    /// The fastest implementation this CPU supports, unless the environment variable
    /// `TANAH_SIMD` names one (`portable`, `avx2`, `avx512`; one the CPU lacks falls back).
    pub fn detect() -> Isa {
        let best = Isa::best();
        match Isa::requested() {
            Ok(Some(Isa::Portable)) => Isa::Portable,
            Ok(Some(Isa::Avx2)) if best != Isa::Portable => Isa::Avx2,
            _ => best,
        }
    }

    /// The implementation `TANAH_SIMD` names (None when unset), or an error naming the
    /// allowed values.
    pub fn requested() -> Result<Option<Isa>, String> {
        match std::env::var("TANAH_SIMD").ok().as_deref() {
            None => Ok(None),
            Some("portable") => Ok(Some(Isa::Portable)),
            Some("avx2") => Ok(Some(Isa::Avx2)),
            Some("avx512") => Ok(Some(Isa::Avx512)),
            Some(other) => {
                Err(format!("TANAH_SIMD={other}: allowed are portable, avx2, avx512 (or unset: the CPU's best)"))
            }
        }
    }

    /// Every implementation this CPU can run (for tests and benchmarks).
    pub fn available() -> Vec<Isa> {
        let best = Isa::best();
        [Isa::Portable, Isa::Avx2, Isa::Avx512].into_iter().filter(|&i| i <= best).collect()
    }

    fn best() -> Isa {
        #[cfg(target_arch = "x86_64")]
        {
            if is_x86_feature_detected!("avx512f") {
                return Isa::Avx512;
            }
            if is_x86_feature_detected!("avx2") {
                return Isa::Avx2;
            }
        }
        Isa::Portable
    }

    /// Short name (bench output).
    pub fn name(self) -> &'static str {
        match self {
            Isa::Portable => "portable",
            Isa::Avx2 => "avx2",
            Isa::Avx512 => "avx512",
        }
    }
}

impl PartialOrd for Isa {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some((*self as u8).cmp(&(*other as u8)))
    }
}

/// Eight f64 lanes. Every method is the lane-wise IEEE operation; [`Lanes::sum`] adds the
/// lanes as ((l0+l4)+(l2+l6)) + ((l1+l5)+(l3+l7)) in every implementation.
pub trait Lanes: Copy {
    /// A per-lane condition.
    type Mask: Copy;
    /// Eight 32-bit gather offsets.
    type Index: Copy;
    /// All lanes `x`.
    fn splat(x: f64) -> Self;
    /// Lanes from an array.
    fn from_array(a: [f64; WIDTH]) -> Self;
    /// Lanes to an array.
    fn to_array(self) -> [f64; WIDTH];
    /// a + b
    fn add(self, b: Self) -> Self;
    /// a - b
    fn sub(self, b: Self) -> Self;
    /// a * b
    fn mul(self, b: Self) -> Self;
    /// a / b
    fn div(self, b: Self) -> Self;
    /// √a
    fn sqrt(self) -> Self;
    /// a < b (false for NaN)
    fn lt(self, b: Self) -> Self::Mask;
    /// Both conditions.
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// `yes` where the mask holds, `no` elsewhere.
    fn select(m: Self::Mask, yes: Self, no: Self) -> Self;
    /// Offsets `js[k] * stride` for [`Lanes::gather`].
    fn index(js: &[u32; WIDTH], stride: u32) -> Self::Index;
    /// Lane k = `*base.add(offset k)`.
    ///
    /// # Safety
    /// Every offset must lie inside the allocation `base` points into.
    unsafe fn gather(base: *const f64, idx: Self::Index) -> Self;
    /// Eight consecutive values `*p.add(0..8)`.
    ///
    /// # Safety
    /// `p..p + 8` must lie inside one allocation.
    unsafe fn load(p: *const f64) -> Self;
    /// Writes the `js[k]` whose bit k is set in `bits`, in order, to `out` (which must have
    /// room for eight), and returns how many.
    ///
    /// # Safety
    /// `out..out + 8` must be writable.
    #[inline(always)]
    unsafe fn compress(js: &[u32; WIDTH], bits: u8, out: *mut u32) -> usize {
        let mut kept = 0;
        for (l, &j) in js.iter().enumerate() {
            // SAFETY: kept < 8, the caller provides room for eight
            unsafe { *out.add(kept) = j };
            kept += usize::from((bits >> l) & 1);
        }
        kept
    }
    /// Sum of the lanes in the fixed tree order.
    fn sum(self) -> f64;
    /// The mask as bits (lane k = bit k).
    fn bits(m: Self::Mask) -> u8;

    /// Zero in every lane.
    #[inline(always)]
    fn zero() -> Self {
        Self::splat(0.0)
    }
    /// a > b
    #[inline(always)]
    fn gt(self, b: Self) -> Self::Mask {
        b.lt(self)
    }
    /// a + b where the mask holds, a elsewhere.
    #[inline(always)]
    fn add_where(self, m: Self::Mask, b: Self) -> Self {
        Self::select(m, self.add(b), self)
    }
    /// The lanes with index below `n` (a row's last, partial group).
    #[inline(always)]
    fn first(n: usize) -> Self::Mask {
        Self::from_array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]).lt(Self::splat(n as f64))
    }
    /// f applied lane by lane (for functions with no lane form, such as `exp`).
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        // a loop, not `[f64; 8]::map`, which is not inlined into the lane pass
        let mut a = self.to_array();
        for x in &mut a {
            *x = f(*x);
        }
        Self::from_array(a)
    }
}

/// Portable lanes: an array.
#[derive(Clone, Copy, Debug)]
pub struct Portable([f64; WIDTH]);

impl Portable {
    #[inline(always)]
    fn zip(self, b: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        Portable(std::array::from_fn(|k| f(self.0[k], b.0[k])))
    }
}

impl Lanes for Portable {
    type Mask = [bool; WIDTH];
    type Index = [u32; WIDTH];
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Portable([x; WIDTH])
    }
    #[inline(always)]
    fn from_array(a: [f64; WIDTH]) -> Self {
        Portable(a)
    }
    #[inline(always)]
    fn to_array(self) -> [f64; WIDTH] {
        self.0
    }
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        self.zip(b, |x, y| x + y)
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        self.zip(b, |x, y| x - y)
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        self.zip(b, |x, y| x * y)
    }
    #[inline(always)]
    fn div(self, b: Self) -> Self {
        self.zip(b, |x, y| x / y)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Portable(self.0.map(f64::sqrt))
    }
    #[inline(always)]
    fn lt(self, b: Self) -> Self::Mask {
        std::array::from_fn(|k| self.0[k] < b.0[k])
    }
    #[inline(always)]
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask {
        std::array::from_fn(|k| a[k] & b[k])
    }
    #[inline(always)]
    fn select(m: Self::Mask, yes: Self, no: Self) -> Self {
        Portable(std::array::from_fn(|k| if m[k] { yes.0[k] } else { no.0[k] }))
    }
    #[inline(always)]
    fn index(js: &[u32; WIDTH], stride: u32) -> Self::Index {
        js.map(|j| j * stride)
    }
    #[inline(always)]
    unsafe fn gather(base: *const f64, idx: Self::Index) -> Self {
        // SAFETY: the caller guarantees every offset is in bounds
        Portable(idx.map(|o| unsafe { *base.add(o as usize) }))
    }
    #[inline(always)]
    unsafe fn load(p: *const f64) -> Self {
        // SAFETY: the caller guarantees p..p + 8 is readable
        Portable(std::array::from_fn(|k| unsafe { *p.add(k) }))
    }
    #[inline(always)]
    fn bits(m: Self::Mask) -> u8 {
        m.iter().enumerate().fold(0, |b, (k, &on)| b | (u8::from(on) << k))
    }
    #[inline(always)]
    fn sum(self) -> f64 {
        let l = self.0;
        ((l[0] + l[4]) + (l[2] + l[6])) + ((l[1] + l[5]) + (l[3] + l[7]))
    }
}

/// AVX2 lanes: lanes 0-3 and 4-7 in two registers.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
pub struct Avx2(__m256d, __m256d);

// SAFETY (all `unsafe` blocks of this impl): the methods are only reached from functions
// compiled with `#[target_feature(enable = "avx2")]`, entered after `Isa::detect` found AVX2.
#[cfg(target_arch = "x86_64")]
impl Lanes for Avx2 {
    type Mask = (__m256d, __m256d);
    type Index = __m256i;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        unsafe { Avx2(_mm256_set1_pd(x), _mm256_set1_pd(x)) }
    }
    #[inline(always)]
    fn from_array(a: [f64; WIDTH]) -> Self {
        unsafe { Avx2(_mm256_loadu_pd(a.as_ptr()), _mm256_loadu_pd(a.as_ptr().add(4))) }
    }
    #[inline(always)]
    fn to_array(self) -> [f64; WIDTH] {
        let mut a = [0.0; WIDTH];
        unsafe {
            _mm256_storeu_pd(a.as_mut_ptr(), self.0);
            _mm256_storeu_pd(a.as_mut_ptr().add(4), self.1);
        }
        a
    }
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        unsafe { Avx2(_mm256_add_pd(self.0, b.0), _mm256_add_pd(self.1, b.1)) }
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        unsafe { Avx2(_mm256_sub_pd(self.0, b.0), _mm256_sub_pd(self.1, b.1)) }
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        unsafe { Avx2(_mm256_mul_pd(self.0, b.0), _mm256_mul_pd(self.1, b.1)) }
    }
    #[inline(always)]
    fn div(self, b: Self) -> Self {
        unsafe { Avx2(_mm256_div_pd(self.0, b.0), _mm256_div_pd(self.1, b.1)) }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        unsafe { Avx2(_mm256_sqrt_pd(self.0), _mm256_sqrt_pd(self.1)) }
    }
    #[inline(always)]
    fn lt(self, b: Self) -> Self::Mask {
        unsafe { (_mm256_cmp_pd::<_CMP_LT_OQ>(self.0, b.0), _mm256_cmp_pd::<_CMP_LT_OQ>(self.1, b.1)) }
    }
    #[inline(always)]
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask {
        unsafe { (_mm256_and_pd(a.0, b.0), _mm256_and_pd(a.1, b.1)) }
    }
    #[inline(always)]
    fn select(m: Self::Mask, yes: Self, no: Self) -> Self {
        unsafe { Avx2(_mm256_blendv_pd(no.0, yes.0, m.0), _mm256_blendv_pd(no.1, yes.1, m.1)) }
    }
    #[inline(always)]
    fn index(js: &[u32; WIDTH], stride: u32) -> Self::Index {
        unsafe { offsets8(js, stride) }
    }
    #[inline(always)]
    unsafe fn gather(base: *const f64, idx: Self::Index) -> Self {
        unsafe {
            let lo = _mm256_castsi256_si128(idx);
            let hi = _mm256_extracti128_si256::<1>(idx);
            Avx2(_mm256_i32gather_pd::<8>(base, lo), _mm256_i32gather_pd::<8>(base, hi))
        }
    }
    #[inline(always)]
    fn sum(self) -> f64 {
        unsafe { sum4(_mm256_add_pd(self.0, self.1)) }
    }
    #[inline(always)]
    unsafe fn load(p: *const f64) -> Self {
        unsafe { Avx2(_mm256_loadu_pd(p), _mm256_loadu_pd(p.add(4))) }
    }
    #[inline(always)]
    unsafe fn compress(js: &[u32; WIDTH], bits: u8, out: *mut u32) -> usize {
        unsafe { compress_avx2(js, bits, out) }
    }
    #[inline(always)]
    fn bits(m: Self::Mask) -> u8 {
        unsafe { (_mm256_movemask_pd(m.0) | (_mm256_movemask_pd(m.1) << 4)) as u8 }
    }
}

/// The eight gather offsets `js[k] * stride` in one register (both AVX lane types).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn offsets8(js: &[u32; WIDTH], stride: u32) -> __m256i {
    unsafe { _mm256_mullo_epi32(_mm256_loadu_si256(js.as_ptr().cast()), _mm256_set1_epi32(stride as i32)) }
}

/// (s0 + s2) + (s1 + s3) of four lanes.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn sum4(s: __m256d) -> f64 {
    unsafe {
        let t = _mm_add_pd(_mm256_castpd256_pd128(s), _mm256_extractf128_pd::<1>(s));
        _mm_cvtsd_f64(_mm_add_sd(t, _mm_unpackhi_pd(t, t)))
    }
}

/// For each 8-bit mask, the lane indices of its set bits, in order (then zeros).
#[cfg(target_arch = "x86_64")]
static COMPRESS: [[u32; WIDTH]; 256] = {
    let mut t = [[0u32; WIDTH]; 256];
    let mut m = 0;
    while m < 256 {
        let (mut l, mut k) = (0, 0);
        while l < WIDTH {
            if (m >> l) & 1 == 1 {
                t[m][k] = l as u32;
                k += 1;
            }
            l += 1;
        }
        m += 1;
    }
    t
};

/// [`Lanes::compress`] with one permutation from [`COMPRESS`].
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn compress_avx2(js: &[u32; WIDTH], bits: u8, out: *mut u32) -> usize {
    unsafe {
        let j = _mm256_loadu_si256(js.as_ptr().cast());
        let perm = _mm256_loadu_si256(COMPRESS[bits as usize].as_ptr().cast());
        _mm256_storeu_si256(out.cast(), _mm256_permutevar8x32_epi32(j, perm));
    }
    bits.count_ones() as usize
}

/// AVX-512 lanes: one register.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
pub struct Avx512(__m512d);

// SAFETY (all `unsafe` blocks of this impl): the methods are only reached from functions
// compiled with `#[target_feature(enable = "avx512f")]`, entered after `Isa::detect` found it.
#[cfg(target_arch = "x86_64")]
impl Lanes for Avx512 {
    type Mask = __mmask8;
    type Index = __m256i;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        unsafe { Avx512(_mm512_set1_pd(x)) }
    }
    #[inline(always)]
    fn from_array(a: [f64; WIDTH]) -> Self {
        unsafe { Avx512(_mm512_loadu_pd(a.as_ptr())) }
    }
    #[inline(always)]
    fn to_array(self) -> [f64; WIDTH] {
        let mut a = [0.0; WIDTH];
        unsafe { _mm512_storeu_pd(a.as_mut_ptr(), self.0) };
        a
    }
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        unsafe { Avx512(_mm512_add_pd(self.0, b.0)) }
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        unsafe { Avx512(_mm512_sub_pd(self.0, b.0)) }
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        unsafe { Avx512(_mm512_mul_pd(self.0, b.0)) }
    }
    #[inline(always)]
    fn div(self, b: Self) -> Self {
        unsafe { Avx512(_mm512_div_pd(self.0, b.0)) }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        unsafe { Avx512(_mm512_sqrt_pd(self.0)) }
    }
    #[inline(always)]
    fn lt(self, b: Self) -> Self::Mask {
        unsafe { _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, b.0) }
    }
    #[inline(always)]
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask {
        a & b
    }
    #[inline(always)]
    fn select(m: Self::Mask, yes: Self, no: Self) -> Self {
        unsafe { Avx512(_mm512_mask_blend_pd(m, no.0, yes.0)) }
    }
    #[inline(always)]
    fn index(js: &[u32; WIDTH], stride: u32) -> Self::Index {
        unsafe { offsets8(js, stride) }
    }
    #[inline(always)]
    unsafe fn gather(base: *const f64, idx: Self::Index) -> Self {
        unsafe { Avx512(_mm512_i32gather_pd::<8>(idx, base)) }
    }
    #[inline(always)]
    fn sum(self) -> f64 {
        unsafe { sum4(_mm256_add_pd(_mm512_castpd512_pd256(self.0), _mm512_extractf64x4_pd::<1>(self.0))) }
    }
    #[inline(always)]
    fn bits(m: Self::Mask) -> u8 {
        m
    }
    #[inline(always)]
    unsafe fn load(p: *const f64) -> Self {
        unsafe { Avx512(_mm512_loadu_pd(p)) }
    }
    #[inline(always)]
    unsafe fn compress(js: &[u32; WIDTH], bits: u8, out: *mut u32) -> usize {
        unsafe { compress_avx2(js, bits, out) }
    }
}

/// A vector of the simulated space in lanes: the first `V::DIM` components are used.
pub type LaneVec<L> = [L; 3];

/// Component-wise gather of `v[js]`: `idx` from [`Lanes::index`] with stride `V::DIM`.
///
/// # Safety
/// Every index must be below `v.len()`.
#[inline(always)]
pub unsafe fn gather_vec<L: Lanes, V: Vector>(v: &[V], idx: L::Index) -> LaneVec<L> {
    debug_assert_eq!(std::mem::size_of::<V>(), V::DIM * 8);
    let base = v.as_ptr().cast::<f64>();
    let mut out = [L::zero(); 3];
    for (axis, o) in out.iter_mut().enumerate().take(V::DIM) {
        // SAFETY: V is DIM contiguous f64s and the caller keeps the indices in bounds
        *o = unsafe { L::gather(base.add(axis), idx) };
    }
    out
}

/// `x` in every lane, per component.
#[inline(always)]
pub fn splat_vec<L: Lanes, V: Vector>(x: V) -> LaneVec<L> {
    let mut out = [L::zero(); 3];
    for (axis, o) in out.iter_mut().enumerate().take(V::DIM) {
        *o = L::splat(x.get(axis));
    }
    out
}

/// a - b per component.
#[inline(always)]
pub fn sub_vec<L: Lanes, V: Vector>(a: &LaneVec<L>, b: &LaneVec<L>) -> LaneVec<L> {
    let mut out = [L::zero(); 3];
    for axis in 0..V::DIM {
        out[axis] = a[axis].sub(b[axis]);
    }
    out
}

/// a · b, summed x, y (, z) in that order.
#[inline(always)]
pub fn dot_vec<L: Lanes, V: Vector>(a: &LaneVec<L>, b: &LaneVec<L>) -> L {
    let mut s = a[0].mul(b[0]);
    for axis in 1..V::DIM {
        s = s.add(a[axis].mul(b[axis]));
    }
    s
}

/// The lane sums of a lane vector, as a vector.
#[inline(always)]
pub fn sum_vec<L: Lanes, V: Vector>(a: &LaneVec<L>) -> V {
    let mut out = V::ZERO;
    for (axis, c) in a.iter().enumerate().take(V::DIM) {
        out.set(axis, c.sum());
    }
    out
}

/// A computation written once on [`Lanes`], run by [`run`] on the chosen instruction set.
/// Implementations mark `call` `#[inline(always)]`, so that it is compiled inside the
/// instruction set's entry point (and the intrinsics inline into it).
pub trait LaneFn {
    /// What the computation returns.
    type Output;
    /// The computation on lanes `L`.
    fn call<L: Lanes>(self) -> Self::Output;
}

/// Runs `f` on the lanes of `isa`.
#[inline(always)]
pub fn run<F: LaneFn>(isa: Isa, f: F) -> F::Output {
    match isa {
        // SAFETY: Isa::Avx512 and Isa::Avx2 are only chosen when the CPU has them
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => unsafe { run_avx512(f) },
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => unsafe { run_avx2(f) },
        _ => f.call::<Portable>(),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2")]
unsafe fn run_avx512<F: LaneFn>(f: F) -> F::Output {
    f.call::<Avx512>()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn run_avx2<F: LaneFn>(f: F) -> F::Output {
    f.call::<Avx2>()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(seed: u64) -> [f64; WIDTH] {
        std::array::from_fn(|k| {
            let x = ((seed.wrapping_mul(6364136223846793005).wrapping_add(k as u64 * 1442695040888963407)) >> 11)
                as f64
                / (1u64 << 53) as f64;
            (x - 0.3) * 7.0
        })
    }

    /// One expression through every operation, as bits.
    fn probe<L: Lanes>(a: [f64; WIDTH], b: [f64; WIDTH], js: &[u32; WIDTH], table: &[f64]) -> Vec<u64> {
        let (x, y) = (L::from_array(a), L::from_array(b));
        let g = unsafe { L::gather(table.as_ptr().add(1), L::index(js, 3)) };
        let s = x.mul(y).add(x.div(y)).sub(x.mul(x).sqrt()).add(g);
        let m = L::and(x.lt(y), y.gt(L::splat(-1.0)));
        let t = L::select(m, s, y).add_where(L::first(5), L::splat(0.25)).map(f64::exp);
        let mut bits: Vec<u64> = t.to_array().iter().map(|v| v.to_bits()).collect();
        bits.push(t.sum().to_bits());
        bits.push(u64::from(L::bits(m)));
        let mut out = [u32::MAX; WIDTH];
        let kept = unsafe { L::compress(js, L::bits(m), out.as_mut_ptr()) };
        bits.extend(out[..kept].iter().map(|&j| u64::from(j)));
        bits.push(kept as u64);
        bits.extend(unsafe { L::load(table.as_ptr().add(5)) }.to_array().map(f64::to_bits));
        bits
    }

    struct Probe<'a>([f64; WIDTH], [f64; WIDTH], &'a [u32; WIDTH], &'a [f64]);
    impl LaneFn for Probe<'_> {
        type Output = Vec<u64>;
        #[inline(always)]
        fn call<L: Lanes>(self) -> Vec<u64> {
            probe::<L>(self.0, self.1, self.2, self.3)
        }
    }

    fn probe_isa(isa: Isa, a: [f64; WIDTH], b: [f64; WIDTH], js: &[u32; WIDTH], table: &[f64]) -> Vec<u64> {
        run(isa, Probe(a, b, js, table))
    }

    /// The three implementations agree bit for bit (on the ones this CPU has).
    #[test]
    fn every_implementation_gives_the_same_bits() {
        let table: Vec<f64> = (0..100).map(|k| (k as f64 * 0.37).sin()).collect();
        let js = [3, 0, 31, 7, 7, 12, 30, 1];
        for seed in 0..50 {
            let (a, b) = (sample(seed), sample(seed + 1000));
            let reference = probe::<Portable>(a, b, &js, &table);
            for isa in Isa::available() {
                assert_eq!(probe_isa(isa, a, b, &js, &table), reference, "{isa:?} seed {seed}");
            }
        }
    }

    /// The portable lanes are the scalar operations.
    #[test]
    fn portable_lanes_are_the_scalar_operations() {
        let (a, b) = (sample(1), sample(2));
        let s = Portable::from_array(a).mul(Portable::from_array(b)).to_array();
        for k in 0..WIDTH {
            assert_eq!(s[k], a[k] * b[k]);
        }
        let sum = Portable::from_array(a).sum();
        assert!((sum - a.iter().sum::<f64>()).abs() < 1e-12);
        assert_eq!(Portable::first(3), [true, true, true, false, false, false, false, false]);
    }
}
