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
//! Idle walls get no list: a wall particle with no free particle in the cells around it has
//! none within the support (the cells are one support wide), and every pass that reads a
//! wall's neighbours reads only its free ones.

use super::neighbours::{Grid, Neighbours};
use super::particles::Kind;
use super::vector::Vector;
use rayon::prelude::*;

/// Neighbour indices per particle (compressed rows), with periodic image codes where the grid
/// has periodic axes.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    /// `offsets[i]..offsets[i + 1]` index the neighbours of particle i.
    offsets: Vec<u32>,
    /// Neighbour indices.
    js: Vec<u32>,
    /// Periodic image code per neighbour (empty without periodic axes).
    images: Vec<u8>,
    /// The grid's periods (for the image shifts).
    period: [f64; 3],
    /// Particles with a list.
    listed: usize,
}

/// What one chunk of the parallel build found: neighbour counts per particle, the neighbours,
/// their image codes, and how many of its particles have a list.
struct Chunk {
    counts: Vec<u32>,
    js: Vec<u32>,
    images: Vec<u8>,
    listed: usize,
}

/// Particles per chunk of the parallel build.
const CHUNK: usize = 512;

impl NeighbourList {
    /// Builds the list from `grid` (just built on `pos`): every free particle, and every wall
    /// particle with a free particle in its neighbour cells.
    pub fn build<V: Vector>(&mut self, grid: &Grid, pos: &[V], kind: &[Kind]) {
        let n = pos.len();
        let periodic = grid.any_periodic();
        // free particles before each index: a candidate run [a, b) holds a free one when
        // free_before[b] > free_before[a]
        let mut free_before = Vec::with_capacity(n + 1);
        free_before.push(0u32);
        let mut count = 0u32;
        for k in kind {
            count += u32::from(k.is_free());
            free_before.push(count);
        }
        let support2 = grid.support2();
        let chunks: Vec<Chunk> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let range = c * CHUNK..((c + 1) * CHUNK).min(n);
                let mut counts = Vec::with_capacity(range.len());
                let mut js = Vec::with_capacity(range.len() * 24);
                let mut images = Vec::new();
                let mut listed = 0;
                for i in range {
                    let before = js.len();
                    let xi = pos[i];
                    let needed = kind[i].is_free() || {
                        let mut near_free = false;
                        grid.for_each_range(xi, |a, b, _, _| near_free |= free_before[b] > free_before[a]);
                        near_free
                    };
                    if needed {
                        grid.for_each_range(xi, |a, b, shift, image| {
                            let xs = xi - shift;
                            // branch-free compaction: every candidate is written, the count
                            // moves on only for those within the support
                            let mut kept = js.len();
                            js.resize(kept + (b - a), 0);
                            for (j, &xj) in pos.iter().enumerate().take(b).skip(a) {
                                let xij = xs - xj;
                                js[kept] = j as u32;
                                kept += usize::from((xij.length_squared() < support2) & (j != i));
                            }
                            if periodic {
                                images.resize(kept, image);
                            }
                            js.truncate(kept);
                        });
                    }
                    let count = js.len() - before;
                    listed += usize::from(kind[i].is_free() || count > 0);
                    counts.push(count as u32);
                }
                Chunk { counts, js, images, listed }
            })
            .collect();
        self.offsets.clear();
        self.offsets.reserve(n + 1);
        self.offsets.push(0);
        self.js.clear();
        self.images.clear();
        let mut total = 0u32;
        self.listed = 0;
        for Chunk { counts, js, images, listed } in &chunks {
            self.listed += listed;
            for &k in counts {
                total += k;
                self.offsets.push(total);
            }
            self.js.extend_from_slice(js);
            self.images.extend_from_slice(images);
        }
        self.period = grid.period();
    }

    /// Number of (ordered) neighbour pairs.
    pub fn pairs(&self) -> usize {
        self.js.len()
    }

    /// Particles that have a list (free particles and the walls near them).
    pub fn listed(&self) -> usize {
        self.listed
    }

    /// Bytes held by the list.
    pub fn memory_bytes(&self) -> usize {
        4 * (self.offsets.capacity() + self.js.capacity()) + self.images.capacity()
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
        let (a, b) = (self.offsets[i] as usize, self.offsets[i + 1] as usize);
        if self.images.is_empty() {
            for &j in &self.js[a..b] {
                // the grid's arithmetic: (x_i - 0) - x_j
                let xij = (xi - V::ZERO) - pos[j as usize];
                f(j as usize, xij, xij.length_squared());
            }
        } else {
            for (&j, &image) in self.js[a..b].iter().zip(&self.images[a..b]) {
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
    /// idle walls get none.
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
            list.build(&grid, &pos, &kind);
            let mut idle = 0;
            for i in 0..pos.len() {
                let from_list = pairs_of(&list, &pos, i);
                let from_grid = pairs_of(&grid, &pos, i);
                let near_free = from_grid.iter().any(|p| kind[p.0].is_free());
                if kind[i].is_free() || near_free {
                    assert_eq!(from_list, from_grid, "particle {i}, periodic {periodic:?}");
                } else if from_list.is_empty() {
                    idle += 1;
                } else {
                    // a wall with free particles in its cells but none within the support
                    assert_eq!(from_list, from_grid, "particle {i}, periodic {periodic:?}");
                }
            }
            assert!(idle > 50, "walls far from the free particles are idle: {idle}");
            assert!(list.pairs() > 1000 && list.listed() < pos.len());
        }
    }
}
