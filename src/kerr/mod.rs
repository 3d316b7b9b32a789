//! The Kerr foundation model beside the particles: an analytic model of the soil under a rigid
//! strip (plane strain, per metre of strip), to set against the SPH plate runs.
//!
//! Kerr (1964, J. Appl. Mech. 31:491): upper springs `c` (N/m³) on a shear layer `G` (N/m) on
//! lower springs `k` (N/m³). Under a surface pressure p the surface deflection w obeys
//! (Jones & Xenophontos 1976, Acta Mech. 25:45, eq. 1)
//! (1 + k/c) p - (G/c) ∇²p = k w - G ∇²w.
//! c = 3k is Reissner's model, c → ∞ Pasternak's, G → 0 two springs in series.
//!
//! Only the plane-strain strip is modelled (2D cases): a square plate in 3D has no closed form
//! here. Soil inertia is neglected and the springs take no tension, so an impact is a lumped
//! mass on one spring K = P/w0 that leaves the surface when w returns to 0.
//! See `../shared/data/kerr.md` and docs/case-format.md (`[kerr]`).

pub mod fit;

use crate::case::presets::Preset;
use crate::case::scene::{PlateModeSpec, Scene};
use serde::Serialize;

/// Standard gravity (m/s²), used by `tanah kerr`.
pub const STANDARD_GRAVITY: f64 = 9.81;

/// The three Kerr parameters, SI.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct KerrParams {
    /// Upper spring layer c (N/m³).
    pub c: f64,
    /// Lower spring layer k (N/m³).
    pub k: f64,
    /// Shear layer G (N/m).
    #[serde(rename = "G")]
    pub g: f64,
}

impl KerrParams {
    /// Checks c > 0, k > 0, G >= 0, all finite; the error names the parameter and the range.
    pub fn check(&self) -> Result<(), String> {
        for (name, v, unit) in [("c", self.c, "N/m³"), ("k", self.k, "N/m³")] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} is {v}; must be a finite spring modulus > 0 ({unit})"));
            }
        }
        if !(self.g.is_finite() && self.g >= 0.0) {
            return Err(format!("G is {}; must be a finite shear-layer stiffness >= 0 (N/m)", self.g));
        }
        Ok(())
    }

    /// The Kerr parameters of a preset: its table row's k1, k2 and G read as
    /// [`Preset::kerr_values`] says.
    pub fn from_preset(p: &Preset) -> Self {
        let (c, k, g) = p.kerr_values();
        KerrParams { c, k, g }
    }

    /// The parameters of a checked scene's `[kerr]` (the loader resolves them once) and the
    /// preset they come from; None without `[kerr]` or for a scene the loader has not checked.
    pub fn of_scene(scene: &Scene) -> Option<(KerrParams, Option<String>)> {
        let r = scene.kerr.as_ref()?.resolved.as_ref()?;
        Some((KerrParams { c: r.c, k: r.k, g: r.g }, r.preset.clone()))
    }

    /// The rigid strip's stiffness P/w0 (N/m per metre of settlement, per metre of strip) for
    /// a strip of width `b_width` = B = 2b. With λ = √(k/G), μ = √((c + k)/G) (kerr.md):
    ///
    /// P/w0 = B ck/(c + k) + [2c²/((c + k) μ)] tanh(μb) / [1 + (μ/λ) tanh(μb)].
    ///
    /// From the shear-layer deflection c w0/(c + k) + D cosh(μx) under the strip and
    /// A exp(-λ(|x| - b)) outside, continuous in value and slope at |x| = b. G = 0 gives
    /// springs in series B ck/(c + k); c → ∞ gives Pasternak's k B + 2√(kG).
    pub fn strip_stiffness(&self, b_width: f64) -> f64 {
        let (c, k, g) = (self.c, self.k, self.g);
        let series = b_width * c * k / (c + k);
        if g <= 0.0 {
            return series;
        }
        let lambda = (k / g).sqrt();
        let mu = ((c + k) / g).sqrt();
        let t = (mu * 0.5 * b_width).tanh();
        series + 2.0 * c * c / ((c + k) * mu) * t / (1.0 + (mu / lambda) * t)
    }
}

/// A rigid mass dropped on a linear, tensionless spring K (per metre of strip):
/// m w'' = m g - K w while w > 0, from w(0) = 0, w'(0) = v0 (w downward).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Impact {
    /// Stiffness K = P/w0 (N/m²: N/m per metre of settlement).
    pub stiffness: f64,
    /// Mass per metre of strip (kg/m).
    pub mass: f64,
    /// Downward speed at first contact (m/s).
    pub speed: f64,
    /// Gravity (m/s², downward > 0), plus a dead load's q B/m.
    pub gravity: f64,
}

impl Impact {
    /// Angular frequency ω = √(K/m) (rad/s).
    pub fn omega(&self) -> f64 {
        (self.stiffness / self.mass).sqrt()
    }

    /// Static settlement under the mass's weight, m g/K (m).
    pub fn static_settlement(&self) -> f64 {
        self.mass * self.gravity / self.stiffness
    }

    /// Largest settlement, w_max = m g/K + √((m g/K)² + m v0²/K) (m).
    pub fn w_max(&self) -> f64 {
        let ws = self.static_settlement();
        ws + (ws * ws + self.mass * self.speed * self.speed / self.stiffness).sqrt()
    }

    /// Largest force, F_max = K w_max (N/m).
    pub fn f_max(&self) -> f64 {
        self.stiffness * self.w_max()
    }

    /// Duration of the first contact (s): w = w_s + R sin(ωt - α) with tan α = w_s ω/v0
    /// returns to 0 at t = (π + 2α)/ω (π/ω without gravity, kerr.md's π√(m/K)).
    pub fn contact_time(&self) -> f64 {
        let w = self.omega();
        let alpha = (self.static_settlement() * w).atan2(self.speed.max(0.0));
        (std::f64::consts::PI + 2.0 * alpha) / w
    }

    /// Settlement at time `t` after first contact (m): w_s (1 - cos ωt) + (v0/ω) sin ωt during
    /// contact; after it the mass flies off at the speed it hit with (the spring is
    /// conservative) and lands again after 2 v0/g, and so on (negative w: above the surface).
    pub fn settlement(&self, t: f64) -> f64 {
        if t <= 0.0 {
            return 0.0;
        }
        let (w, ws, v0) = (self.omega(), self.static_settlement(), self.speed);
        let tc = self.contact_time();
        // one bounce lasts the contact plus the flight 2 v0/g; without gravity it never lands
        let tau = if self.gravity > 0.0 { t % (tc + 2.0 * v0.max(0.0) / self.gravity) } else { t };
        if tau <= tc {
            ws * (1.0 - (w * tau).cos()) + v0 / w * (w * tau).sin()
        } else {
            let s = tau - tc;
            -v0 * s + 0.5 * self.gravity * s * s
        }
    }

    /// The time history integrated numerically (classical RK4 on m w'' = m g - K max(w, 0),
    /// step `dt`) up to `t_end`: (t, w) pairs; a check on the closed forms.
    pub fn integrate(&self, dt: f64, t_end: f64) -> Vec<(f64, f64)> {
        let acc = |w: f64| self.gravity - self.stiffness / self.mass * w.max(0.0);
        let (mut t, mut w, mut v) = (0.0, 0.0, self.speed);
        let mut out = vec![(t, w)];
        while t < t_end {
            let (k1w, k1v) = (v, acc(w));
            let (k2w, k2v) = (v + 0.5 * dt * k1v, acc(w + 0.5 * dt * k1w));
            let (k3w, k3v) = (v + 0.5 * dt * k2v, acc(w + 0.5 * dt * k2w));
            let (k4w, k4v) = (v + dt * k3v, acc(w + dt * k3w));
            w += dt / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
            v += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            t += dt;
            out.push((t, w));
        }
        out
    }
}

/// The Kerr prediction for a case's plate, as plate.csv, summary.json and the app use it.
#[derive(Clone, Debug, PartialEq)]
pub struct Prediction {
    /// The parameters (from the case's `[kerr]`).
    pub params: KerrParams,
    /// The preset they come from, if any.
    pub preset: Option<String>,
    /// Strip width B (m): the plate's width.
    pub width: f64,
    /// Stiffness K = P/w0 of that strip (N/m²).
    pub stiffness: f64,
    /// Time at which the plate starts (s); the model's t = 0.
    pub start: f64,
    /// The impact, for an impact plate; None for a driven plate.
    pub impact: Option<Impact>,
}

impl Prediction {
    /// The CSV column of this prediction: `kerr_settlement` (impact) or `kerr_force` (driven).
    pub fn column(&self) -> &'static str {
        if self.impact.is_some() { "kerr_settlement" } else { "kerr_force" }
    }

    /// The column's value: the impact's settlement at time `time` (m), or the driven plate's
    /// force K w at the SPH plate's settlement (N/m).
    pub fn value(&self, time: f64, settlement: f64) -> f64 {
        match &self.impact {
            Some(i) => i.settlement(time - self.start),
            None => self.stiffness * settlement,
        }
    }
}

impl Prediction {
    /// The prediction for a validated scene's plate, if it has `[kerr]` (2D, with a plate):
    /// B is the plate's width, the impact's mass and speed the plate's, g the case's gravity.
    pub fn from_scene(scene: &Scene) -> Option<Prediction> {
        let (params, preset) = KerrParams::of_scene(scene)?;
        let plate = scene.plate.as_ref()?;
        if scene.dimension != 2 {
            return None;
        }
        let (lo, hi) = plate.shape.bounds();
        let width = hi[0] - lo[0];
        let stiffness = params.strip_stiffness(width);
        let impact = (plate.mode == PlateModeSpec::Impact).then(|| Impact {
            stiffness,
            mass: plate.mass.unwrap_or(0.0),
            speed: plate.initial_speed.unwrap_or(0.0),
            // a dead load q on the plate acts as more gravity: q B/m
            gravity: (-scene.solver.gravity.get(1).copied().unwrap_or(0.0)).max(0.0)
                + plate.load.unwrap_or(0.0) * width / plate.mass.unwrap_or(1.0).max(f64::MIN_POSITIVE),
        });
        Some(Prediction { params, preset, width, stiffness, start: plate.start, impact })
    }
}

/// The Kerr part of summary.json.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KerrSummary {
    /// Parameters used.
    #[serde(flatten)]
    pub params: KerrParams,
    /// Preset the parameters come from.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// Strip width B (m).
    pub width: f64,
    /// P/w0 (N/m per metre of settlement, per metre of strip).
    pub stiffness: f64,
    /// Impact: m g/K (m); driven: null.
    pub static_settlement: Option<f64>,
    /// Impact: the closed-form w_max; driven: the SPH plate's largest settlement (imposed).
    pub w_max: f64,
    /// K w_max (N/m).
    pub f_max: f64,
    /// Impact: first contact (s); driven: null.
    pub contact_time: Option<f64>,
}

impl KerrSummary {
    /// The summary of a prediction; `max_settlement` is the SPH plate's largest settlement
    /// (used for a driven plate).
    pub fn new(p: &Prediction, max_settlement: f64) -> Self {
        let w_max = p.impact.map_or(max_settlement, |i| i.w_max());
        KerrSummary {
            params: p.params,
            preset: p.preset.clone(),
            width: p.width,
            stiffness: p.stiffness,
            static_settlement: p.impact.map(|i| i.static_settlement()),
            w_max,
            f_max: p.stiffness * w_max,
            contact_time: p.impact.map(|i| i.contact_time()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    const P: KerrParams = KerrParams { c: 1.6e7, k: 1.6e8, g: 3.0e6 };

    #[test]
    fn g_to_zero_gives_two_springs_in_series() {
        for b in [0.1, 0.5, 2.0] {
            let series = b * P.c * P.k / (P.c + P.k);
            assert_eq!(KerrParams { g: 0.0, ..P }.strip_stiffness(b), series);
            let tiny = KerrParams { g: 1e-6, ..P }.strip_stiffness(b);
            assert!(rel(tiny, series) < 1e-6, "{tiny} vs {series}");
            assert!(P.strip_stiffness(b) > series, "the shear layer spreads the load: stiffer");
        }
    }

    #[test]
    fn c_to_infinity_gives_pasternak() {
        for b in [0.1, 0.5, 2.0] {
            let pasternak = P.k * b + 2.0 * (P.k * P.g).sqrt();
            let stiff = KerrParams { c: 1e16, ..P }.strip_stiffness(b);
            assert!(rel(stiff, pasternak) < 1e-3, "B = {b}: {stiff} vs {pasternak}");
            // and the approach is monotonic: a softer upper layer is softer
            assert!(KerrParams { c: 1e10, ..P }.strip_stiffness(b) < stiff);
        }
    }

    #[test]
    fn a_wide_strip_grows_like_springs_in_series_plus_two_edges() {
        // B → ∞: tanh → 1, so P/w0 - B ck/(c+k) tends to a constant (the two edges).
        let edge = |b: f64| P.strip_stiffness(b) - b * P.c * P.k / (P.c + P.k);
        assert!(rel(edge(50.0), edge(100.0)) < 1e-9);
        assert!(edge(0.01) < edge(1.0));
    }

    #[test]
    fn the_stiffness_is_the_same_in_any_units() {
        // metres → millimetres: N/m³ × 1e-9 = N/mm³, N/m × 1e-3 = N/mm, N/m² × 1e-6 = N/mm².
        let mm = KerrParams { c: P.c * 1e-9, k: P.k * 1e-9, g: P.g * 1e-3 };
        for b in [0.2, 1.0] {
            assert!(rel(mm.strip_stiffness(b * 1e3), P.strip_stiffness(b) * 1e-6) < 1e-12);
        }
        // the impact in (kg, mm, s), whose force unit is kg mm/s² = 1e-3 N: K in N/m² is
        // 1e3 mN / 1e6 mm² = 1e-3 mN/mm², the mass 2000 kg/m = 2 kg/mm, g = 9810 mm/s²
        let i = Impact { stiffness: P.strip_stiffness(0.5), mass: 2000.0, speed: 3.0, gravity: 9.81 };
        let j = Impact { stiffness: i.stiffness * 1e-3, mass: 2.0, speed: 3e3, gravity: 9810.0 };
        assert!(rel(j.w_max(), i.w_max() * 1e3) < 1e-12, "w_max in mm");
        assert!(rel(j.static_settlement(), i.static_settlement() * 1e3) < 1e-12);
        assert!(rel(j.contact_time(), i.contact_time()) < 1e-12, "seconds either way");
        // F_max per length: 1 N/m = 1e3 mN / 1e3 mm = 1 mN/mm
        assert!(rel(j.f_max(), i.f_max()) < 1e-12);
    }

    #[test]
    fn closed_form_impact_matches_the_integrated_history() {
        for (m, v0) in [(2000.0, 3.0), (500.0, 0.3), (100.0, 0.0)] {
            let i = Impact { stiffness: 7.5e6, mass: m, speed: v0, gravity: 9.81 };
            let dt = i.contact_time() / 20_000.0;
            let hist = i.integrate(dt, 3.0 * i.contact_time());
            let w_max = hist.iter().map(|p| p.1).fold(f64::MIN, f64::max);
            assert!(rel(w_max, i.w_max()) < 1e-6, "m {m} v0 {v0}: {w_max} vs {}", i.w_max());
            let f_max = hist.iter().map(|p| i.stiffness * p.1).fold(f64::MIN, f64::max);
            assert!(rel(f_max, i.f_max()) < 1e-6);
            // the closed-form history follows the integrated one, flight included
            let scale = i.w_max();
            for &(t, w) in hist.iter().step_by(97) {
                assert!((i.settlement(t) - w).abs() < 1e-5 * scale, "t {t}: {} vs {w}", i.settlement(t));
            }
            if v0 > 0.0 {
                // the first return to w = 0 (lift-off)
                let lift = hist.windows(2).find(|p| p[0].0 > 0.0 && p[0].1 > 0.0 && p[1].1 <= 0.0).unwrap()[1].0;
                assert!((lift - i.contact_time()).abs() < 2.0 * dt, "{lift} vs {}", i.contact_time());
            }
        }
        // without gravity the contact lasts π√(m/K)
        let i = Impact { stiffness: 1e6, mass: 100.0, speed: 1.0, gravity: 0.0 };
        assert!(rel(i.contact_time(), std::f64::consts::PI * (100.0f64 / 1e6).sqrt()) < 1e-12);
        assert!(rel(i.w_max(), 1.0 * (100.0f64 / 1e6).sqrt()) < 1e-12);
        // dropped from rest on the surface: twice the static settlement
        let i = Impact { speed: 0.0, gravity: 9.81, ..i };
        assert!(rel(i.w_max(), 2.0 * i.static_settlement()) < 1e-12);
    }

    #[test]
    fn preset_reading_is_k1_upper_k2_lower_in_kilo_units() {
        let all = crate::case::presets::presets().unwrap();
        for p in &all {
            let k = KerrParams::from_preset(p);
            k.check().unwrap();
            assert_eq!(k.c, 1e3 * p.raw.k1_n_per_m2);
            assert_eq!(k.k, 1e3 * p.raw.k2_n_per_m2);
            assert_eq!(k.g, 1e3 * p.raw.g_kn_per_m2);
            // E = 492 k1 (Pa): the upper springs are a layer of E 0.492 m thick
            assert!(rel(p.young_modulus, 0.492 * k.c) < 0.01, "{}: E {} c {}", p.name, p.young_modulus, k.c);
        }
    }

    #[test]
    fn bad_parameters_are_named() {
        assert!(KerrParams { c: -1.0, ..P }.check().unwrap_err().starts_with("c is -1"));
        assert!(KerrParams { k: f64::NAN, ..P }.check().unwrap_err().contains("k is NaN"));
        assert!(KerrParams { g: -2.0, ..P }.check().unwrap_err().contains(">= 0 (N/m)"));
    }
}
