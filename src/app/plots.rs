//! Live plots (egui_plot) of the solver's history: the plate's curve (when the scene has a
//! plate), the reservoirs' levels and the discharges (when it has reservoirs or drains) and
//! the kinetic energy against time. An impact plate shows its settlement against
//! time, a driven plate its load against its settlement; a case with `[kerr]` draws the Kerr
//! model's curve for the same plate beside the SPH one.

use super::tanah_app::TanahApp;
use crate::case::scene::PlateModeSpec;
use crate::case::scene::{MaterialType, Scene, Shape};
use crate::kerr::Prediction;
use crate::validate::reference::{davis_reduced_strength, punching_lower_bound, strip_bearing_capacity};
use eframe::egui::{self, RichText};
use egui_plot::{AxisHints, GridMark, HLine, Legend, Line, LineStyle, Plot, PlotPoint, PlotPoints, Text, VLine};

/// A soil layer at a point: its material's name and strength.
#[derive(Clone, Debug)]
struct Layer {
    name: String,
    cohesion: f64,
    phi: f64,
    psi: f64,
    associated: bool,
    density: f64,
}

/// The soil layer at (x, y): the last region holding the point (later regions overwrite
/// earlier ones where they overlap), if it is soil with a cohesion.
fn soil_at(scene: &Scene, x: f64, y: f64) -> Option<Layer> {
    let inside = |shape: &Shape| match shape {
        Shape::Box { min, max } => min[0] <= x && x <= max[0] && min[1] <= y && y <= max[1],
        Shape::Polygon { points } => crate::case::scene::inside_polygon(points, x, y),
        Shape::Container { .. } => false,
    };
    let region = scene
        .regions
        .iter()
        .rev()
        .filter(|r| scene.materials.get(&r.material).is_some_and(|m| m.kind == MaterialType::Soil))
        .find(|r| inside(&r.shape))?;
    let m = scene.materials.get(&region.material)?;
    let phi = m.friction_angle.unwrap_or(0.0);
    let associated = m.flow_rule == Some(crate::solver::core::material::FlowRule::Associated);
    Some(Layer {
        name: region.material.clone(),
        cohesion: m.cohesion?,
        phi,
        psi: if associated { phi } else { m.dilatancy_angle.unwrap_or(0.0) },
        associated,
        density: m.density,
    })
}

/// One reference line of the load plot.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    /// Pressure (kPa).
    pub q: f64,
    /// Short label drawn at the line ("q_u upper 326").
    pub short: String,
    /// What it is, for the text above the plot.
    pub text: String,
    /// The line that governs (drawn solid; the others dashed).
    pub governs: bool,
}

/// The load plot's references and the plain note of what they assume and which governs.
#[derive(Clone, Debug, PartialEq)]
pub struct References {
    /// The lines, lowest first.
    pub lines: Vec<Reference>,
    /// What they assume and which governs.
    pub note: String,
}

/// The references of a rough strip of width `b` on the layer `top`, with `below` a different
/// soil (and the depth of its top under the plate) within two plate widths.
fn layer_references(top: &Layer, below: Option<&(Layer, f64)>, b: f64, g: f64) -> References {
    let q_top = strip_bearing_capacity(top.cohesion, top.phi, top.density * g, b) / 1e3;
    let mut lines = vec![Reference {
        q: q_top,
        short: format!("q_u {} {q_top:.0}", top.name),
        text: format!(
            "{q_top:.0} kPa: q_u of `{}` = c N_c + ½γB N_γ (c = {:.1} kPa, φ = {:.0}°, B = {b} m)",
            top.name,
            top.cohesion / 1e3,
            top.phi
        ),
        governs: true,
    }];
    let mut note =
        "Rough strip on level homogeneous soil, associated flow (ψ = φ), exact N_γ (Martin 2005). ".to_string();
    if let Some((lower, h)) = below {
        let weaker = strip_bearing_capacity(lower.cohesion, lower.phi, lower.density * g, b) / 1e3 < q_top;
        if weaker {
            let p = punching_lower_bound(
                (top.cohesion, top.phi, top.density * g),
                (lower.cohesion, lower.phi, lower.density * g),
                *h,
                b,
            ) / 1e3;
            let governs = p < q_top;
            lines[0].governs = !governs;
            lines.push(Reference {
                q: p,
                short: format!("punching {p:.0}"),
                text: format!("≥ {p:.0} kPa: punching into `{}` {h:.1} m below (Meyerhof & Hanna 1978)", lower.name),
                governs,
            });
            note += &if governs {
                format!(
                    "The weaker `{}` below governs: punching into it may need less than {q_top:.0} kPa. ",
                    lower.name
                )
            } else {
                format!("`{}` governs: punching into the weaker `{}` needs more. ", top.name, lower.name)
            };
        } else {
            note += &format!("The stronger `{}` {h:.1} m below raises the real capacity above the line. ", lower.name);
        }
    }
    if !top.associated && top.psi < top.phi {
        let (c, phi) = davis_reduced_strength(top.cohesion, top.phi, top.psi);
        let q = strip_bearing_capacity(c, phi, top.density * g, b) / 1e3;
        lines.push(Reference {
            q,
            short: format!("ψ = {:.0}°: {q:.0}", top.psi),
            text: format!("{q:.0} kPa: `{}` with its ψ = {:.0}° (Davis's reduced strength)", top.name, top.psi),
            governs: false,
        });
        note += "ψ < φ lowers the capacity by tens of per cent; Davis's estimate is on the low side.";
    }
    lines.sort_by(|a, b| a.q.total_cmp(&b.q));
    References { lines, note }
}

/// The load plot's upper y limit: the curve's top (10 kPa before it has grown) with room, and
/// the reference lines up to 2.5 times the curve's top; lines beyond are named above the plot,
/// not drawn (they would squash the curve). (y max, is each line drawn).
pub fn load_plot_range(curve_top: f64, lines: &[f64]) -> (f64, Vec<bool>) {
    let top = curve_top.max(10.0);
    let shown: Vec<bool> = lines.iter().map(|q| *q <= 2.5 * top).collect();
    let y = lines.iter().zip(&shown).filter(|(_, s)| **s).map(|(q, _)| *q).fold(top, f64::max);
    (1.08 * y, shown)
}

/// A tick label with as many decimals as the tick spacing needs (0.002, 0.004, ... rather
/// than 0.0, 0.0, ...), in plain notation.
pub fn tick_label(mark: GridMark, _range: &std::ops::RangeInclusive<f64>) -> String {
    let step = mark.step_size.abs().max(1e-12);
    let decimals = (-step.log10().floor()).clamp(0.0, 9.0) as usize;
    let v = if mark.value.abs() < 1e-3 * step { 0.0 } else { mark.value };
    format!("{v:.decimals$}")
}

/// The x axis of the side plots: labelled ticks 24 points apart or more (the grid steps by
/// tens: at 36, a 270-point plot of 0.8 s labelled "0" alone; a label that does not fit its
/// spacing is still skipped).
fn x_axis<'a>(label: &'a str) -> Vec<AxisHints<'a>> {
    vec![AxisHints::new_x().label(label).formatter(tick_label).label_spacing(24.0..=60.0)]
}

/// The first of `labels` (longest first) whose text fits along the y axis of a plot `h` points
/// high, its x axis's ticks and label included (the axis label is centred on the plot's frame
/// and would run over the text above a short one).
fn fitting_label(ui: &egui::Ui, h: f32, labels: &[String]) -> String {
    let font = egui::TextStyle::Body.resolve(ui.style());
    let width =
        |t: &str| ui.ctx().fonts_mut(|f| f.layout_no_wrap(t.to_string(), font.clone(), egui::Color32::WHITE).size().x);
    let frame = h - 3.0 * font.size - 8.0;
    let fits = |t: &&String| width(t) <= frame;
    labels.iter().find(fits).or(labels.last()).cloned().unwrap_or_default()
}

/// The plate plot's data: title, axis labels, the SPH curve and the Kerr curve (empty
/// without `[kerr]`).
#[derive(Clone, Debug, PartialEq)]
pub struct PlateCurves {
    /// Plot title.
    pub title: String,
    /// x-axis label.
    pub x_label: &'static str,
    /// y-axis label.
    pub y_label: &'static str,
    /// The SPH plate's curve.
    pub sph: Vec<[f64; 2]>,
    /// The Kerr model's curve for the same plate.
    pub kerr: Vec<[f64; 2]>,
}

impl PlateCurves {
    /// The y label and shorter forms of it for a short plot: "mean contact pressure (kPa)",
    /// "pressure (kPa)", "kPa".
    pub fn y_labels(&self) -> Vec<String> {
        let (words, unit) = self.y_label.rsplit_once(' ').unwrap_or((self.y_label, ""));
        let last = words.rsplit(' ').next().unwrap_or(words);
        vec![self.y_label.to_string(), format!("{last} {unit}"), unit.trim_matches(['(', ')']).to_string()]
    }
}

impl TanahApp {
    /// The plate curves of the history so far: settlement (mm) against time for an impact
    /// plate, mean contact pressure (kPa) against settlement (mm) for a driven one.
    pub fn plate_curves(&self) -> PlateCurves {
        let kerr = Prediction::from_scene(self.scene());
        let impact = self.scene().plate.as_ref().is_some_and(|p| p.mode == PlateModeSpec::Impact);
        let with = if kerr.is_some() { " (SPH and Kerr)" } else { "" };
        let start = self.scene().plate.as_ref().map_or(0.0, |p| p.start);
        let sph: Vec<[f64; 2]> = self.solver().with_history(|h| {
            // from the plate's start: the settling before it would draw a line at zero settlement
            let rows = h.plate.iter().filter(|s| s.time > 0.0 && s.time >= start);
            if impact {
                rows.map(|s| [s.time, 1e3 * s.settlement]).collect()
            } else {
                rows.map(|s| [1e3 * s.settlement, s.pressure / 1e3]).collect()
            }
        });
        let kerr_curve = match &kerr {
            Some(k) if impact => {
                // the model from the plate's start to the last SPH time, finely enough to show its cycles
                let t_end = sph.last().map_or(k.start, |p| p[0]);
                let n = 400;
                (0..=n)
                    .map(|i| k.start + (t_end - k.start).max(0.0) * i as f64 / n as f64)
                    .map(|t| [t, 1e3 * k.value(t, 0.0)])
                    .collect()
            }
            Some(k) => {
                let w = 1e-3 * sph.iter().map(|p| p[0]).fold(0.0, f64::max);
                vec![[0.0, 0.0], [1e3 * w, k.value(0.0, w) / k.width / 1e3]]
            }
            None => Vec::new(),
        };
        if impact {
            PlateCurves {
                title: format!("Plate: settlement against time{with}"),
                x_label: "t (s)",
                y_label: "settlement (mm)",
                sph,
                kerr: kerr_curve,
            }
        } else {
            PlateCurves {
                title: format!("Plate: load against settlement{with}"),
                x_label: "settlement (mm)",
                y_label: "mean contact pressure (kPa)",
                sph,
                kerr: kerr_curve,
            }
        }
    }

    /// The load plot's references for a driven strip plate on soil (2D), from the layers
    /// under the plate's middle; None for impact plates, 3D, no soil, or no level ground
    /// beside the plate (soil one plate width beyond each edge: not an embankment's crest,
    /// whose slopes fail first).
    pub fn bearing_references(&self) -> Option<References> {
        let scene = self.scene();
        let plate = scene.plate.as_ref()?;
        if scene.dimension != 2 || plate.mode == PlateModeSpec::Impact {
            return None;
        }
        let Shape::Box { min, max } = &plate.shape else { return None };
        let (x, base) = (0.5 * (min[0] + max[0]), min[1]);
        let b = max[0] - min[0];
        let g = scene.solver.gravity.iter().map(|v| v * v).sum::<f64>().sqrt();
        let y = base - 0.5 * scene.solver.dx;
        let top = soil_at(scene, x, y)?;
        if soil_at(scene, min[0] - b, y).is_none() || soil_at(scene, max[0] + b, y).is_none() {
            return None;
        }
        // the first other soil below, within two plate widths
        let step = 0.01 * b;
        let below = (1..=200)
            .map(|k| k as f64 * step)
            .find_map(|d| soil_at(scene, x, base - d).filter(|l| l.name != top.name).map(|l| (l, d - 0.5 * step)));
        Some(layer_references(&top, below.as_ref(), b, g))
    }

    /// The live changes applied so far: (time, settlement, label), for the plots' markers.
    pub fn change_markers(&self) -> Vec<(f64, Option<f64>, String)> {
        self.solver().with_history(|h| h.markers.iter().map(|m| (m.time, m.settlement, m.label.clone())).collect())
    }

    pub(super) fn plots(&mut self, ui: &mut egui::Ui) {
        let markers = self.change_markers();
        let has_plate = self.status.plate;
        let flows = self.solver.with_history(|h| !(h.open_names.0.is_empty() && h.open_names.1.is_empty()));
        let small = if flows { 3.0 } else { 1.0 };
        let total = ui.available_height() - 40.0 * small;
        // the energy plot (and the level and discharge plots) a third of the panel beside a
        // plate's plot, which takes the rest
        let h =
            if has_plate { (if flows { 0.21 } else { 0.3 } * total).max(110.0) } else { (total / small).max(110.0) };
        if has_plate {
            self.plate_plot(ui, small * (h + 40.0), &markers);
        }
        if flows {
            self.flow_plots(ui, h, &markers);
        }
        let ke: Vec<[f64; 2]> = self.solver.with_history(|h| h.kinetic_energy.clone());
        ui.label(RichText::new("Kinetic energy").strong());
        let unit = if self.scene().dimension == 2 { "J/m" } else { "J" };
        Plot::new("kinetic_energy")
            .height(h)
            .include_x(0.0)
            .include_y(0.0)
            .custom_x_axes(x_axis("t (s)"))
            .y_axis_formatter(tick_label)
            // before the first samples: 0 ... 0.1 s and 0 ... 1, not -0.5 ... 0.5
            .include_x(if ke.len() < 2 { 0.1 } else { 0.0 })
            .include_y(if ke.len() < 2 { 1.0 } else { 0.0 })
            .y_axis_label(fitting_label(ui, h, &[format!("kinetic energy ({unit})"), format!("energy ({unit})")]))
            .show(ui, |p| {
                p.line(Line::new("kinetic energy", PlotPoints::from(ke)));
                // the edits' lines have no legend entry: their numbers are listed under the load plot
                for (t, _, _) in &markers {
                    p.vline(VLine::new("", *t).color(MARKER_COLOUR));
                }
            });
    }

    /// The reservoirs' levels (the level set and the water's surface in the box) and the
    /// discharges (each reservoir's net inflow, each drain's outflow) against time, `h` high.
    fn flow_plots(&self, ui: &mut egui::Ui, h: f32, markers: &[(f64, Option<f64>, String)]) {
        let window = self.scene().output.interval;
        let (names, samples, rho) =
            self.solver.with_history(|h| (h.open_names.clone(), h.flows.clone(), h.water_density));
        let marker_lines = |p: &mut egui_plot::PlotUi| {
            for (t, _, _) in markers {
                p.vline(VLine::new("", *t).color(MARKER_COLOUR));
            }
        };
        let base = |id: &'static str, y: String| {
            Plot::new(id)
                .height(h)
                .include_x(0.0)
                .include_x(if samples.len() < 2 { 0.1 } else { 0.0 })
                .custom_x_axes(x_axis("t (s)"))
                .y_axis_formatter(tick_label)
                .y_axis_label(y)
                .legend(Legend::default().position(egui_plot::Corner::LeftTop))
        };
        if !names.0.is_empty() {
            ui.label(RichText::new("River level").strong());
            base("river_level", "level (m)".into()).show(ui, |p| {
                for (k, name) in names.0.iter().enumerate() {
                    let set: Vec<[f64; 2]> = samples.iter().map(|s| [s.time, s.level[k]]).collect();
                    let water: Vec<[f64; 2]> = samples.iter().map(|s| [s.time, s.surface[k]]).collect();
                    p.line(Line::new(format!("{name}: level set"), PlotPoints::from(set)));
                    p.line(
                        Line::new(format!("{name}: water in its box"), PlotPoints::from(water))
                            .style(LineStyle::dashed_dense()),
                    );
                }
                marker_lines(p);
            });
        }
        let unit = if self.scene().dimension == 2 { "L/(s m)" } else { "L/s" };
        ui.label(RichText::new(format!("Discharge (mean over {window} s)")).strong());
        base("discharge", format!("q ({unit})")).include_y(0.0).show(ui, |p| {
            let rates = super::flows::rates(&samples, window);
            let labels = names
                .0
                .iter()
                .map(|n| format!("{n}: net inflow"))
                .chain(names.1.iter().map(|n| format!("{n}: outflow")));
            for (k, label) in labels.enumerate() {
                let pts: Vec<[f64; 2]> = rates.iter().map(|(t, v)| [*t, 1e3 * v[k] / rho]).collect();
                p.line(Line::new(label, PlotPoints::from(pts)));
            }
            marker_lines(p);
        });
    }

    /// The plate's plot with its references (each labelled; those far above the curve named,
    /// not drawn) and the edits' numbered lines, leaving `below` points of the panel.
    fn plate_plot(&mut self, ui: &mut egui::Ui, below: f32, markers: &[(f64, Option<f64>, String)]) {
        let c = self.plate_curves();
        ui.label(RichText::new(&c.title).strong());
        if let Some(phase) = self.phase() {
            ui.label(RichText::new(phase).color(MARKER_COLOUR));
        }
        let impact = c.x_label.starts_with("t ");
        let refs = self.bearing_references();
        let lines: Vec<Reference> = refs.as_ref().map_or(Vec::new(), |r| r.lines.clone());
        let curve_top = c.sph.iter().map(|p| p[1]).fold(0.0, f64::max);
        let (y_top, shown) = load_plot_range(curve_top, &lines.iter().map(|l| l.q).collect::<Vec<_>>());
        for (l, drawn) in lines.iter().zip(&shown) {
            let colour = if l.governs { REFERENCE_COLOUR } else { REFERENCE_OTHER };
            let text = if *drawn { l.text.clone() } else { format!("{} (above the plot)", l.text) };
            ui.label(RichText::new(text).color(colour));
        }
        if let Some(r) = &refs {
            ui.label(RichText::new(&r.note).small());
        }
        let list = (!markers.is_empty()).then(|| {
            let last: Vec<String> =
                markers.iter().enumerate().rev().take(3).map(|(k, (_, _, l))| format!("{} {l}", k + 1)).collect();
            format!("edits: {}", last.join("; "))
        });
        let h = (ui.available_height() - below - if list.is_some() { 40.0 } else { 0.0 }).max(110.0);
        let x_right = c.sph.iter().map(|p| p[0]).fold(if c.sph.len() < 2 { 1.0 } else { 0.0 }, f64::max);
        // empty plots start at the origin, not at negative ranges; the y range is the curve's
        // and the references it can hold, fixed each frame (no line far above squashes the curve)
        let mut plot = Plot::new("plate_load")
            .height(h)
            .custom_x_axes(x_axis(c.x_label))
            .y_axis_label(fitting_label(ui, h, &c.y_labels()))
            .include_x(0.0)
            .include_y(0.0)
            .include_x(x_right)
            .y_axis_formatter(tick_label);
        if impact {
            plot = plot.include_y(if c.sph.len() < 2 { 10.0 } else { 0.0 });
        } else {
            plot = plot.auto_bounds([true, false]);
        }
        if !c.kerr.is_empty() {
            plot = plot.legend(Legend::default().position(egui_plot::Corner::RightBottom));
        }
        let response = plot.show(ui, |p| {
            if !impact {
                p.set_plot_bounds_y(0.0..=y_top);
            }
            p.line(Line::new("SPH", PlotPoints::from(c.sph)));
            if !c.kerr.is_empty() {
                p.line(Line::new("Kerr", PlotPoints::from(c.kerr)));
            }
            // labels alternate left and right, so that two close lines keep theirs apart
            for (k, (l, _)) in lines.iter().zip(&shown).filter(|(_, s)| **s).enumerate() {
                let (colour, style) = if l.governs {
                    (REFERENCE_COLOUR, LineStyle::Solid)
                } else {
                    (REFERENCE_OTHER, LineStyle::dashed_loose())
                };
                p.hline(HLine::new("", l.q).color(colour).style(style).width(1.5));
                let (x, anchor) =
                    if k % 2 == 0 { (0.0, egui::Align2::LEFT_BOTTOM) } else { (x_right, egui::Align2::RIGHT_BOTTOM) };
                p.text(Text::new("", PlotPoint::new(x, l.q), RichText::new(&l.short).color(colour)).anchor(anchor));
            }
            // each live change where it happened (at its time or settlement), numbered at the
            // bottom (the references' labels sit at the top)
            for (k, (t, w, _)) in markers.iter().enumerate() {
                let x = if impact { Some(*t) } else { w.map(|w| 1e3 * w) };
                if let Some(x) = x {
                    p.vline(VLine::new("", x).color(MARKER_COLOUR));
                    let anchor = if impact { egui::Align2::LEFT_TOP } else { egui::Align2::LEFT_BOTTOM };
                    p.text(
                        Text::new("", PlotPoint::new(x, 0.0), RichText::new(format!("{}", k + 1)).color(MARKER_COLOUR))
                            .anchor(anchor),
                    );
                }
            }
        });
        let b = response.transform.bounds();
        self.load_plot_bounds = Some(([b.min()[0], b.max()[0]], [b.min()[1], b.max()[1]]));
        if let Some(list) = list {
            ui.label(RichText::new(list).color(MARKER_COLOUR).small());
        }
    }
}

/// The colour of the edits' lines.
const MARKER_COLOUR: egui::Color32 = egui::Color32::from_rgb(255, 214, 102);
/// The governing reference line.
const REFERENCE_COLOUR: egui::Color32 = egui::Color32::from_rgb(120, 200, 255);
/// The other reference lines.
const REFERENCE_OTHER: egui::Color32 = egui::Color32::from_rgb(190, 160, 255);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_load_plot_holds_the_curve_and_the_lines_near_it() {
        let (y, shown) = load_plot_range(300.0, &[192.0, 326.0, 361.0]);
        assert!((361.0..400.0).contains(&y) && shown.iter().all(|s| *s), "{y} {shown:?}");
        // a line far above is named, not drawn: the curve keeps the plot
        let (y, shown) = load_plot_range(300.0, &[1006.0]);
        assert!((300.0..350.0).contains(&y) && shown == [false], "{y} {shown:?}");
        let (y, _) = load_plot_range(0.0, &[]);
        assert!(y > 10.0);
    }

    #[test]
    fn a_short_plot_gets_a_short_y_label() {
        let c = PlateCurves {
            title: String::new(),
            x_label: "settlement (mm)",
            y_label: "mean contact pressure (kPa)",
            sph: Vec::new(),
            kerr: Vec::new(),
        };
        let labels = c.y_labels();
        assert_eq!(labels, ["mean contact pressure (kPa)", "pressure (kPa)", "kPa"]);
        let ctx = egui::Context::default();
        let mut picked = Vec::new();
        let _ = ctx.run_ui(Default::default(), |ui| {
            picked = [400.0, 150.0, 40.0].map(|h| fitting_label(ui, h, &labels)).to_vec();
        });
        assert_eq!(picked, ["mean contact pressure (kPa)", "pressure (kPa)", "kPa"]);
    }

    #[test]
    fn plate_load_s_upper_layer_governs_and_its_flow_rule_is_named() {
        let layer = |name: &str, c: f64, phi: f64, density: f64| Layer {
            name: name.into(),
            cohesion: c,
            phi,
            psi: 0.0,
            associated: false,
            density,
        };
        let (top, lower) = (layer("upper", 2e3, 30.0, 1834.9), layer("lower", 10e3, 20.0, 2038.7));
        let r = layer_references(&top, Some(&(lower, 1.6)), 2.0, 9.81);
        let q: Vec<f64> = r.lines.iter().map(|l| l.q.round()).collect();
        assert_eq!(q, [191.0, 326.0, 361.0], "{r:?}");
        assert!(r.lines[1].governs && !r.lines[0].governs && !r.lines[2].governs);
        assert!(r.note.contains("`upper` governs") && r.note.contains("associated flow"), "{}", r.note);
        assert!(r.lines[2].text.contains("1.6 m below"), "{}", r.lines[2].text);
    }
}
