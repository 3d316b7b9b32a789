//! Water entering and leaving the scene, as the app shows it: the reservoirs' and drains'
//! boxes with each reservoir's level (drawn over the view), the phreatic surface of a seepage
//! scene, and the samples of the level and discharge plots.

use crate::solver::core::particles::Kind;
use crate::solver::{Simulation, Vector};

/// A reservoir's or drain's box as the view draws it.
#[derive(Clone, Debug, PartialEq)]
pub struct OpenBox {
    /// Its name in the case.
    pub name: String,
    /// Lower corner (z = 0 in 2D).
    pub min: [f32; 3],
    /// Upper corner.
    pub max: [f32; 3],
    /// A reservoir's level now (m, the vertical coordinate); None for a drain.
    pub level: Option<f64>,
}

/// The reservoirs (with their levels at the simulation's time), then the drains.
pub fn open_boxes<V: Vector>(s: &Simulation<V>) -> Vec<OpenBox> {
    let Some(o) = s.open_boundaries_state() else { return Vec::new() };
    let f32s = |v: V| v.to_array3().map(|x| x as f32);
    let reservoirs = o.reservoirs.iter().enumerate().map(|(k, r)| OpenBox {
        name: r.name.clone(),
        min: f32s(r.min),
        max: f32s(r.max),
        level: Some(o.level(k, s.time)),
    });
    let drains =
        o.drains.iter().map(|d| OpenBox { name: d.name.clone(), min: f32s(d.min), max: f32s(d.max), level: None });
    reservoirs.chain(drains).collect()
}

/// The open boundaries' state at one time, for the plots.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FlowSample {
    /// Simulated time (s).
    pub time: f64,
    /// Each reservoir's level (m).
    pub level: Vec<f64>,
    /// Each reservoir's water surface: its highest water particle inside the box + dx/2 (the
    /// box's floor when it holds none).
    pub surface: Vec<f64>,
    /// Each reservoir's cumulative inflow less outflow (kg, kg/m in 2D).
    pub net_inflow: Vec<f64>,
    /// Each drain's cumulative outflow (kg, kg/m in 2D).
    pub drained: Vec<f64>,
}

/// The sample of `s` now; None without reservoirs or drains.
pub fn flow_sample<V: Vector>(s: &Simulation<V>) -> Option<FlowSample> {
    let o = s.open_boundaries_state()?;
    let (p, up, half) = (&s.particles, V::DIM - 1, 0.5 * s.settings.dx);
    let inside = |x: V, lo: V, hi: V| (0..V::DIM).all(|a| x.get(a) >= lo.get(a) && x.get(a) <= hi.get(a));
    let surface = o
        .reservoirs
        .iter()
        .map(|r| {
            (0..p.len())
                .filter(|&i| p.kind[i] == Kind::Fluid && inside(p.pos[i], r.min, r.max))
                .map(|i| p.pos[i].get(up) + half)
                .fold(r.min.get(up), f64::max)
        })
        .collect();
    let f = &o.flows;
    Some(FlowSample {
        time: s.time,
        level: (0..o.reservoirs.len()).map(|k| o.level(k, s.time)).collect(),
        surface,
        net_inflow: f.inflow.iter().zip(&f.outflow).map(|(i, o)| i - o).collect(),
        drained: f.drained.clone(),
    })
}

/// The names of the reservoirs and of the drains, and the water's reference density (kg/m³).
pub fn open_names<V: Vector>(s: &Simulation<V>) -> (Vec<String>, Vec<String>, f64) {
    match s.open_boundaries_state() {
        Some(o) => (
            o.reservoirs.iter().map(|r| r.name.clone()).collect(),
            o.drains.iter().map(|d| d.name.clone()).collect(),
            o.water.rho0,
        ),
        None => (Vec::new(), Vec::new(), 1000.0),
    }
}

/// Discharge rates from cumulative masses: at each sample from the second on, (t, the change
/// of each series over the trailing `window` seconds, at least one sample back, / its time).
pub fn rates(samples: &[FlowSample], window: f64) -> Vec<(f64, Vec<f64>)> {
    let series = |s: &FlowSample| s.net_inflow.iter().chain(&s.drained).copied().collect::<Vec<f64>>();
    let mut out = Vec::new();
    let mut j = 0;
    for k in 1..samples.len() {
        while j + 1 < k && samples[j + 1].time <= samples[k].time - window {
            j += 1;
        }
        let dt = samples[k].time - samples[j].time;
        if dt <= 0.0 {
            continue;
        }
        let (a, b) = (series(&samples[j]), series(&samples[k]));
        out.push((samples[k].time, a.iter().zip(&b).map(|(a, b)| (b - a) / dt).collect()));
    }
    out
}

/// The phreatic surface of a 2D seepage scene (the top of the saturated region), as runs of
/// points; None in 3D or without seepage (porous soil and water).
pub fn phreatic_surface<V: Vector>(s: &Simulation<V>) -> Option<Vec<Vec<[f32; 2]>>> {
    let seep = s.seepage().filter(|_| V::DIM == 2)?;
    let p = &s.particles;
    if seep.porosity.len() != p.len() {
        return None;
    }
    let water: Vec<([f32; 2], bool)> = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Fluid)
        .map(|i| ([p.pos[i].get(0) as f32, p.pos[i].get(1) as f32], seep.porosity[i] < 1.0 - 1e-9))
        .collect();
    Some(saturated_top(&water, s.settings.dx as f32))
}

/// The top of the saturated region from water particles (position, inside porous soil): per
/// column 2 dx wide, the highest water particle inside soil, raised through the water standing
/// on it (particles of the column at most 2 dx apart, as a reservoir's new layers are: the river
/// over a submerged foundation),
/// + dx/2; a column without water in soil breaks the line.
pub fn saturated_top(water: &[([f32; 2], bool)], dx: f32) -> Vec<Vec<[f32; 2]>> {
    let width = 2.0 * dx;
    let Some(x0) = water.iter().filter(|w| w.1).map(|w| w.0[0]).reduce(f32::min) else { return Vec::new() };
    let mut columns: Vec<Vec<(f32, bool)>> = Vec::new();
    for &([x, y], porous) in water {
        if x < x0 {
            continue;
        }
        let k = ((x - x0) / width) as usize;
        if columns.len() <= k {
            columns.resize(k + 1, Vec::new());
        }
        columns[k].push((y, porous));
    }
    let mut runs = vec![Vec::new()];
    for (k, col) in columns.iter_mut().enumerate() {
        col.sort_by(|a, b| a.0.total_cmp(&b.0));
        let Some(start) = col.iter().rposition(|w| w.1) else {
            if runs.last().is_some_and(|r| !r.is_empty()) {
                runs.push(Vec::new());
            }
            continue;
        };
        let mut top = col[start].0;
        for &(y, _) in &col[start + 1..] {
            if y - top > 2.0 * dx {
                break;
            }
            top = y;
        }
        runs.last_mut().expect("one run at least").push([x0 + (k as f32 + 0.5) * width, top + 0.5 * dx]);
    }
    runs.retain(|r| r.len() >= 2);
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_saturated_top_rises_through_standing_water_and_stops_at_a_gap() {
        let dx = 0.1;
        // one particle at x = 0 puts the columns' edges between the particles
        let mut water = vec![([0.0, 0.05], true)];
        // soil saturated to y = 1 for x < 1 and to 0.5 beyond; free water on the left to 2,
        // and a drop 0.5 above the right part (not standing on it)
        for i in 0..20 {
            let x = 0.05 + 0.1 * i as f32;
            let wet = if x < 1.0 { 1.0 } else { 0.5 };
            for j in 0..30 {
                let y = 0.05 + 0.1 * j as f32;
                if y < wet {
                    water.push(([x, y], true));
                } else if x < 0.5 && y < 2.0 {
                    water.push(([x, y], false));
                }
            }
            if x > 1.0 {
                water.push(([x, 1.05], false));
            }
        }
        let runs = saturated_top(&water, dx);
        assert_eq!(runs.len(), 1, "{runs:?}");
        let at = |x: f32| runs[0].iter().find(|p| (p[0] - x).abs() < 0.1).unwrap()[1];
        assert!((at(0.3) - 2.0).abs() < 1e-5, "the water standing on the soil: {}", at(0.3));
        assert!((at(0.7) - 1.0).abs() < 1e-5, "the saturated soil: {}", at(0.7));
        assert!((at(1.5) - 0.5).abs() < 1e-5, "the drop above the gap is not counted: {}", at(1.5));
        // a column without water in soil breaks the line
        water.retain(|w| !(w.0[0] > 0.8 && w.0[0] < 1.2));
        assert_eq!(saturated_top(&water, dx).len(), 2);
    }

    #[test]
    fn rates_are_the_change_of_the_cumulative_mass_over_the_window() {
        let s = |t: f64, m: f64, d: f64| FlowSample {
            time: t,
            net_inflow: vec![m],
            drained: vec![d],
            ..Default::default()
        };
        // 10 kg/s in until t = 1, then 4 kg/s out; the drain 2 kg/s throughout
        let samples: Vec<FlowSample> = (0..=20)
            .map(|k| {
                let t = 0.1 * k as f64;
                s(t, if t <= 1.0 { 10.0 * t } else { 10.0 - 4.0 * (t - 1.0) }, 2.0 * t)
            })
            .collect();
        let r = rates(&samples, 0.3);
        assert_eq!(r.len(), 20);
        assert!((r[0].1[0] - 10.0).abs() < 1e-9 && (r[0].1[1] - 2.0).abs() < 1e-9, "{:?}", r[0]);
        let last = r.last().unwrap();
        assert!((last.0 - 2.0).abs() < 1e-12 && (last.1[0] + 4.0).abs() < 1e-9, "{last:?}");
        assert!(r.iter().all(|(_, v)| (v[1] - 2.0).abs() < 1e-9));
    }
}
