//! `tanah kerr --fit CASE`: the Kerr parameters that best reproduce the SPH continuum.
//!
//! The case's dry solid materials are made linear elastic (same density, E and ν; no
//! strength, no gravity, a stress-free start), and a rough rigid plate is pressed a small
//! settlement w0 into the case's soil at several widths B, slowly and with viscous damping,
//! then held until the soil is at rest: P/w0 is the SPH stiffness of the strip of width B.
//! c, k and G are then fitted to those stiffnesses by least squares on the relative misfit of
//! [`KerrParams::strip_stiffness`] (Nelder–Mead on ln c, ln k, ln G).

use super::KerrParams;
use crate::case::scene::{Contact, DampingEntry, MaterialType, PlateModeSpec, PlateSpec, Scene, Shape};
use crate::case::{AnySimulation, build};
use serde::Serialize;

/// One plate width: the SPH stiffness and what the fitted and table parameters give.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FitPoint {
    /// Plate width B (m).
    pub width: f64,
    /// SPH P/w0 (N/m²).
    pub sph: f64,
    /// Fitted Kerr P/w0 (N/m²), once fitted.
    pub fitted: f64,
    /// The table's Kerr P/w0 (N/m²), if the case names Kerr parameters.
    pub table: Option<f64>,
}

/// The result of a fit.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FitResult {
    /// Case name.
    pub case: String,
    /// Settlement imposed at every width (m).
    pub settlement: f64,
    /// The stiffness at each width.
    pub points: Vec<FitPoint>,
    /// Fitted parameters.
    pub fitted: KerrParams,
    /// RMS of (fitted P/w0) / (SPH P/w0) - 1 over the widths.
    pub residual: f64,
    /// The case's `[kerr]` parameters (or its soil's preset's), if any.
    pub table: Option<KerrParams>,
    /// RMS relative misfit of the table's parameters.
    pub table_residual: Option<f64>,
    /// Wall-clock time of the SPH runs and the fit (s).
    pub wall_seconds: f64,
}

/// The solid box of a case (union of its solid regions' bounds): (x0, x1, bottom, top).
fn solid_box(scene: &Scene) -> Result<(f64, f64, f64, f64), String> {
    let solid = |m: &String| scene.materials.get(m).is_some_and(|m| m.kind != MaterialType::Fluid);
    let mut b = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for r in scene.regions.iter().filter(|r| solid(&r.material)) {
        let (lo, hi) = r.shape.bounds();
        b = (b.0.min(lo[0]), b.1.max(hi[0]), b.2.min(lo[1]), b.3.max(hi[1]));
    }
    if b.0 > b.1 { Err(format!("case `{}` has no soil or elastic region to fit", scene.name)) } else { Ok(b) }
}

/// The elastic plate-loading scene of width `b_width` on the case's soil, and its end time.
pub fn loading_scene(scene: &Scene, b_width: f64, w0: f64) -> Result<(Scene, f64), String> {
    if scene.dimension != 2 {
        return Err(format!(
            "case `{}` is 3D; the Kerr strip model (and its fit) is plane strain, 2D only",
            scene.name
        ));
    }
    let mut s = scene.clone();
    let (x0, x1, bottom, top) = solid_box(&s)?;
    let fluid: Vec<String> =
        s.materials.iter().filter(|(_, m)| m.kind == MaterialType::Fluid).map(|(n, _)| n.clone()).collect();
    s.regions.retain(|r| !fluid.contains(&r.material));
    s.materials.retain(|n, _| !fluid.contains(n));
    let mut slowest = f64::MAX;
    for (name, m) in s.materials.iter_mut() {
        if m.porosity.is_some() {
            return Err(format!("material `{name}` is porous; the fit loads dry soil only"));
        }
        m.kind = MaterialType::Elastic;
        (m.cohesion, m.friction_angle, m.dilatancy_angle, m.flow_rule, m.preset) = (None, None, None, None, None);
        let g = match (m.young_modulus, m.poisson_ratio, m.shear_modulus) {
            (Some(e), Some(nu), _) => e / (2.0 * (1.0 + nu)),
            (_, _, Some(g)) => g,
            _ => return Err(format!("material `{name}` has no elastic moduli")),
        };
        slowest = slowest.min((g / m.density).sqrt());
    }
    for r in s.regions.iter_mut() {
        (r.geostatic, r.k0, r.velocity, r.velocity_profile) = (false, None, Vec::new(), None);
    }
    let dx = s.solver.dx;
    let (xc, plate_bottom, height) = match s.plate.as_ref().map(|p| p.shape.bounds()) {
        Some((lo, hi)) => (0.5 * (lo[0] + hi[0]), lo[1], hi[1] - lo[1]),
        None => (0.5 * (x0 + x1), top, 5.0 * dx),
    };
    let half = 0.5 * b_width;
    // shear-wave transits of the layer: the push and the hold each last ten
    let depth = top - bottom;
    let transit = depth / slowest;
    let (push, hold) = (10.0 * transit, 10.0 * transit);
    s.plate = Some(PlateSpec {
        shape: Shape::Box { min: vec![xc - half, plate_bottom], max: vec![xc + half, plate_bottom + height] },
        mode: PlateModeSpec::Velocity,
        contact: Contact::Rough,
        start: 0.0,
        speed: Some(w0 / push),
        schedule: None,
        max_settlement: Some(w0),
        mass: None,
        initial_speed: None,
        load: None,
        load_ramp: None,
        permeable: false,
        log_interval: None,
    });
    s.solver.gravity = vec![0.0, 0.0];
    s.solver.gravity_ramp = 0.0;
    s.solver.end_time = push + hold;
    // about critical damping of the layer's lowest mode: ξ ≈ 2 h/H
    let xi = (2.0 * s.solver.h_factor * dx / depth).clamp(0.02, 0.5);
    s.damping.soil = Some(DampingEntry { coefficient: xi, until: push + hold });
    s.damping.water = None;
    s.kerr = None;
    Ok((s, push + hold))
}

/// The SPH stiffness P/w0 (N/m²) of a strip of width `b_width` on the case's soil: the mean
/// reaction over the last fifth of the hold, divided by w0.
pub fn sph_stiffness(scene: &Scene, b_width: f64, w0: f64) -> Result<f64, String> {
    let (s, end) = loading_scene(scene, b_width, w0)?;
    let AnySimulation::D2(mut sim) = build(&s)? else { unreachable!("a 2D scene builds a 2D simulation") };
    let (mut sum, mut n) = (0.0, 0usize);
    while sim.time < end {
        sim.step().map_err(|d| format!("the elastic loading of width {b_width} m diverged: {d}"))?;
        if sim.time > 0.8 * end {
            let st = sim.plate_state().expect("the scene has a plate");
            sum += st.force;
            n += 1;
        }
    }
    let settled = sim.plate_state().map_or(0.0, |p| p.settlement);
    Ok(sum / n.max(1) as f64 / settled.max(1e-300))
}

/// The widths of a fit: 1/16, 1/8, 3/16, 1/4 and 3/8 of the soil's width, in whole particle
/// spacings (at least three).
pub fn widths(scene: &Scene) -> Result<Vec<f64>, String> {
    let (x0, x1, _, _) = solid_box(scene)?;
    let dx = scene.solver.dx;
    let mut w: Vec<f64> = [1.0 / 16.0, 1.0 / 8.0, 3.0 / 16.0, 0.25, 0.375]
        .iter()
        .map(|f| ((f * (x1 - x0) / dx).round().max(3.0)) * dx)
        .collect();
    w.dedup_by(|a, b| (*a - *b).abs() < 0.5 * dx);
    if w.len() < 3 {
        return Err(format!("the soil of `{}` is too narrow for three plate widths at dx = {dx} m", scene.name));
    }
    Ok(w)
}

/// RMS of model / data - 1.
pub fn relative_residual(p: &KerrParams, widths: &[f64], stiffness: &[f64]) -> f64 {
    let sq: f64 = widths.iter().zip(stiffness).map(|(b, k)| (p.strip_stiffness(*b) / k - 1.0).powi(2)).sum();
    (sq / widths.len() as f64).sqrt()
}

/// Least-squares Kerr parameters for stiffnesses P/w0 measured at `widths`: Nelder–Mead on
/// (ln c, ln k, ln G) from a grid of starts around a straight line through the data (and
/// `guess`, if any); the misfit has local minima, so the best of all is kept. Returns the parameters and their relative residual.
pub fn fit_params(widths: &[f64], stiffness: &[f64], guess: Option<KerrParams>) -> (KerrParams, f64) {
    let n = widths.len() as f64;
    let (mb, mk) = (widths.iter().sum::<f64>() / n, stiffness.iter().sum::<f64>() / n);
    let cov: f64 = widths.iter().zip(stiffness).map(|(b, k)| (b - mb) * (k - mk)).sum();
    let var: f64 = widths.iter().map(|b| (b - mb).powi(2)).sum();
    let slope = (cov / var).max(1e-6 * mk / mb);
    let intercept = (mk - slope * mb).max(1e-3 * mk);
    let from = |x: &[f64; 3]| KerrParams { c: x[0].exp(), k: x[1].exp(), g: x[2].exp() };
    let cost = |x: &[f64; 3]| relative_residual(&from(x), widths, stiffness).powi(2);
    let pasternak_g = intercept * intercept / (4.0 * slope);
    // a grid of starts: springs in series giving r times the slope, split a : a/(a - 1)
    // between c and k, and G around Pasternak's intercept²/(4 slope)
    let mut starts = Vec::new();
    for a in [1.1, 1.5, 3.0, 10.0, 100.0] {
        for r in [0.5, 1.0] {
            for gf in [0.01, 0.1, 1.0, 10.0] {
                let (c, k) = (a * r * slope, a / (a - 1.0) * r * slope);
                starts.push([c.ln(), k.ln(), (gf * pasternak_g).ln()]);
                starts.push([k.ln(), c.ln(), (gf * pasternak_g).ln()]);
            }
        }
    }
    if let Some(g) = guess {
        starts.push([g.c.ln(), g.k.ln(), g.g.max(1e-6).ln()]);
    }
    // restarts from the best point with smaller simplices get it out of the narrow valleys
    let best = starts
        .iter()
        .map(|x0| {
            [1.0, 0.3, 0.1, 0.03, 0.01].iter().fold((*x0, f64::MAX), |b, &step| nelder_mead(&cost, b.0, step, 3000))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("at least one start");
    (from(&best.0), best.1.sqrt())
}

/// Nelder–Mead simplex minimisation in 3D (reflection 1, expansion 2, contraction 1/2,
/// shrink 1/2), from `x0` with initial steps `step`, for at most `iters` iterations.
fn nelder_mead(f: &dyn Fn(&[f64; 3]) -> f64, x0: [f64; 3], step: f64, iters: usize) -> ([f64; 3], f64) {
    let mut s: Vec<([f64; 3], f64)> = (0..4)
        .map(|i| {
            let mut x = x0;
            if i > 0 {
                x[i - 1] += step;
            }
            (x, f(&x))
        })
        .collect();
    let lerp = |a: &[f64; 3], b: &[f64; 3], t: f64| {
        [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])]
    };
    for _ in 0..iters {
        s.sort_by(|a, b| a.1.total_cmp(&b.1));
        if (s[3].1 - s[0].1).abs() <= 1e-15 * (1e-300 + s[0].1.abs()) {
            break;
        }
        let mut c = [0.0; 3];
        for p in &s[..3] {
            for (ca, pa) in c.iter_mut().zip(&p.0) {
                *ca += pa / 3.0;
            }
        }
        let worst = s[3];
        let r = lerp(&c, &worst.0, -1.0);
        let fr = f(&r);
        if fr < s[0].1 {
            let e = lerp(&c, &worst.0, -2.0);
            let fe = f(&e);
            s[3] = if fe < fr { (e, fe) } else { (r, fr) };
        } else if fr < s[2].1 {
            s[3] = (r, fr);
        } else {
            let k = if fr < worst.1 { lerp(&c, &r, 0.5) } else { lerp(&c, &worst.0, 0.5) };
            let fk = f(&k);
            if fk < worst.1.min(fr) {
                s[3] = (k, fk);
            } else {
                let best = s[0].0;
                for p in s.iter_mut().skip(1) {
                    p.0 = lerp(&best, &p.0, 0.5);
                    p.1 = f(&p.0);
                }
            }
        }
    }
    s.sort_by(|a, b| a.1.total_cmp(&b.1));
    s[0]
}

/// Runs the SPH loadings of a case at [`widths`] and fits c, k, G; `progress` hears of each
/// width as it is done. `table` is the model to compare with (the case's `[kerr]`).
pub fn fit_case(
    scene: &Scene,
    table: Option<KerrParams>,
    mut progress: impl FnMut(f64, f64),
) -> Result<FitResult, String> {
    let start = std::time::Instant::now();
    let bs = widths(scene)?;
    let (_, _, bottom, top) = solid_box(scene)?;
    let w0 = 1e-3 * (top - bottom);
    let mut ks = Vec::new();
    for &b in &bs {
        let k = sph_stiffness(scene, b, w0)?;
        progress(b, k);
        ks.push(k);
    }
    let (fitted, residual) = fit_params(&bs, &ks, table);
    let points = bs
        .iter()
        .zip(&ks)
        .map(|(&b, &k)| FitPoint {
            width: b,
            sph: k,
            fitted: fitted.strip_stiffness(b),
            table: table.map(|t| t.strip_stiffness(b)),
        })
        .collect();
    Ok(FitResult {
        case: scene.name.clone(),
        settlement: w0,
        points,
        fitted,
        residual,
        table,
        table_residual: table.map(|t| relative_residual(&t, &bs, &ks)),
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fit_recovers_known_parameters_from_their_own_stiffnesses() {
        let truth = KerrParams { c: 2.2e8, k: 2.2e9, g: 4.6e7 };
        let bs = [0.25, 0.5, 0.75, 1.0, 1.5];
        let ks: Vec<f64> = bs.iter().map(|&b| truth.strip_stiffness(b)).collect();
        let (p, res) = fit_params(&bs, &ks, None);
        assert!(res < 1e-6, "residual {res}: {p:?}");
        for (b, k) in bs.iter().zip(&ks) {
            assert!((p.strip_stiffness(*b) / k - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn the_fit_is_exact_for_a_pasternak_line() {
        // k B + 2√(kG) is a straight line: the fit reproduces it (with a large c)
        let (k, g): (f64, f64) = (5e7, 1e7);
        let bs = [0.2, 0.4, 0.8, 1.2];
        let ks: Vec<f64> = bs.iter().map(|&b| k * b + 2.0 * (k * g).sqrt()).collect();
        let (_, res) = fit_params(&bs, &ks, None);
        assert!(res < 1e-4, "residual {res}");
    }

    #[test]
    fn widths_are_whole_spacings_and_three_or_more() {
        let scene = crate::case::load("impact", &[]).unwrap();
        let w = widths(&scene).unwrap();
        assert!(w.len() >= 3);
        for b in &w {
            let n = b / scene.solver.dx;
            assert!((n - n.round()).abs() < 1e-9 && n >= 3.0, "{b}");
        }
        let (s, end) = loading_scene(&scene, w[0], 1e-3).unwrap();
        assert!(end > 0.0 && s.solver.gravity == vec![0.0, 0.0]);
        assert!(s.materials.values().all(|m| m.kind == MaterialType::Elastic));
    }
}
