//! Uniform cell grid for the neighbour search.
//!
//! The cell size is the kernel support (on periodic axes the period divided by the largest
//! whole number of cells that fit). The grid is rebuilt at every step: particles are sorted
//! by cell (x fastest), so that a row of three adjacent cells is one contiguous index range
//! and no linked lists are needed. Periodic axes wrap the cell index and shift the
//! neighbour's position by the period (at least three cells per periodic axis).

use super::vector::Vector;
use rayon::prelude::*;

/// The cell grid of one step.
#[derive(Clone, Debug, Default)]
pub struct Grid {
    origin: [f64; 3],
    cell: [f64; 3],
    inv_cell: [f64; 3],
    n: [usize; 3],
    periodic: [bool; 3],
    period: [f64; 3],
    support2: f64,
    /// `cell_start[c]..cell_start[c + 1]` are the particles of cell c (after sorting).
    cell_start: Vec<u32>,
    keys: Vec<u32>,
    /// Scratch of the parallel sort: per block of particles, a count (then a slot) per cell.
    counts: Vec<Vec<u32>>,
}

/// Particles per task of [`Grid::build`]'s cell keys.
const SORT_BLOCK: usize = 4096;

/// The sort's output array, written at disjoint slots by the blocks' tasks.
struct SyncSlots(*mut u32);
// SAFETY: each task writes only its own (block, cell) slot ranges
unsafe impl Sync for SyncSlots {}

/// What visits each particle's neighbours within the kernel support: the cell grid itself, or
/// the step's [`NeighbourList`](super::neighbour_list::NeighbourList) built from it. Both call
/// `f(j, x_ij, r2)` with the same pairs in the same order, so a pass gives bitwise the same
/// result on either.
pub trait Neighbours: Sync {
    /// Calls `f(j, x_ij, r2)` for every neighbour j != i of particle i within the support.
    fn for_each_neighbour<V: Vector, F: FnMut(usize, V, f64)>(&self, pos: &[V], i: usize, f: F);
}

impl Neighbours for Grid {
    #[inline(always)]
    fn for_each_neighbour<V: Vector, F: FnMut(usize, V, f64)>(&self, pos: &[V], i: usize, f: F) {
        Grid::for_each_neighbour(self, pos, i, f)
    }
}

/// A contiguous run of candidate neighbours `start..end` whose periodic image is x_j + `shift`;
/// `image` encodes the shift's sign per axis (base 3: 0 = -period, 1 = none, 2 = +period;
/// x first).
#[derive(Clone, Copy, Debug)]
pub struct Run<V> {
    /// First candidate.
    pub start: usize,
    /// One past the last candidate.
    pub end: usize,
    /// Shift of the candidates' image.
    pub shift: V,
    /// Image code of the shift.
    pub image: u8,
}

impl<V: Vector> Run<V> {
    /// An empty run (the initial value of a buffer for [`Grid::runs`]).
    pub const EMPTY: Self = Run { start: 0, end: 0, shift: V::ZERO, image: 0 };
}

/// A particle outside the grid: index and position.
#[derive(Clone, Debug, PartialEq)]
pub struct OutsideGrid {
    /// Index of the particle in the unsorted arrays.
    pub index: usize,
}

impl Grid {
    /// A grid over the box `[lo, hi]` (only the first `dim` axes are used) for a kernel
    /// support `support`. On periodic axes the box is the period.
    pub fn new(dim: usize, lo: [f64; 3], hi: [f64; 3], periodic: [bool; 3], support: f64) -> Self {
        let mut g = Grid {
            origin: lo,
            cell: [1.0; 3],
            inv_cell: [1.0; 3],
            n: [1; 3],
            periodic: [false; 3],
            period: [0.0; 3],
            support2: support * support,
            cell_start: Vec::new(),
            keys: Vec::new(),
            counts: Vec::new(),
        };
        for a in 0..dim {
            let len = hi[a] - lo[a];
            if periodic[a] {
                let n = ((len / support).floor() as usize).max(1);
                g.n[a] = n;
                g.cell[a] = len / n as f64;
                g.periodic[a] = true;
                g.period[a] = len;
            } else {
                g.n[a] = (len / support).floor() as usize + 1;
                g.cell[a] = support;
            }
            g.inv_cell[a] = 1.0 / g.cell[a];
        }
        g
    }

    /// Number of cells along each axis.
    pub fn cells(&self) -> [usize; 3] {
        self.n
    }

    /// Squared search radius.
    pub fn support2(&self) -> f64 {
        self.support2
    }

    #[inline(always)]
    fn coord<V: Vector>(&self, x: V) -> [i64; 3] {
        let mut c = [0i64; 3];
        for (a, ca) in c.iter_mut().enumerate().take(V::DIM) {
            *ca = ((x.get(a) - self.origin[a]) * self.inv_cell[a]).floor() as i64;
        }
        c
    }

    #[inline(always)]
    fn key(&self, c: [i64; 3]) -> usize {
        (c[2] as usize * self.n[1] + c[1] as usize) * self.n[0] + c[0] as usize
    }

    /// Sorts the particles into cells: returns the order in which to permute the particle
    /// arrays (stable: particles of one cell keep their relative order). Fails on a particle
    /// outside the grid.
    pub fn build<V: Vector>(&mut self, pos: &[V]) -> Result<Vec<u32>, OutsideGrid> {
        let ncell = self.n[0] * self.n[1] * self.n[2];
        let n = pos.len();
        // every particle's cell, in place and in parallel, and the first particle outside
        let mut keys = std::mem::take(&mut self.keys);
        keys.resize(n, 0);
        let outside = keys
            .par_chunks_mut(SORT_BLOCK)
            .zip(pos.par_chunks(SORT_BLOCK))
            .enumerate()
            .filter_map(|(b, (k, x))| {
                let mut first = None;
                for (i, (k, &x)) in k.iter_mut().zip(x).enumerate() {
                    let c = self.coord(x);
                    if c.iter().zip(&self.n).take(V::DIM).any(|(&ca, &n)| ca < 0 || ca >= n as i64) {
                        first = first.or(Some(b * SORT_BLOCK + i));
                    } else {
                        *k = self.key(c) as u32;
                    }
                }
                first
            })
            .min();
        self.keys = keys;
        if let Some(index) = outside {
            return Err(OutsideGrid { index });
        }
        // a stable counting sort over contiguous blocks of particles: each block counts its
        // cells, block b's particles of cell c go after those of every cell before c and of
        // the blocks before b in c (the serial sort's order for any number of blocks)
        let blocks = n.div_ceil(SORT_BLOCK).clamp(1, rayon::current_num_threads());
        let per = n.div_ceil(blocks).max(1);
        let block = |b: usize| (b * per).min(n)..((b + 1) * per).min(n);
        self.counts.resize(blocks, Vec::new());
        let keys = &self.keys;
        self.counts.par_iter_mut().enumerate().for_each(|(b, count)| {
            count.clear();
            count.resize(ncell, 0);
            for &k in &keys[block(b)] {
                count[k as usize] += 1;
            }
        });
        self.cell_start.clear();
        self.cell_start.resize(ncell + 1, 0);
        let mut total = 0u32;
        for c in 0..ncell {
            self.cell_start[c] = total;
            for count in self.counts.iter_mut() {
                // the count becomes the block's first slot in the cell
                let m = count[c];
                count[c] = total;
                total += m;
            }
        }
        self.cell_start[ncell] = total;
        let mut order = vec![0u32; n];
        let slots = SyncSlots(order.as_mut_ptr());
        self.counts.par_iter_mut().enumerate().for_each(|(b, next)| {
            let slots = &slots;
            let range = block(b);
            for (i, &k) in range.clone().zip(&keys[range]) {
                let slot = &mut next[k as usize];
                // SAFETY: the slots of different (block, cell) pairs are disjoint ranges below n
                unsafe { *slots.0.add(*slot as usize) = i as u32 };
                *slot += 1;
            }
        });
        Ok(order)
    }

    /// The neighbour cells of cell coordinate `c` along `axis`, for a point at `x` on that
    /// axis: up to three (cell, shift, gap) triples, the shift being added to the neighbour's
    /// position across a periodic edge, the gap the distance from the point to the nearest
    /// face of that cell along the axis (0 for its own cell).
    #[inline(always)]
    fn axis_neighbours(&self, axis: usize, c: i64, x: f64) -> ([(i64, f64, f64); 3], usize) {
        let mut out = [(0i64, 0.0, 0.0); 3];
        let mut k = 0;
        let n = self.n[axis] as i64;
        let local = x - self.origin[axis];
        for d in -1..=1 {
            let mut cc = c + d;
            let mut shift = 0.0;
            if cc < 0 {
                if !self.periodic[axis] || n < 3 {
                    continue;
                }
                cc += n;
                shift = -self.period[axis];
            } else if cc >= n {
                if !self.periodic[axis] || n < 3 {
                    continue;
                }
                cc -= n;
                shift = self.period[axis];
            }
            let gap = match d {
                -1 => local - c as f64 * self.cell[axis],
                1 => (c + 1) as f64 * self.cell[axis] - local,
                _ => 0.0,
            };
            out[k] = (cc, shift, gap.max(0.0));
            k += 1;
        }
        (out, k)
    }

    /// Is the grid built, and is `x` inside its cells? (Searches from outside it are not
    /// defined: callers outside the step, such as the display, check first.)
    pub fn holds<V: Vector>(&self, x: V) -> bool {
        let c = self.coord(x);
        !self.cell_start.is_empty() && (0..V::DIM).all(|a| (0..self.n[a] as i64).contains(&c[a]))
    }

    /// Calls `f(j, x_ij, r2)` for every neighbour j != i of particle i within the support,
    /// where x_ij = x_i - x_j (periodic image) and r2 = |x_ij|^2. The order of j is fixed by
    /// the grid, so sums over neighbours are reproducible.
    #[inline(always)]
    pub fn for_each_neighbour<V: Vector, F: FnMut(usize, V, f64)>(&self, pos: &[V], i: usize, mut f: F) {
        let xi = pos[i];
        self.for_each_range(xi, |start, end, shift, _| {
            let xs = xi - shift;
            for (j, &xj) in pos.iter().enumerate().take(end).skip(start) {
                let xij = xs - xj;
                let r2 = xij.length_squared();
                if r2 < self.support2 && j != i {
                    f(j, xij, r2);
                }
            }
        });
    }

    /// Calls `f(start, end, shift, image)` for each contiguous run of candidate particles
    /// around the point `xi`, in the order of [`Grid::runs`].
    #[inline(always)]
    pub fn for_each_range<V: Vector, F: FnMut(usize, usize, V, u8)>(&self, xi: V, mut f: F) {
        let mut runs = [Run::EMPTY; 18];
        let n = self.runs(xi, &mut runs);
        for r in &runs[..n] {
            f(r.start, r.end, r.shift, r.image);
        }
    }

    /// The contiguous runs of candidate particles around the point `xi` (a row of up to three
    /// cells, or one wrapped cell), in the fixed order of [`Grid::for_each_neighbour`]: at most
    /// 18 (nine rows in 3D, each with one wrapped cell on a periodic x edge), written to the
    /// front of `out` (a buffer the caller keeps from particle to particle); returns how many.
    #[inline(always)]
    pub fn runs<V: Vector>(&self, xi: V, out: &mut [Run<V>; 18]) -> usize {
        let mut k = 0;
        let c = self.coord(xi);
        let (zs, nz) = if V::DIM == 3 { self.axis_neighbours(2, c[2], xi.get(2)) } else { ([(0, 0.0, 0.0); 3], 1) };
        let (ys, ny) = self.axis_neighbours(1, c[1], xi.get(1));
        // a row whose nearest point is beyond the support holds no neighbour (a corner row
        // in 3D, about a fifth of the time): skipped, with a margin far above rounding
        let beyond = self.support2 * (1.0 + 1e-9);
        // x: one contiguous run of cells, plus one wrapped cell on a periodic edge.
        let nx = self.n[0] as i64;
        let x_lo = (c[0] - 1).max(0);
        let x_hi = (c[0] + 1).min(nx - 1);
        let wrap: Option<(i64, f64)> = if self.periodic[0] && nx >= 3 {
            if c[0] == 0 {
                Some((nx - 1, -self.period[0]))
            } else if c[0] == nx - 1 {
                Some((0, self.period[0]))
            } else {
                None
            }
        } else {
            None
        };
        let sign = |s: f64| {
            if s > 0.0 {
                2u8
            } else if s < 0.0 {
                0
            } else {
                1
            }
        };
        for &(cz, sz, gz) in &zs[..nz] {
            for &(cy, sy, gy) in &ys[..ny] {
                if gy * gy + gz * gz > beyond {
                    continue;
                }
                let row = (cz as usize * self.n[1] + cy as usize) * self.n[0];
                let mut shift = V::ZERO;
                shift.set(1, sy);
                if V::DIM == 3 {
                    shift.set(2, sz);
                }
                let image = 3 * sign(sy) + 9 * sign(sz);
                let start = self.cell_start[row + x_lo as usize] as usize;
                let end = self.cell_start[row + x_hi as usize + 1] as usize;
                out[k] = Run { start, end, shift, image: image + 1 };
                k += 1;
                if let Some((cx, sx)) = wrap {
                    let mut s = shift;
                    s.set(0, sx);
                    let start = self.cell_start[row + cx as usize] as usize;
                    let end = self.cell_start[row + cx as usize + 1] as usize;
                    out[k] = Run { start, end, shift: s, image: image + sign(sx) };
                    k += 1;
                }
            }
        }
        k
    }

    /// The period of each axis (0 on axes that are not periodic).
    pub fn period(&self) -> [f64; 3] {
        self.period
    }

    /// Wraps a position into the period on periodic axes.
    #[inline(always)]
    pub fn wrap<V: Vector>(&self, x: &mut V) {
        for a in 0..V::DIM {
            if self.periodic[a] {
                let lo = self.origin[a];
                let mut v = x.get(a);
                if v < lo {
                    v += self.period[a];
                    // a position a hair below the edge rounds onto the far edge, outside
                    // the half-open period: it is the near edge
                    if v >= lo + self.period[a] {
                        v = lo;
                    }
                } else if v >= lo + self.period[a] {
                    v -= self.period[a];
                }
                x.set(a, v);
            }
        }
    }

    /// Is any axis periodic?
    pub fn any_periodic(&self) -> bool {
        self.periodic.iter().any(|&p| p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DVec2, DVec3};

    /// Small deterministic pseudo-random numbers (xorshift), so the test needs no crate.
    fn rng(seed: &mut u64) -> f64 {
        *seed ^= *seed << 13;
        *seed ^= *seed >> 7;
        *seed ^= *seed << 17;
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    fn check<V: Vector>(periodic: [bool; 3], n: usize) {
        let lo = [0.0, -0.5, 0.2];
        let hi = [1.0, 0.7, 1.1];
        let support = 0.13;
        let mut seed = 0x9e3779b97f4a7c15u64;
        let mut pos: Vec<V> = (0..n)
            .map(|_| {
                let c: Vec<f64> = (0..3).map(|a| lo[a] + rng(&mut seed) * (hi[a] - lo[a])).collect();
                V::from_slice(&c)
            })
            .collect();
        let mut grid = Grid::new(V::DIM, lo, hi, periodic, support);
        let order = grid.build(&pos).unwrap();
        pos = order.iter().map(|&k| pos[k as usize]).collect();
        for i in 0..pos.len() {
            let mut found = Vec::new();
            grid.for_each_neighbour(&pos, i, |j, xij, r2| {
                assert!((xij.length_squared() - r2).abs() < 1e-15);
                found.push(j);
            });
            let mut brute = Vec::new();
            for j in 0..pos.len() {
                if j == i {
                    continue;
                }
                let mut d = pos[i] - pos[j];
                for a in 0..V::DIM {
                    if periodic[a] {
                        let l = hi[a] - lo[a];
                        let v = d.get(a) - l * (d.get(a) / l).round();
                        d.set(a, v);
                    }
                }
                if d.length_squared() < support * support {
                    brute.push(j);
                }
            }
            found.sort();
            assert_eq!(found, brute, "particle {i}");
        }
    }

    #[test]
    fn matches_brute_force_2d() {
        check::<DVec2>([false; 3], 600);
    }

    #[test]
    fn matches_brute_force_2d_periodic() {
        check::<DVec2>([true, true, false], 600);
        check::<DVec2>([true, false, false], 600);
        check::<DVec2>([false, true, false], 600);
    }

    #[test]
    fn matches_brute_force_3d_and_periodic_3d() {
        check::<DVec3>([false; 3], 1500);
        check::<DVec3>([true, false, true], 1500);
    }

    /// A corner row of cells farther than the support from the point is not a candidate run.
    #[test]
    fn rows_beyond_the_support_are_skipped() {
        let mut grid = Grid::new(3, [0.0; 3], [1.0; 3], [false; 3], 0.1);
        grid.build(&[DVec3::splat(0.5)]).unwrap();
        let mut runs = [Run::EMPTY; 18];
        // mid-cell: all nine rows; near the (+y, +z) corner: the (-y, -z) row is 0.09 * √2 away
        assert_eq!(grid.runs(DVec3::splat(0.55), &mut runs), 9);
        assert_eq!(grid.runs(DVec3::new(0.55, 0.59, 0.59), &mut runs), 8);
        // near the (+y, +z) edge and the x face: still one row skipped (x is a run, not a row)
        assert_eq!(grid.runs(DVec3::new(0.59, 0.59, 0.59), &mut runs), 8);
    }

    #[test]
    fn particle_outside_is_reported() {
        let mut grid = Grid::new(2, [0.0; 3], [1.0; 3], [false; 3], 0.1);
        let pos = vec![DVec2::new(0.5, 0.5), DVec2::new(1.5, 0.5)];
        assert_eq!(grid.build(&pos), Err(OutsideGrid { index: 1 }));
    }

    /// The sort over blocks of particles gives the serial stable sort's order for any number
    /// of threads (and the first particle outside, not any).
    #[test]
    fn block_sort_is_the_stable_sort_for_any_thread_count() {
        let n = 3 * SORT_BLOCK + 123;
        let pos: Vec<DVec2> = (0..n)
            .map(|k| {
                let h = (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
                DVec2::new((h >> 40) as f64 / (1u64 << 24) as f64, (h & 0xffff) as f64 / 65536.0)
            })
            .collect();
        let mut grid = Grid::new(2, [0.0; 3], [1.0; 3], [false; 3], 0.05);
        let key = |x: DVec2| grid.key(grid.coord(x));
        let mut expected: Vec<u32> = (0..n as u32).collect();
        expected.sort_by_key(|&i| key(pos[i as usize]));
        for threads in [1, 2, 3, 5] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let order = pool.install(|| grid.build(&pos)).unwrap();
            assert_eq!(order, expected, "{threads} threads");
            let mut outside = pos.clone();
            outside[2 * SORT_BLOCK + 7].x = 2.0;
            outside[3 * SORT_BLOCK + 1].y = -1.0;
            let err = pool.install(|| grid.build(&outside));
            assert_eq!(err, Err(OutsideGrid { index: 2 * SORT_BLOCK + 7 }));
        }
    }
}
