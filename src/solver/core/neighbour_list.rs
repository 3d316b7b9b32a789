//! The step's neighbour list: for every particle that needs one, the indices of its
//! neighbours within the kernel support, found once per step from the cell grid and then read
//! by every pass before the integration (wall interpolation, fluid and solid forces, the
//! artificial stress, hourglass control, the seepage pairs). One sweep over the grid's
//! candidates (9 cells in 2D, 27 in 3D, of which about a third resp. a sixth are within the
//! support) instead of one per pass.
//!
//! The list keeps the grid's order of neighbours and recomputes x_ij and r2 with the same
//! operations, so a pass gives bitwise the same result on the list as on the grid.
//!
//! A wall's list holds only its free neighbours, since every pass that reads a wall's
//! neighbours reads only those (the wall interpolation, the seepage pairs); idle walls get no
//! list: a wall particle with no free particle in the cells around it has none within the
//! support (the cells are one support wide).

use super::lanes::{Isa, LaneFn, LaneVec, Lanes, WIDTH, dot_vec, gather_vec, run};
use super::neighbours::{Grid, Neighbours, Run};
use super::particles::Kind;
use super::vector::Vector;
use rayon::prelude::*;

/// Neighbour indices per particle (compressed rows, in chunks of [`CHUNK`] particles), with
/// periodic image codes where the grid has periodic axes.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    /// Chunk `i / CHUNK` holds the row of particle i. The chunks are built in parallel and kept
    /// from step to step, so that their buffers are reused (no concatenation, no regrowth).
    chunks: Vec<Chunk>,
    /// The grid's periods (for the image shifts).
    period: [f64; 3],
    /// Particles with a list.
    listed: usize,
    /// Scratch: the positions by axis (contiguous lanes for the distance test).
    coords: [Vec<f64>; 3],
    /// Scratch: free particles before each index.
    free_before: Vec<u32>,
    /// Scratch: bit j % 64 of word j / 64 is set when particle j is free.
    free_bits: Vec<u64>,
    /// List every wall particle, idle ones too (for the benchmark of what skipping them saves).
    pub every_wall: bool,
}

/// The rows of [`CHUNK`] consecutive particles: `offsets[k]..offsets[k + 1]` index the
/// neighbours (and image codes) of the chunk's k-th particle.
#[derive(Clone, Debug, Default)]
struct Chunk {
    offsets: Vec<u32>,
    js: Vec<u32>,
    images: Vec<u8>,
    listed: usize,
}

/// One chunk of the parallel build, as a lane computation: the candidates of each run go
/// through the distance test eight at a time.
struct BuildChunk<'a, V> {
    grid: &'a Grid,
    pos: &'a [V],
    /// The positions by axis, padded by WIDTH zeros.
    coords: &'a [Vec<f64>; 3],
    kind: &'a [Kind],
    free_before: &'a [u32],
    /// Bit j % 64 of word j / 64: particle j is free (one word of padding).
    free_bits: &'a [u64],
    range: std::ops::Range<usize>,
    periodic: bool,
    every_wall: bool,
    /// Where the rows go (its buffers are cleared and refilled).
    chunk: &'a mut Chunk,
}

impl<V: Vector> LaneFn for BuildChunk<'_, V> {
    type Output = ();
    #[inline(always)]
    fn call<L: Lanes>(self) {
        let BuildChunk { grid, pos, coords, kind, free_before, free_bits, range, periodic, every_wall, chunk } = self;
        let support2 = L::splat(grid.support2());
        let Chunk { offsets, js, images, listed } = chunk;
        offsets.clear();
        offsets.push(0);
        js.clear();
        images.clear();
        *listed = 0;
        let mut runs = [Run::EMPTY; 18];
        for i in range {
            let xi = pos[i];
            let nruns = grid.runs(xi, &mut runs);
            let runs = &runs[..nruns];
            // a wall needs a list only with a free particle in its cells: a run [a, b) holds
            // one when free_before[b] > free_before[a]
            let needed =
                every_wall || kind[i].is_free() || runs.iter().any(|r| free_before[r.end] > free_before[r.start]);
            // a wall keeps only its free neighbours (all of them when every wall is listed)
            let only_free = !every_wall && !kind[i].is_free();
            if needed {
                for r in runs {
                    if only_free && free_before[r.end] == free_before[r.start] {
                        continue; // a run of walls only
                    }
                    let xs = xi - r.shift;
                    let xs: [L; 3] =
                        std::array::from_fn(|axis| L::splat(if axis < V::DIM { xs.get(axis) } else { 0.0 }));
                    js.reserve(r.end - r.start + WIDTH);
                    let mut start = r.start;
                    while start < r.end {
                        let n = (r.end - start).min(WIDTH);
                        let free = if only_free { free_lanes(free_bits, start) } else { 0xff };
                        if free == 0 {
                            start += n; // eight walls
                            continue;
                        }
                        // x_ij = (x_i - shift) - x_j and r2 as the grid computes them
                        let mut r2 = L::zero();
                        for (axis, c) in coords.iter().enumerate().take(V::DIM) {
                            // SAFETY: the coordinate arrays are padded by WIDTH past the last particle
                            let d = xs[axis].sub(unsafe { L::load(c.as_ptr().add(start)) });
                            r2 = if axis == 0 { d.mul(d) } else { r2.add(d.mul(d)) };
                        }
                        let mut bits = L::bits(r2.lt(support2)) & (0xffu16 >> (WIDTH - n)) as u8;
                        if (start..start + n).contains(&i) {
                            bits &= !(1u8 << (i - start));
                        }
                        bits &= free;
                        let cand: [u32; WIDTH] = std::array::from_fn(|l| (start + l) as u32);
                        // SAFETY: WIDTH slots were reserved past the end
                        unsafe {
                            let kept = L::compress(&cand, bits, js.as_mut_ptr().add(js.len()));
                            js.set_len(js.len() + kept);
                        }
                        start += n;
                    }
                    if periodic {
                        images.resize(js.len(), r.image);
                    }
                }
            }
            let count = js.len() as u32 - offsets[offsets.len() - 1];
            *listed += usize::from(kind[i].is_free() || count > 0);
            offsets.push(js.len() as u32);
        }
    }
}

/// Which of the eight candidates from `start` on are free particles, as lane bits.
#[inline(always)]
fn free_lanes(free_bits: &[u64], start: usize) -> u8 {
    let (word, bit) = (start / 64, start % 64);
    let low = free_bits[word] >> bit;
    let high = if bit > 64 - WIDTH { free_bits[word + 1] << (64 - bit) } else { 0 };
    (low | high) as u8
}

/// Particles per chunk of the parallel build.
const CHUNK: usize = 512;

impl NeighbourList {
    /// Builds the list from `grid` (just built on `pos`): every free particle, and every wall
    /// particle with a free particle in its neighbour cells (its free neighbours only).
    pub fn build<V: Vector>(&mut self, grid: &Grid, pos: &[V], kind: &[Kind], isa: Isa) {
        let n = pos.len();
        let periodic = grid.any_periodic();
        // free particles before each index: a candidate run [a, b) holds a free one when
        // free_before[b] > free_before[a]
        let (free_before, free_bits) = (&mut self.free_before, &mut self.free_bits);
        free_before.clear();
        free_before.reserve(n + 1);
        free_before.push(0u32);
        free_bits.clear();
        free_bits.resize(n / 64 + 2, 0);
        let mut count = 0u32;
        for (j, k) in kind.iter().enumerate() {
            count += u32::from(k.is_free());
            free_before.push(count);
            free_bits[j / 64] |= u64::from(k.is_free()) << (j % 64);
        }
        for (axis, c) in self.coords.iter_mut().enumerate().take(V::DIM) {
            c.clear();
            c.extend(pos.iter().map(|x| x.get(axis)));
            c.resize(n + WIDTH, 0.0);
        }
        let (coords, every_wall) = (&self.coords, self.every_wall);
        let (free_before, free_bits) = (&self.free_before, &self.free_bits);
        self.chunks.resize_with(n.div_ceil(CHUNK), Chunk::default);
        self.chunks.par_iter_mut().enumerate().for_each(|(c, chunk)| {
            let range = c * CHUNK..((c + 1) * CHUNK).min(n);
            run(isa, BuildChunk { grid, pos, coords, kind, free_before, free_bits, range, periodic, every_wall, chunk })
        });
        self.listed = self.chunks.iter().map(|c| c.listed).sum();
        self.period = grid.period();
    }

    /// The neighbours of particle i and their image codes (empty without periodic axes).
    #[inline(always)]
    fn row(&self, i: usize) -> (&[u32], &[u8]) {
        let chunk = &self.chunks[i / CHUNK];
        let k = i % CHUNK;
        let (a, b) = (chunk.offsets[k] as usize, chunk.offsets[k + 1] as usize);
        let images = if chunk.images.is_empty() { &[][..] } else { &chunk.images[a..b] };
        (&chunk.js[a..b], images)
    }

    /// Number of (ordered) neighbour pairs.
    pub fn pairs(&self) -> usize {
        self.chunks.iter().map(|c| c.js.len()).sum()
    }

    /// Particles that have a list (free particles and the walls near them).
    pub fn listed(&self) -> usize {
        self.listed
    }

    /// Bytes held by the list.
    pub fn memory_bytes(&self) -> usize {
        let chunks: usize =
            self.chunks.iter().map(|c| 4 * (c.offsets.capacity() + c.js.capacity()) + c.images.capacity()).sum();
        chunks
            + 4 * self.free_before.capacity()
            + 8 * self.free_bits.capacity()
            + 8 * self.coords.iter().map(Vec::capacity).sum::<usize>()
    }
}

/// One group of up to eight neighbours of a particle, for the lane passes: indices padded
/// with the particle itself, the count of real ones, and each lane's periodic shift
/// (x_ij = (x_i - shift) - x_j).
pub struct Group<L: Lanes> {
    /// Neighbour indices (the padding lanes hold i).
    pub js: [u32; WIDTH],
    /// Real neighbours among them (the first `n`).
    pub n: usize,
    /// Lanes below `n`.
    pub valid: L::Mask,
    /// Per-axis periodic shift of each lane (`None` without periodic axes).
    pub shift: Option<[L; 3]>,
}

impl<L: Lanes> Group<L> {
    /// x_ij = (x_i - shift) - x_j and r² = |x_ij|² in the group's lanes, from `xi` (x_i in
    /// every lane) and the positions at the offsets `idx_v` (stride `V::DIM`) of the group's
    /// indices.
    #[inline(always)]
    pub fn separation<V: Vector>(&self, xi: &LaneVec<L>, pos: &[V], idx_v: L::Index) -> (LaneVec<L>, L) {
        // SAFETY: the group holds particle indices (the padding is the particle itself)
        let xj = unsafe { gather_vec::<L, V>(pos, idx_v) };
        let mut xij = [L::zero(); 3];
        for axis in 0..V::DIM {
            let xs_i = match &self.shift {
                Some(s) => xi[axis].sub(s[axis]),
                None => xi[axis],
            };
            xij[axis] = xs_i.sub(xj[axis]);
        }
        (xij, dot_vec::<L, V>(&xij, &xij))
    }
}

impl NeighbourList {
    /// The neighbours of `i` in groups of eight, in the list's order. (An iterator, not a
    /// callback, so that the loop body is compiled in the lane pass's own function.)
    #[inline(always)]
    pub fn groups<L: Lanes, V: Vector>(&self, i: usize) -> Groups<'_, L, V> {
        let (js, images) = self.row(i);
        Groups { js, images, period: self.period, i, _lanes: std::marker::PhantomData }
    }
}

/// Iterator of [`NeighbourList::groups`].
pub struct Groups<'a, L, V> {
    /// The neighbours not yet handed out, and their image codes (empty without periodic axes).
    js: &'a [u32],
    images: &'a [u8],
    period: [f64; 3],
    i: usize,
    _lanes: std::marker::PhantomData<(L, V)>,
}

impl<L: Lanes, V: Vector> Iterator for Groups<'_, L, V> {
    type Item = Group<L>;
    #[inline(always)]
    fn next(&mut self) -> Option<Group<L>> {
        if self.js.is_empty() {
            return None;
        }
        let n = self.js.len().min(WIDTH);
        // a fixed-size copy for a full group (a variable-length one is a call to memcpy)
        let js: [u32; WIDTH] = match self.js.first_chunk::<WIDTH>() {
            Some(full) => *full,
            None => std::array::from_fn(|l| if l < n { self.js[l] } else { self.i as u32 }),
        };
        self.js = &self.js[n..];
        let shift = if self.images.is_empty() {
            None
        } else {
            let mut s = [[0.0; WIDTH]; 3];
            let (images, rest) = self.images.split_at(n);
            self.images = rest;
            for (l, &image) in images.iter().enumerate() {
                let v = image_shift::<V>(self.period, image);
                for (axis, sa) in s.iter_mut().enumerate().take(V::DIM) {
                    sa[l] = v.get(axis);
                }
            }
            Some([L::from_array(s[0]), L::from_array(s[1]), L::from_array(s[2])])
        };
        Some(Group { js, n, valid: L::first(n), shift })
    }
}

/// The shift of a periodic image code of [`Grid::for_each_range`]: the same values the grid
/// adds (plus or minus the period, or 0).
#[inline(always)]
fn image_shift<V: Vector>(period: [f64; 3], image: u8) -> V {
    let mut s = V::ZERO;
    let mut code = image;
    for (a, &p) in period.iter().enumerate().take(V::DIM) {
        match code % 3 {
            0 => s.set(a, -p),
            2 => s.set(a, p),
            _ => {}
        }
        code /= 3;
    }
    s
}

impl Neighbours for NeighbourList {
    #[inline(always)]
    fn for_each_neighbour<V: Vector, F: FnMut(usize, V, f64)>(&self, pos: &[V], i: usize, mut f: F) {
        let xi = pos[i];
        let (js, images) = self.row(i);
        if images.is_empty() {
            for &j in js {
                // the grid's arithmetic: (x_i - 0) - x_j
                let xij = (xi - V::ZERO) - pos[j as usize];
                f(j as usize, xij, xij.length_squared());
            }
        } else {
            for (&j, &image) in js.iter().zip(images) {
                let xij = (xi - image_shift::<V>(self.period, image)) - pos[j as usize];
                f(j as usize, xij, xij.length_squared());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    fn pairs_of<N: Neighbours>(nb: &N, pos: &[DVec2], i: usize) -> Vec<(usize, [u64; 2], u64)> {
        let mut out = Vec::new();
        nb.for_each_neighbour(pos, i, |j, x, r2| out.push((j, [x.x.to_bits(), x.y.to_bits()], r2.to_bits())));
        out
    }

    /// The list gives the grid's pairs, in its order, bit for bit, also across periodic edges;
    /// walls get their free neighbours only, idle walls none.
    #[test]
    fn the_list_repeats_the_grid_bit_for_bit() {
        for periodic in [[false; 3], [true, false, false], [true, true, false]] {
            let mut grid = Grid::new(2, [0.0, 0.0, 0.0], [1.0, 1.0, 0.0], periodic, 0.13);
            // a jittered lattice: free particles in the lower half, walls everywhere else
            let mut pos = Vec::new();
            let mut kind = Vec::new();
            for k in 0..400 {
                let (a, b) = ((k % 20) as f64, (k / 20) as f64);
                let jitter = ((k * 7919) % 13) as f64 * 1e-3;
                pos.push(DVec2::new((a + 0.5) * 0.05 + jitter, (b + 0.5) * 0.05 - jitter * 0.5));
                kind.push(if b < 10.0 { Kind::Fluid } else { Kind::Wall });
            }
            let order = grid.build(&pos).unwrap();
            let pos: Vec<DVec2> = order.iter().map(|&i| pos[i as usize]).collect();
            let kind: Vec<Kind> = order.iter().map(|&i| kind[i as usize]).collect();
            let mut list = NeighbourList::default();
            list.build(&grid, &pos, &kind, Isa::detect());
            let mut idle = 0;
            for i in 0..pos.len() {
                let from_list = pairs_of(&list, &pos, i);
                let from_grid = pairs_of(&grid, &pos, i);
                if kind[i].is_free() {
                    assert_eq!(from_list, from_grid, "particle {i}, periodic {periodic:?}");
                } else {
                    // a wall: its free neighbours only, in the grid's order
                    let free: Vec<_> = from_grid.iter().filter(|p| kind[p.0].is_free()).cloned().collect();
                    assert_eq!(from_list, free, "wall {i}, periodic {periodic:?}");
                    idle += usize::from(free.is_empty());
                }
            }
            // every wall listed (the benchmark of the idle walls): the grid's pairs for all
            let mut all = NeighbourList { every_wall: true, ..Default::default() };
            all.build(&grid, &pos, &kind, Isa::detect());
            for i in 0..pos.len() {
                assert_eq!(pairs_of(&all, &pos, i), pairs_of(&grid, &pos, i), "particle {i}, every wall");
            }
            assert!(idle > 50, "walls far from the free particles are idle: {idle}");
            assert!(list.pairs() > 1000 && list.listed() < pos.len());
        }
    }
}
