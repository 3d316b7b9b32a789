//! Analytic and experimental references (../shared/data/validation.md).

use std::f64::consts::PI;

/// Start-up Poiseuille flow (Morris et al. 1997): plates at y = 0 and y = l, body force f,
/// kinematic viscosity nu, fluid at rest at t = 0.
pub fn poiseuille(y: f64, t: f64, f: f64, l: f64, nu: f64) -> f64 {
    let mut v = f / (2.0 * nu) * y * (l - y);
    for n in 0..200 {
        let k = (2 * n + 1) as f64;
        v -= 4.0 * f * l * l / (nu * PI.powi(3) * k.powi(3))
            * (k * PI * y / l).sin()
            * (-k * k * PI * PI * nu * t / (l * l)).exp();
    }
    v
}

/// Start-up Couette flow (Morris et al. 1997): bottom plate at rest, top plate at y = l moving
/// at v0 from t = 0.
pub fn couette(y: f64, t: f64, v0: f64, l: f64, nu: f64) -> f64 {
    let mut v = v0 * y / l;
    for n in 1..400 {
        let k = n as f64;
        let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
        v += 2.0 * v0 / (k * PI) * sign * (k * PI * y / l).sin() * (-nu * k * k * PI * PI * t / (l * l)).exp();
    }
    v
}

/// Integrates dp/dz = f(p) from p0 over `length` in `n` RK4 steps.
fn rk4(p0: f64, length: f64, n: usize, f: &dyn Fn(f64) -> f64) -> f64 {
    let dz = length / n as f64;
    let mut p = p0;
    for _ in 0..n {
        let k1 = f(p);
        let k2 = f(p + 0.5 * dz * k1);
        let k3 = f(p + 0.5 * dz * k2);
        let k4 = f(p + dz * k3);
        p += dz / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    p
}

/// Hydrostatic pressure of a weakly compressible liquid column that holds the mass ρ0 H per
/// unit area: dp/dy = -ρ(p) g from p(0) = ρ0 g H, integrated with RK4. (The incompressible
/// limit is ρ0 g (H - y); the two differ by up to (g H/c0²)/2 relative.)
pub fn hydrostatic_pressure(y: f64, g: f64, h: f64, rho_of_p: &dyn Fn(f64) -> f64) -> f64 {
    rk4(rho_of_p(0.0) * g * h, y, 2000, &|p| -rho_of_p(p) * g)
}

/// Pressure at `depth` below the free surface of a weakly compressible liquid at rest:
/// dp/dz = ρ(p) g from p = 0, integrated with RK4.
pub fn pressure_at_depth(depth: f64, g: f64, rho_of_p: &dyn Fn(f64) -> f64) -> f64 {
    rk4(0.0, depth, 400, &|p| rho_of_p(p) * g)
}

/// Martin & Moyce (1952), Table 2, n² = 2 (column height 2a): surge front Z = z/a against
/// T = t sqrt(2g/a), on their clock, which reads T = 1.19 at Z = 1.44 in every run (the
/// instant of release was not recorded).
pub const MARTIN_MOYCE: [(f64, f64); 15] = [
    (0.41, 1.11),
    (0.84, 1.22),
    (1.19, 1.44),
    (1.43, 1.67),
    (1.63, 1.89),
    (1.83, 2.11),
    (1.98, 2.33),
    (2.20, 2.56),
    (2.32, 2.78),
    (2.51, 3.00),
    (2.65, 3.22),
    (2.83, 3.44),
    (2.98, 3.67),
    (3.11, 3.89),
    (3.33, 4.11),
];

/// Martin & Moyce's anchor: every run's clock reads T = 1.19 when the front is at Z = 1.44.
pub const MARTIN_MOYCE_ANCHOR: (f64, f64) = (1.19, 1.44);

/// Martin & Moyce (1952), Table 6, n² = 2: residual column height at the wall H = h/(2a)
/// against tau = t sqrt(g/a) (T = √2 tau); compared on the measured clock (t = 0 at release).
pub const MARTIN_MOYCE_HEIGHT: [(f64, f64); 17] = [
    (0.56, 0.94),
    (0.77, 0.89),
    (0.93, 0.83),
    (1.08, 0.78),
    (1.28, 0.72),
    (1.46, 0.67),
    (1.66, 0.61),
    (1.84, 0.56),
    (2.00, 0.50),
    (2.21, 0.44),
    (2.45, 0.39),
    (2.70, 0.33),
    (3.06, 0.28),
    (3.44, 0.22),
    (4.20, 0.17),
    (5.25, 0.11),
    (7.40, 0.06),
];

/// Bui et al. (2008), aluminium bars, 0.2 m x 0.1 m column: the experiment's final deposit,
/// height h (m) above the floor at distance x (m) from the back wall (read off the published
/// figure, ±3 mm).
pub const BUI_DEPOSIT: [(f64, f64); 10] = [
    (0.0, 0.100),
    (0.04, 0.098),
    (0.10, 0.078),
    (0.16, 0.063),
    (0.20, 0.049),
    (0.26, 0.031),
    (0.30, 0.022),
    (0.34, 0.014),
    (0.40, 0.004),
    (0.44, 0.001),
];

/// Koshizuka & Oka (1996): Z/L against t sqrt(2g/L).
pub const KOSHIZUKA_OKA: [(f64, f64); 9] = [
    (0.0, 1.000),
    (0.381, 1.111),
    (0.769, 1.252),
    (1.153, 1.505),
    (1.537, 1.892),
    (1.935, 2.241),
    (2.323, 2.615),
    (2.719, 3.003),
    (3.096, 3.624),
];

/// Linear interpolation in a table sorted by x.
pub fn interpolate(table: &[(f64, f64)], x: f64) -> Option<f64> {
    table.windows(2).find(|w| x >= w[0].0 && x <= w[1].0).map(|w| {
        let s = (x - w[0].0) / (w[1].0 - w[0].0);
        w[0].1 + s * (w[1].1 - w[0].1)
    })
}

/// Bearing capacity factor N_c of a strip footing on weightless soil (Prandtl 1920,
/// Reissner 1924): N_c = 2 + π for φ = 0, else (N_q - 1) cot φ with
/// N_q = e^(π tan φ) tan²(45° + φ/2). φ in degrees.
pub fn bearing_capacity_nc(phi_deg: f64) -> f64 {
    if phi_deg == 0.0 {
        return 2.0 + std::f64::consts::PI;
    }
    (bearing_capacity_nq(phi_deg) - 1.0) / phi_deg.to_radians().tan()
}

/// N_q = e^(π tan φ) tan²(45° + φ/2) (Prandtl, Reissner); φ in degrees.
pub fn bearing_capacity_nq(phi_deg: f64) -> f64 {
    let phi = phi_deg.to_radians();
    (PI * phi.tan()).exp() * (std::f64::consts::FRAC_PI_4 + 0.5 * phi).tan().powi(2)
}

/// Exact N_γ of a rough rigid strip on Mohr-Coulomb soil with associated flow (Martin 2005,
/// method of characteristics), at 0° and every 5° from 20° to 40°.
const MARTIN_N_GAMMA: [(f64, f64); 5] = [(20.0, 2.84), (25.0, 6.49), (30.0, 14.75), (35.0, 34.48), (40.0, 85.6)];

/// N_γ of a rough strip (Martin 2005): the tabulated values, interpolated in log N_γ between
/// them and extrapolated beyond along the nearest pair; exactly 0 at φ = 0. φ in degrees.
pub fn bearing_capacity_n_gamma(phi_deg: f64) -> f64 {
    if phi_deg <= 0.0 {
        return 0.0;
    }
    let t = &MARTIN_N_GAMMA;
    let k = t.windows(2).position(|w| phi_deg <= w[1].0).unwrap_or(t.len() - 2);
    let ((a, na), (b, nb)) = (t[k], t[k + 1]);
    let ln = na.ln() + (phi_deg - a) / (b - a) * (nb.ln() - na.ln());
    // below 20° the log line toward 0 at φ = 0 is steep; blend it to 0 linearly under 5°
    let n = ln.exp();
    if phi_deg < 5.0 { n * phi_deg / 5.0 } else { n }
}

/// Ultimate bearing pressure of a rough rigid strip footing of width `b` on the surface of a
/// uniform c-φ soil of unit weight `gamma` with associated flow, under a surcharge `q`
/// (Terzaghi's superposition, conservative by a few per cent): q_u = c N_c + q N_q +
/// ½ γ B N_γ, with Prandtl-Reissner's N_c and N_q and Martin's exact N_γ. Pa, with c and q in
/// Pa and γ in N/m³; φ in degrees.
pub fn strip_bearing_capacity_with_surcharge(c: f64, phi_deg: f64, gamma: f64, b: f64, q: f64) -> f64 {
    c * bearing_capacity_nc(phi_deg)
        + q * bearing_capacity_nq(phi_deg)
        + 0.5 * gamma * b * bearing_capacity_n_gamma(phi_deg)
}

/// [`strip_bearing_capacity_with_surcharge`] on the surface (q = 0).
pub fn strip_bearing_capacity(c: f64, phi_deg: f64, gamma: f64, b: f64) -> f64 {
    strip_bearing_capacity_with_surcharge(c, phi_deg, gamma, b, 0.0)
}

/// Davis's (1968) reduced strength for non-associated flow (dilatancy ψ < φ): the c*, φ* of
/// an associated soil that fails at about the same load, tan φ* = sin φ cos ψ / (1 - sin φ
/// sin ψ) and c* = c cos φ cos ψ / (1 - sin φ sin ψ). Angles in degrees; (c*, φ*).
pub fn davis_reduced_strength(c: f64, phi_deg: f64, psi_deg: f64) -> (f64, f64) {
    let (phi, psi) = (phi_deg.to_radians(), psi_deg.min(phi_deg).to_radians());
    let d = 1.0 - phi.sin() * psi.sin();
    (c * phi.cos() * psi.cos() / d, (phi.sin() * psi.cos() / d).atan().to_degrees())
}

/// The punching load of a strip footing through a stronger top layer of thickness `h` into
/// a weaker lower one (Meyerhof & Hanna 1978) without its punching-shear term (K_s tan φ1 ≥ 0,
/// read off a chart) and with no adhesion: q_b - γ1 H, where q_b is the lower layer's
/// capacity under the top layer's weight. A lower bound: when it exceeds the top layer's own
/// q_u, the top layer governs. `(c, φ, γ)` of each layer; Pa.
pub fn punching_lower_bound(top: (f64, f64, f64), lower: (f64, f64, f64), h: f64, b: f64) -> f64 {
    let q = top.2 * h;
    strip_bearing_capacity_with_surcharge(lower.0, lower.1, lower.2, b, q) - q
}

/// The complementary error function erfc(x) (Chebyshev fit, Press et al., Numerical Recipes
/// 6.2 `erfcc`; fractional error below 1.2e-7 everywhere).
pub fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.26551223
        + t * (1.00002368
            + t * (0.37409196
                + t * (0.09678418
                    + t * (-0.18628806
                        + t * (0.27886807
                            + t * (-1.13520398 + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277))))))));
    let r = t * poly.exp();
    if x >= 0.0 { r } else { 2.0 - r }
}

/// Edelman's solution of the linearised Boussinesq equation for a sudden rise `dh` of the
/// water at the face x = 0 of an unconfined layer (diffusivity D = K h/S_y): the water
/// table's rise dh erfc(x/(2√(D t))), with the image of a no-flow end at x = `length`
/// (dh erfc((2 length - x)/(2√(D t)))); zero for t ≤ 0.
pub fn edelman_rise(x: f64, t: f64, dh: f64, diffusivity: f64, length: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    let s = 2.0 * (diffusivity * t).sqrt();
    dh * (erfc(x / s) + erfc((2.0 * length - x) / s))
}

/// The rise of the water table for a face level that follows `schedule` ((time, level)
/// pairs, linear between): Duhamel's superposition of [`edelman_rise`] over the level's
/// increments (midpoint rule, 400 per segment; exact for the linear equation).
pub fn edelman_schedule(x: f64, t: f64, schedule: &[(f64, f64)], diffusivity: f64, length: f64) -> f64 {
    let n = 400;
    schedule
        .windows(2)
        .map(|w| {
            let ((t0, y0), (t1, y1)) = (w[0], w[1]);
            let d = (t1 - t0) / n as f64;
            (0..n)
                .map(|k| edelman_rise(x, t - (t0 + (k as f64 + 0.5) * d), (y1 - y0) / n as f64, diffusivity, length))
                .sum::<f64>()
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strip_bearing_capacity_uses_the_exact_n_gamma() {
        // Tresca: (2 + π) c whatever γ
        assert!((strip_bearing_capacity(10e3, 0.0, 18e3, 2.0) - (2.0 + PI) * 10e3).abs() < 1e-6);
        // φ = 30°: N_c = 30.14, N_γ = 14.75 (Martin 2005)
        let q = strip_bearing_capacity(1.0, 30.0, 0.0, 1.0);
        assert!((q - 30.14).abs() < 0.01, "{q}");
        for (phi, n) in MARTIN_N_GAMMA {
            assert!((bearing_capacity_n_gamma(phi) - n).abs() < 1e-9, "{phi}");
            assert!((strip_bearing_capacity(0.0, phi, 2.0, 1.0) - n).abs() < 1e-9, "{phi}");
        }
        // between the tabulated angles: geometric mean at the midpoint, monotone, 0 at φ = 0
        assert!((bearing_capacity_n_gamma(32.5) - (14.75f64 * 34.48).sqrt()).abs() < 1e-9);
        assert_eq!(bearing_capacity_n_gamma(0.0), 0.0);
        let mut last = 0.0;
        for k in 1..=90 {
            let n = bearing_capacity_n_gamma(0.5 * k as f64);
            assert!(n > last, "N_γ rises with φ at {}°", 0.5 * k as f64);
            last = n;
        }
        // plate_load's upper layer: 2 kPa, 30°, 18 kN/m³, B = 2 m: 60.3 + 265.5 = 325.8 kPa
        let q = strip_bearing_capacity(2e3, 30.0, 1834.9 * 9.81, 2.0);
        assert!((q - 325.8e3).abs() < 0.2e3, "{q}");
        // a surcharge adds q N_q (N_q(30°) = 18.40)
        let extra = strip_bearing_capacity_with_surcharge(0.0, 30.0, 0.0, 1.0, 1.0);
        assert!((extra - 18.40).abs() < 0.01, "{extra}");
    }

    #[test]
    fn davis_reduces_a_non_associated_soil_and_keeps_an_associated_one() {
        let (c, phi) = davis_reduced_strength(2e3, 30.0, 0.0);
        assert!((phi - 26.565).abs() < 1e-3 && (c - 2e3 * 30f64.to_radians().cos()).abs() < 1e-6, "{c} {phi}");
        let (c, phi) = davis_reduced_strength(2e3, 30.0, 30.0);
        assert!((phi - 30.0).abs() < 1e-9 && (c - 2e3).abs() < 1e-6, "{c} {phi}");
    }

    #[test]
    fn punching_through_plate_load_s_upper_layer_needs_more_than_its_own_capacity() {
        // 1.6 m of c = 2 kPa, 30°, 18 kN/m³ over c = 10 kPa, 20°, 20 kN/m³, B = 2 m
        let (top, lower) = ((2e3, 30.0, 18e3), (10e3, 20.0, 20e3));
        let p = punching_lower_bound(top, lower, 1.6, 2.0);
        // q_b = 148.3 + 28.8 · 6.40 + 56.8 = 389.4 kPa, less γ1 H = 28.8 kPa
        assert!((p - 360.6e3).abs() < 0.5e3, "{p}");
        assert!(p > strip_bearing_capacity(top.0, top.1, top.2, 2.0));
    }

    #[test]
    fn poiseuille_matches_the_published_centre_line_fractions() {
        let (f, l, nu) = (2e-4, 1e-3, 1e-6);
        let vmax = f * l * l / (8.0 * nu);
        for (t, frac) in [(0.0225, 0.179), (0.045, 0.339), (0.1125, 0.660), (0.225, 0.888)] {
            let v = poiseuille(l / 2.0, t, f, l, nu) / vmax;
            assert!((v - frac).abs() < 0.002, "t = {t}: {v} vs {frac}");
        }
        assert!(poiseuille(l / 2.0, 0.0, f, l, nu).abs() < 1e-3 * vmax);
    }

    #[test]
    fn couette_matches_the_published_mid_plane_fractions() {
        let (v0, l, nu) = (2.5e-5, 1e-3, 1e-6);
        for (t, frac) in [(0.0225, 0.018), (0.045, 0.096), (0.1125, 0.290)] {
            let v = couette(l / 2.0, t, v0, l, nu) / v0;
            assert!((v - frac).abs() < 0.002, "t = {t}: {v} vs {frac}");
        }
    }

    #[test]
    fn incompressible_hydrostatics_is_linear() {
        let p = hydrostatic_pressure(0.3, 9.81, 0.9, &|_| 1000.0);
        assert!((p - 1000.0 * 9.81 * 0.6).abs() < 1e-9);
    }

    #[test]
    fn bearing_capacity_factors_against_tables() {
        // Prandtl 5.142; Terzaghi/Vesic tables: N_c(20°) = 14.83, N_c(30°) = 30.14
        assert!((bearing_capacity_nc(0.0) - 5.1416).abs() < 1e-4);
        assert!((bearing_capacity_nc(20.0) - 14.83).abs() < 0.01);
        assert!((bearing_capacity_nc(30.0) - 30.14).abs() < 0.01);
        // continuous at φ → 0
        assert!((bearing_capacity_nc(1e-6) - 5.1416).abs() < 1e-3);
    }
}
