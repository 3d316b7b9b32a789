//! The wetting front: free water entering the pores of a porous soil.
//!
//! A particle of free water carries m = ρ0 dx^d; the pores of porosity n hold n ρ0 dx^d
//! where a particle sits. In the pores it must spread to m/(n ρ0) before its intrinsic
//! density ρ̄/n is water's, and it cannot spread as fast as it enters: read at once, the
//! porosity makes it a compression by up to 1/n, a pressure B (n^-7 - 1) with Tait that
//! blows water and soil apart. Such a particle is *heavy*: m > n ρ0 dx^d (1 + ε),
//! ε = [`WETTING`] (pore water with its own share, as at a scene's start or created in a
//! reservoir next to soil, is not).
//!
//! A heavy particle's equation of state takes its intrinsic density less an offset Δ_i,
//! ρ_w = ρ̄_i/n_i - Δ_i, capped at ρ0 (1 + ε) and floored at ρ̄_i (the porosity it sees,
//! ρ̄_i/ρ_w, at most 1). Δ_i relaxes towards the value that gives the particle the pressure
//! of the water around it,
//!   Δ*_i = ρ̄_i/n_i - ρ_eos(max(0, p̄_i)),  p̄_i = Σ_j V_j p_j W_ij / Σ_j V_j W_ij
//! over its water neighbours j ≠ i (last step's pressures; 0 where there are none, in dry
//! pores), as Δ_i += (Δ*_i - Δ_i)(1 - e^{-dt/τ}), τ = [`RELAXATION`] h/c0. Against a
//! compression as fast as sound the particle keeps water's stiffness; its excess over its
//! neighbours, the particle's size and not a pressure of the pores, fades over twenty
//! acoustic crossings of the kernel, while a region the river filled keeps the pressure its
//! particles share. A particle that turns heavy starts with the offset that keeps its
//! pressure. With the cap alone a particle that ran up into dry pores above a river stood at
//! the cap, 20-36 kPa among water at a few hundred pascals, and was blown out of the soil at
//! metres per second; in `embankment_flood_quick` (c0 = 50 m/s, a cap of 145 kPa) the river
//! water in the embankment stood near the cap (95th percentile 100-140 kPa against the
//! river's 34 kPa) and the plate's load swung between 20 and 58 kPa.

use crate::solver::core::kernel::Kernel;
use crate::solver::core::material::FluidModel;
use crate::solver::core::neighbours::Neighbours;
use crate::solver::core::particles::{Kind, Particles};
use crate::solver::core::vector::Vector;
use rayon::prelude::*;
use std::collections::BTreeMap;

/// The compression a heavy particle may take at most, and the excess mass over its pores'
/// share that makes it heavy.
pub const WETTING: f64 = 0.05;

/// The offset's relaxation time in acoustic crossings of the kernel, h/c0.
pub const RELAXATION: f64 = 20.0;

/// The heavy water particles' intrinsic-density offsets Δ_i, by particle id: the one
/// seepage state that persists from step to step (a checkpoint holds it).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Wetting {
    /// Δ_i of every heavy particle (kg/m^d), by id.
    pub offsets: BTreeMap<u32, f64>,
}

impl Wetting {
    /// Raises the porosity the heavy water particles see so that their equation of state
    /// takes ρ̄/n - Δ (module documentation), and updates the offsets; `porosity` holds the
    /// skeleton's porosity at every particle, `wall_volume` is dx^d.
    #[allow(clippy::too_many_arguments)]
    pub fn limit<V: Vector, N: Neighbours>(
        &mut self,
        porosity: &mut [f64],
        p: &Particles<V>,
        neighbours: &N,
        kernel: &Kernel,
        water: &FluidModel,
        wall_volume: f64,
        dt: f64,
    ) {
        let (rho0, share) = (water.rho0, water.rho0 * wall_volume * (1.0 + WETTING));
        let heavy: Vec<bool> = (0..p.len())
            .map(|i| p.kind[i] == Kind::Fluid && porosity[i] < 1.0 && p.mass[i] > porosity[i] * share)
            .collect();
        if !heavy.iter().any(|&h| h) {
            self.offsets.clear();
            return;
        }
        let relax = -(-dt / (RELAXATION * kernel.h / water.c0)).exp_m1();
        let n = &*porosity;
        let targets: Vec<(usize, f64)> = (0..p.len())
            .into_par_iter()
            .with_min_len(1024)
            .filter(|&i| heavy[i])
            .map(|i| {
                let (mut wsum, mut psum) = (0.0, 0.0);
                neighbours.for_each_neighbour(&p.pos, i, |j, _, r2| {
                    if p.kind[j] == Kind::Fluid && j != i {
                        let vw = p.mass[j] / p.rho[j] * kernel.w(r2.sqrt());
                        wsum += vw;
                        psum += vw * p.pressure[j];
                    }
                });
                let around = if wsum > 0.0 { (psum / wsum).max(0.0) } else { 0.0 };
                (i, p.rho[i] / n[i] - water.density(around))
            })
            .collect();
        let mut offsets = BTreeMap::new();
        for (i, target) in targets {
            let rho_w = p.rho[i] / porosity[i];
            let old = self.offsets.get(&p.id[i]).copied().unwrap_or_else(|| rho_w - water.density(p.pressure[i]));
            let offset = old + (target - old) * relax;
            offsets.insert(p.id[i], offset);
            let seen = (rho_w - offset).max(p.rho[i]).min(rho0 * (1.0 + WETTING));
            porosity[i] = (p.rho[i] / seen).min(1.0);
        }
        self.offsets = offsets;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::core::kernel::KernelKind;
    use crate::solver::core::neighbours::Grid;
    use glam::DVec2;

    const DX: f64 = 0.02;
    const N: f64 = 0.4;

    fn water() -> FluidModel {
        FluidModel { rho0: 1000.0, c0: 25.0, mu: 1e-3, ..Default::default() }
    }

    /// Pore water (its share n ρ0 dx², apparent density n ρ0, pressure `p_pore`) on a 9 x 9
    /// lattice, or none, and one river particle (ρ0 dx², ρ0, no pressure) at its centre.
    fn scene(pore_water: bool, p_pore: f64) -> (Particles<DVec2>, Grid, Kernel, usize) {
        lattice(pore_water, N, p_pore)
    }

    /// As [`scene`], the lattice's particles `share` ρ0 dx² each (N: pore water; 1: river water
    /// that filled the pores).
    fn lattice(pore_water: bool, share: f64, p_pore: f64) -> (Particles<DVec2>, Grid, Kernel, usize) {
        let w = water();
        let mut p = Particles::default();
        if pore_water {
            for j in -4..=4 {
                for i in -4..=4 {
                    if (i, j) != (0, 0) {
                        let x = DVec2::new(i as f64, j as f64) * DX;
                        p.push(Kind::Fluid, 0, x, DVec2::ZERO, N * w.density(p_pore), share * w.rho0 * DX * DX);
                        let k = p.len() - 1;
                        p.pressure[k] = p_pore;
                    }
                }
            }
        }
        p.push(Kind::Fluid, 0, DVec2::new(0.1, 0.2) * DX, DVec2::ZERO, w.rho0, w.rho0 * DX * DX);
        let river = p.id[p.len() - 1];
        let kernel = Kernel::new(KernelKind::CubicSpline, 1.3 * DX, 2);
        let mut grid = Grid::new(2, [-0.2, -0.2, 0.0], [0.2, 0.2, 0.0], [false; 3], kernel.support);
        let order = grid.build(&p.pos).unwrap();
        p.permute(&order, false);
        let i = (0..p.len()).find(|&i| p.id[i] == river).unwrap();
        (p, grid, kernel, i)
    }

    /// `steps` calls of [`Wetting::limit`] at dt = h/c0, each on the skeleton's porosity N
    /// (as the porosity pass gives it every step); the pressures the porosities seen give.
    fn run(p: &mut Particles<DVec2>, grid: &Grid, kernel: &Kernel, steps: usize) -> (Wetting, Vec<f64>) {
        let (w, mut wetting) = (water(), Wetting::default());
        let mut seen = vec![N; p.len()];
        for _ in 0..steps {
            seen.fill(N);
            wetting.limit(&mut seen, p, grid, kernel, &w, DX * DX, kernel.h / w.c0);
            for ((pr, rho), n) in p.pressure.iter_mut().zip(&p.rho).zip(&seen) {
                *pr = w.pressure(rho / n);
            }
        }
        (wetting, seen)
    }

    #[test]
    fn a_river_particle_in_pores_takes_the_pressure_of_the_pore_water_around_it() {
        let (mut p, grid, kernel, i) = scene(true, 2000.0);
        let before = p.pressure.clone();
        // at once: the pressure it had, not the 1/n compression of its porosity
        let (wetting, seen) = run(&mut p, &grid, &kernel, 1);
        assert_eq!(wetting.offsets.len(), 1);
        let first = water().pressure(p.rho[i] / seen[i]);
        assert!(first.abs() < 0.06 * 2000.0, "{first}");
        // the pore water is untouched
        assert!((0..p.len()).filter(|&j| j != i).all(|j| seen[j] == N && (p.pressure[j] - before[j]).abs() < 1e-6));
        // after many relaxation times: the pore water's pressure
        let (_, seen) = run(&mut p, &grid, &kernel, (20.0 * RELAXATION) as usize);
        let last = water().pressure(p.rho[i] / seen[i]);
        assert!((last - 2000.0).abs() < 1e-3, "{last}");
    }

    #[test]
    fn in_dry_pores_it_carries_no_pressure_and_the_cap_holds() {
        // it keeps the pressure it had, then loses it; above the cap's, it takes the cap's
        let (mut p, grid, kernel, i) = scene(false, 0.0);
        p.pressure[i] = 3.0e4;
        let (_, seen) = run(&mut p, &grid, &kernel, 1);
        let first = water().pressure(p.rho[i] / seen[i]);
        assert!(first < 3.0e4 && first > 0.9 * 3.0e4, "{first}");
        let cap = water().pressure(water().rho0 * (1.0 + WETTING));
        p.pressure[i] = 1.0e5;
        let (_, seen) = run(&mut p, &grid, &kernel, 1);
        assert!((water().pressure(p.rho[i] / seen[i]) - cap).abs() < 1e-6 * cap);
        let (_, seen) = run(&mut p, &grid, &kernel, (20.0 * RELAXATION) as usize);
        assert!(water().pressure(p.rho[i] / seen[i]).abs() < 1e-3);
        // among pore water at a pressure above the cap's: the cap
        let (mut p, grid, kernel, i) = scene(true, 1.0e6);
        let (_, seen) = run(&mut p, &grid, &kernel, (20.0 * RELAXATION) as usize);
        assert!((p.rho[i] / seen[i] - water().rho0 * (1.0 + WETTING)).abs() < 1e-9);
    }

    #[test]
    fn a_region_the_river_filled_keeps_its_pressure() {
        // every particle heavy: each relaxes to its neighbours', which share its pressure
        let (mut p, grid, kernel, i) = lattice(true, 1.0, 2000.0);
        p.pressure.fill(2000.0);
        let (wetting, seen) = run(&mut p, &grid, &kernel, (20.0 * RELAXATION) as usize);
        assert_eq!(wetting.offsets.len(), p.len());
        let centre = water().pressure(p.rho[i] / seen[i]);
        assert!((centre - 2000.0).abs() < 20.0, "{centre}");
    }

    #[test]
    fn free_water_and_pore_water_have_no_offset() {
        let (p, grid, kernel, _) = scene(true, 500.0);
        let (w, mut wetting) = (water(), Wetting::default());
        wetting.offsets.insert(12345, 1.0);
        // free water (porosity 1): nothing heavy, the offsets cleared, the porosities kept
        let mut seen = vec![1.0; p.len()];
        wetting.limit(&mut seen, &p, &grid, &kernel, &w, DX * DX, 1e-4);
        assert!(wetting.offsets.is_empty() && seen.iter().all(|&n| n == 1.0));
    }
}
