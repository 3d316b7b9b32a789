//! The desktop app in egui_kittest's harness, rendered with wgpu (lavapipe on CI): it starts
//! on the demo case and draws particles; panel edits reach the running simulation; pause,
//! step and reset do what they say; the legend follows the field; snapshots are written.
#![cfg(feature = "app")]

use eframe::egui;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use std::time::{Duration, Instant};
use tanah::app::fields::{DisplaySpec, Field, NO_VALUE, SceneKinds, Visible, fill_points};
use tanah::app::solver_thread::RunState;
use tanah::app::{AppOptions, TanahApp};
use tanah::case::load;
use tanah::solver::Vector;
use tanah::solver::core::particles::Kind;

fn harness(case: &str, out: &std::path::Path, set: &[&str]) -> Harness<'static, TanahApp> {
    let overrides: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let scene = load(case, &overrides).expect("the case loads");
    let opts = AppOptions {
        case: case.into(),
        overrides,
        out: Some(out.to_path_buf()),
        threads: Some(1),
        dialogs: false,
        ..AppOptions::default()
    };
    Harness::builder()
        .with_size(egui::Vec2::new(1100.0, 700.0))
        .wgpu()
        .build_eframe(move |cc| TanahApp::new(cc, opts.settings(), scene, format!("cases/{case}.toml")))
}

/// Steps the UI (the solver runs on its own thread) until `done` holds; panics after 60 s.
fn until(h: &mut Harness<'static, TanahApp>, what: &str, done: impl Fn(&TanahApp) -> bool) {
    let start = Instant::now();
    while !done(h.state()) {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "timed out waiting for: {what}; solver: {:?}; messages: {:?}",
            h.state().solver().status().state,
            h.state().messages()
        );
        h.step();
        std::thread::sleep(Duration::from_millis(5));
    }
    h.step();
}

/// The part of the view `rect` between the overlays at its top (legend, notices) and those at
/// its bottom (the length scale).
fn clear_part(h: &mut Harness<'static, TanahApp>, rect: egui::Rect) -> egui::Rect {
    h.run_steps(2);
    let o = h.state().overlays().to_vec();
    let top = o.iter().map(|(_, r)| r.max.y).filter(|y| *y < rect.center().y).fold(rect.min.y + 110.0, f32::max);
    let bottom = o.iter().map(|(_, r)| r.min.y).filter(|y| *y > rect.center().y).fold(rect.max.y, f32::min);
    egui::Rect::from_min_max(egui::pos2(rect.min.x, top + 2.0), egui::pos2(rect.max.x, bottom - 2.0))
}

/// Pixels of clearly coloured (not grey) particles inside the view's rectangle.
fn coloured_pixels(img: &image::RgbaImage, rect: egui::Rect) -> usize {
    let mut n = 0;
    for y in rect.min.y as u32..(rect.max.y as u32).min(img.height()) {
        for x in rect.min.x as u32..(rect.max.x as u32).min(img.width()) {
            let p = img.get_pixel(x, y).0;
            let (mx, mn) = (p[..3].iter().max().unwrap(), p[..3].iter().min().unwrap());
            if mx - mn > 60 {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn the_app_starts_on_the_demo_case_and_draws_particles() {
    let tmp = tempfile::tempdir().unwrap();
    let case = tanah::app::default_case();
    let mut h = harness(case, tmp.path(), &[]);
    assert!(h.state().has_renderer(), "the wgpu renderer is set up");
    until(&mut h, "a first frame", |a| a.frame().is_some_and(|f| !f.points.is_empty()));
    let status = h.state().solver().status();
    assert_eq!(status.state, RunState::Paused);
    let n = h.state().frame().unwrap().points.len();
    assert_eq!(n, status.particles, "walls are shown by default: every particle is drawn");
    h.run_steps(2);
    let img = h.render().expect("renders");
    let rect = h.state().view_rect().expect("the view was laid out");
    let below_legend = clear_part(&mut h, rect);
    let drawn = coloured_pixels(&img, below_legend);
    assert!(drawn > 2000, "only {drawn} coloured pixels in the view: particles not drawn");
    // TANAH_SCREENSHOT_DIR keeps the rendered picture for people to look at
    if let Ok(dir) = std::env::var("TANAH_SCREENSHOT_DIR") {
        img.save(std::path::Path::new(&dir).join("app_harness.png")).unwrap();
    }
}

#[test]
fn pause_step_and_reset_do_what_they_say() {
    let tmp = tempfile::tempdir().unwrap();
    let mut h = harness("column_collapse", tmp.path(), &[]);
    until(&mut h, "the scene is built", |a| a.solver().status().state == RunState::Paused);
    assert_eq!(h.state().solver().status().step, 0);

    h.get_by_label("Step").click();
    until(&mut h, "one step", |a| a.solver().status().step == 1);
    std::thread::sleep(Duration::from_millis(200));
    h.step();
    assert_eq!(h.state().solver().status().step, 1, "Step takes exactly one step");

    h.get_by_label("Run").click();
    until(&mut h, "running", |a| a.solver().status().step > 20);
    h.get_by_label("Pause").click();
    until(&mut h, "paused", |a| a.solver().status().state == RunState::Paused);
    let paused_at = h.state().solver().status().step;
    std::thread::sleep(Duration::from_millis(300));
    h.step();
    assert_eq!(h.state().solver().status().step, paused_at, "no steps while paused");

    h.key_press(egui::Key::S);
    until(&mut h, "S steps once", |a| a.solver().status().step == paused_at + 1);

    // the toolbar's Reset (the Case panel has one too)
    h.get_all_by_label("Reset").next().expect("a Reset button").click();
    until(&mut h, "reset to step 0", |a| {
        let s = a.solver().status();
        s.step == 0 && s.time == 0.0 && s.state == RunState::Paused
    });
    // the frame shows the rebuilt scene: every particle back at its start
    until(&mut h, "a frame of the new scene", |a| a.frame().is_some_and(|f| f.step == 0 && f.generation >= 2));
}

#[test]
fn a_cohesion_typed_into_the_panel_reaches_the_running_simulation() {
    let tmp = tempfile::tempdir().unwrap();
    let mut h = harness("column_collapse", tmp.path(), &[]);
    until(&mut h, "the scene is built", |a| a.solver().status().state == RunState::Paused);
    let k_c = |a: &TanahApp| {
        a.solver().status().materials[0].solid().and_then(|s| s.yield_surface.as_ref()).map(|y| y.k_c).unwrap()
    };
    assert_eq!(k_c(h.state()), 0.0, "column_collapse starts cohesionless");
    h.get_by_label("Run").click();
    until(&mut h, "running", |a| a.solver().status().step > 5);

    h.get_by_label("Cohesion c (kPa)").set_value_accesskit(2.5);
    until(&mut h, "the change is applied", |a| k_c(a) > 0.0);
    let phi = 19.8f64.to_radians();
    let (_, expected) = tanah::solver::core::material::drucker_prager_constants(phi, 2500.0, 2);
    assert!((k_c(h.state()) - expected).abs() < 1e-9 * expected, "k_c {} vs {expected}", k_c(h.state()));
    assert_eq!(h.state().scene().materials["bars"].cohesion, Some(2500.0));
    assert_eq!(h.state().solver().status().state, RunState::Running, "applied without stopping the run");

    // an out-of-range value is refused with the key and the range, and not applied
    h.get_by_label("Friction angle φ (°)").set_value_accesskit(0.0);
    h.get_by_label("Cohesion c (kPa)").set_value_accesskit(0.0);
    until(&mut h, "the refusal", h_has_error);
    assert!(k_c(h.state()) > 0.0, "a soil without strength was not sent");
}

/// A value being typed does not reach the solver until Enter; then it applies, says so and
/// leaves a marker on the plots; a value outside the field's range is refused, the field keeps
/// what the solver runs and the reason shows next to it.
#[test]
fn typed_values_apply_on_enter_with_a_marker_and_refusals_revert() {
    let tmp = tempfile::tempdir().unwrap();
    let mut h = harness("column_collapse", tmp.path(), &["solver.dx=0.005"]);
    until(&mut h, "the scene is built", |a| a.solver().status().state == RunState::Paused);
    let k_c = |a: &TanahApp| {
        a.solver().status().materials[0].solid().and_then(|s| s.yield_surface.as_ref()).map(|y| y.k_c).unwrap()
    };
    h.get_by_label("Run").click();
    until(&mut h, "running", |a| a.solver().status().step > 5);
    h.get_by_label("Cohesion c (kPa)").click();
    h.run_steps(3);
    h.get_by_label("Cohesion c (kPa)").type_text("3");
    for _ in 0..20 {
        h.step();
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_eq!(k_c(h.state()), 0.0, "a value being typed must not reach the solver");
    assert!(h.state().change_markers().is_empty());
    h.key_press(egui::Key::Enter);
    until(&mut h, "the change on Enter", |a| k_c(a) > 0.0);
    assert_eq!(h.state().scene().materials["bars"].cohesion, Some(3000.0));
    until(&mut h, "the marker", |a| !a.change_markers().is_empty());
    let (t, _, label) = h.state().change_markers()[0].clone();
    assert!(t > 0.0 && label.contains("bars"), "{label}");
    until(&mut h, "the message", |a| a.messages().iter().any(|m| m.contains("applied at t =")));

    // ν = 0.6 is outside [0, 0.499]: refused, not clamped; the field shows what runs
    h.get_by_label("Poisson's ratio ν").set_value_accesskit(0.6);
    h.run_steps(3);
    assert_eq!(h.state().scene().materials["bars"].poisson_ratio, Some(0.3));
    assert!(h.query_by_label_contains("0.6 refused: must be in [0, 0.499]").is_some(), "the reason shows");
}

/// The load plot of a driven plate carries the bearing capacity of the layer under it as a
/// reference line: plate_load's top layer (c = 2 kPa, φ = 30°, 1834.9 kg/m³) under its 2 m
/// plate; none for an impact plate, nor on an embankment's crest (no level ground beside
/// the plate, so the formula does not apply).
#[test]
fn the_load_plot_has_the_bearing_capacity_reference_line() {
    let tmp = tempfile::tempdir().unwrap();
    let h = harness("plate_load", tmp.path(), &["solver.dx=0.2"]);
    let r = h.state().bearing_references().expect("references on plate_load");
    let expected = tanah::validate::reference::strip_bearing_capacity(2e3, 30.0, 1834.9 * 9.81, 2.0) / 1e3;
    let top = r.lines.iter().find(|l| l.text.contains("q_u of `upper`")).expect("the upper layer's line");
    assert!((top.q - expected).abs() < 1e-9 * expected && top.governs, "{top:?} vs {expected}");
    assert!((top.q - 325.8).abs() < 0.5, "exact N_γ (Martin): {}", top.q);
    assert!(r.lines.iter().any(|l| l.text.contains("punching into `lower`")), "the lower layer's line: {r:?}");
    assert!(r.note.contains("associated flow") && r.note.contains("`upper` governs"), "{}", r.note);
    let h = harness("impact", tmp.path(), &[]);
    assert!(h.state().bearing_references().is_none(), "settlement against time has no load line");
    let h = harness("embankment_quick", tmp.path(), &[]);
    assert!(h.state().bearing_references().is_none(), "the crest is not level ground");
    assert_eq!(
        tanah::app::plots::tick_label(egui_plot::GridMark { value: 0.004, step_size: 0.002 }, &(0.0..=0.01)),
        "0.004"
    );
}

/// The plot's y range holds the curve and every reference line drawn; one far above (a large
/// cohesion) is named above the plot instead, and the curve keeps the range.
#[test]
fn the_load_plot_range_holds_the_curve_and_its_reference_lines() {
    let tmp = tempfile::tempdir().unwrap();
    let set = ["solver.dx=0.2", "plate.start=0.02", "damping.soil.until=0.02", "plate.speed=2.0"];
    let mut h = harness("plate_load", tmp.path(), &set);
    h.get_by_label("Run").click();
    until(&mut h, "the plate pushed 60 mm", |a| {
        a.solver().with_history(|h| h.plate.last().is_some_and(|s| s.settlement > 0.06))
    });
    h.get_by_label("Pause").click();
    h.run_steps(3);
    let top = h.state().solver().with_history(|h| h.plate.iter().map(|s| s.pressure / 1e3).fold(0.0, f64::max));
    let (_, [lo, hi]) = h.state().load_plot_bounds().expect("the load plot was drawn");
    assert!(lo <= 0.0 && hi >= top, "y range {lo}..{hi} holds the curve's top {top}");
    let refs = h.state().bearing_references().unwrap();
    let (_, shown) = tanah::app::plots::load_plot_range(top, &refs.lines.iter().map(|l| l.q).collect::<Vec<_>>());
    for (l, s) in refs.lines.iter().zip(&shown) {
        if *s {
            assert!(l.q <= hi, "{} kPa inside {hi}", l.q);
        } else {
            assert!(h.query_by_label_contains(&format!("{} (above the plot)", l.text)).is_some(), "{} named", l.text);
        }
    }
    assert!(shown.iter().any(|s| *s), "some line is drawn: {refs:?}");
}

/// Legend, banners, notices and the length scale never cover one another, at the sizes of
/// a projector and of a small laptop, with and without the Projector mode.
#[test]
fn nothing_in_the_view_lies_on_top_of_anything_else() {
    let tmp = tempfile::tempdir().unwrap();
    for (w, hgt) in [(1920.0, 1080.0), (1280.0, 800.0)] {
        for projector in [false, true] {
            let case = "plate_load";
            let scene = load(case, &["solver.dx=0.2".to_string()]).unwrap();
            let opts = AppOptions {
                out: Some(tmp.path().into()),
                threads: Some(1),
                dialogs: false,
                projector,
                ..AppOptions::default()
            };
            let mut h = Harness::builder()
                .with_size(egui::Vec2::new(w, hgt))
                .wgpu()
                .build_eframe(move |cc| TanahApp::new(cc, opts.settings(), scene, format!("cases/{case}.toml")));
            until(&mut h, "a first frame", |a| a.frame().is_some());
            // a notice besides the phase banner: the damping edit after its end is one
            h.state_mut().notify("plate speed 0: the plate stops and is held where it is");
            h.run_steps(3);
            let view = h.state().view_rect().unwrap();
            let o = h.state().overlays().to_vec();
            assert!(o.len() >= 4, "{w}x{hgt}: legend, two banners and the scale: {o:?}");
            for (k, (a, ra)) in o.iter().enumerate() {
                assert!(view.contains_rect(*ra), "{w}x{hgt} projector {projector}: {a} {ra:?} outside {view:?}");
                for (b, rb) in &o[k + 1..] {
                    assert!(!ra.intersects(*rb), "{w}x{hgt} projector {projector}: {a} {ra:?} over {b} {rb:?}");
                }
            }
            // the toolbar is one row: Run and Save… on the same line
            let run = h.get_by_label("Run").rect();
            let save = h.get_by_label("Save…").rect();
            assert!((run.center().y - save.center().y).abs() < 2.0, "{w}x{hgt}: one toolbar row");
        }
    }
}

/// The embankment shows its soil in front of the water: where both are, the pixels are the
/// soil's alone (the same as with the water hidden), and the water beside it is drawn.
#[test]
fn the_embankment_shows_its_soil_in_front_of_the_water() {
    let tmp = tempfile::tempdir().unwrap();
    let mut h = harness("embankment_quick", tmp.path(), &[]);
    h.state_mut().set_field(Field::PorePressure);
    until(&mut h, "a frame of pore pressure", |a| a.frame().is_some_and(|f| f.field == Some(Field::PorePressure)));
    h.state_mut().set_visible(Visible { walls: false, ..Visible::ALL });
    until(&mut h, "a frame without walls", |a| a.frame().is_some_and(|f| !f.visible.walls));
    h.run_steps(3);
    let img = h.render().expect("rendered");
    let view = h.state().view_rect().unwrap();
    let at = |a: &TanahApp, x: f32, y: f32| a.view().to_screen(a.view_rect().unwrap(), [x, y, 0.0]);
    let soil = at(h.state(), -3.0, 1.5);
    let water = at(h.state(), -10.0, 1.5);
    let px = |img: &image::RgbaImage, p: egui::Pos2| img.get_pixel(p.x as u32, p.y as u32).0;
    let (soil_both, water_px) = (px(&img, soil), px(&img, water));
    h.state_mut().set_visible(Visible { water: false, walls: false, ..Visible::ALL });
    until(&mut h, "a frame without water", |a| a.frame().is_some_and(|f| !f.visible.water));
    h.run_steps(3);
    let img = h.render().expect("rendered");
    let soil_alone = px(&img, soil);
    assert_eq!(soil_both, soil_alone, "the soil is drawn over the water at {soil:?}");
    let background = px(&img, water);
    assert_ne!(water_px, background, "the water beside the embankment is drawn (tinted)");
    assert!(coloured_pixels(&img, view) > 1000);
    let lum = |p: [u8; 4]| p[0] as u32 + p[1] as u32 + p[2] as u32;
    assert!(lum(water_px) < lum(soil_alone).max(120), "the water is a dim tint: {water_px:?}");
}

/// A reservoir's level typed into its panel reaches the running simulation: the level set
/// and the water's surface in the reservoir's box follow, the view's level line moves with it
/// and the edit is marked; a level above the domain is refused and the level that runs stays.
#[test]
fn a_reservoir_level_typed_into_the_panel_moves_the_water() {
    let tmp = tempfile::tempdir().unwrap();
    let case = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/tank_river.toml");
    let mut h = harness(case, tmp.path(), &[]);
    let dx = 0.02;
    until(&mut h, "the scene is built", |a| a.solver().status().state == RunState::Paused);
    let last = |a: &TanahApp| a.solver().with_history(|h| h.flows.last().cloned());
    assert_eq!(h.state().solver().with_history(|h| h.open_names.0.clone()), ["river"]);
    h.get_by_label("Run").click();
    until(&mut h, "the tank filled to 0.3 m", |a| last(a).is_some_and(|s| s.time > 1.4));
    let s = last(h.state()).unwrap();
    assert!((s.level[0] - 0.3).abs() < 1e-12, "{s:?}");
    assert!((s.surface[0] - 0.3).abs() <= 1.5 * dx, "the water stands at the level: {s:?}");
    assert!(s.net_inflow[0] > 0.0, "{s:?}");

    h.get_by_label("river level (m, live)").set_value_accesskit(0.15);
    until(&mut h, "the new level", |a| a.solver().status().reservoir_levels == [0.15]);
    // the edit's time from the flows it shaped (the status shown may lag the solver)
    until(&mut h, "a sample at the new level", |a| last(a).is_some_and(|s| s.level == [0.15]));
    let t_edit = last(h.state()).unwrap().time;
    until(&mut h, "the water lowered to it", |a| last(a).is_some_and(|s| s.time > t_edit + 0.6));
    let s = last(h.state()).unwrap();
    assert_eq!(s.level, [0.15], "the level is held from the edit on (the case's schedule is replaced)");
    assert!((s.surface[0] - 0.15).abs() <= 1.5 * dx, "the water in the box follows the level: {s:?}");
    assert_eq!(h.state().scene().reservoirs[0].level, [[0.0, 0.15]]);
    until(&mut h, "the marker", |a| a.change_markers().iter().any(|m| m.2 == "river level 0.15 m"));
    until(&mut h, "a frame with the new level", |a| {
        a.frame().is_some_and(|f| f.open.first().is_some_and(|b| b.level == Some(0.15)))
    });
    // the level line is drawn there: white across the box
    h.get_by_label("Pause").click();
    h.run_steps(3);
    let img = h.render().expect("rendered");
    let p = h.state().view().to_screen(h.state().view_rect().unwrap(), [0.04, 0.15, 0.0]);
    let px = img.get_pixel(p.x.round() as u32, p.y.round() as u32).0;
    assert!(px[..3].iter().all(|c| *c > 200), "the level line at {p:?}: {px:?}");

    h.get_by_label("river level (m, live)").set_value_accesskit(5.0);
    h.run_steps(3);
    assert!(h.query_by_label_contains("5 refused: must be in [-0.1, 0.7]").is_some(), "the reason shows");
    assert_eq!(h.state().solver().status().reservoir_levels, [0.15]);
    assert_eq!(h.state().scene().reservoirs[0].level, [[0.0, 0.15]]);
    // Reset rebuilds the scene with the edited level from the start
    let generation = h.state().solver().status().generation;
    h.get_all_by_label("Reset").next().expect("a Reset button").click();
    until(&mut h, "the rebuilt scene", |a| {
        let s = a.solver().status();
        s.generation > generation && s.state == RunState::Paused
    });
    let s = h.state().solver().status();
    assert!(s.time == 0.0 && s.reservoir_levels == [0.15], "{:?} {:?}", s.reservoir_levels, h.state().messages());
}

/// An edit that cannot do anything says so over the view: damping after it ended, plate speed 0.
#[test]
fn an_edit_without_effect_produces_a_notice() {
    let tmp = tempfile::tempdir().unwrap();
    let mut h = harness("plate_load", tmp.path(), &["solver.dx=0.2", "damping.soil.until=0.01"]);
    h.get_by_label("Run").click();
    until(&mut h, "past the damping", |a| a.solver().status().time > 0.02);
    h.get_by_label("Pause").click();
    h.run_steps(2);
    h.get_by_label("soil: coefficient ξ").set_value_accesskit(0.2);
    h.run_steps(3);
    let n = h.state().notice().expect("a notice").to_string();
    assert!(n.contains("no effect") && n.contains("until"), "{n}");
    assert!(h.state().overlays().iter().filter(|(w, _)| *w == "banner").count() >= 1);
    h.get_by_label("Speed (m/s, live)").set_value_accesskit(0.0);
    h.run_steps(3);
    assert!(h.state().notice().is_some_and(|n| n.starts_with("plate speed 0")), "{:?}", h.state().notice());
}

fn h_has_error(a: &TanahApp) -> bool {
    a.material_error("bars").is_some_and(|e| e.contains("materials.bars.cohesion") && e.contains("no strength"))
}

#[test]
fn switching_the_colour_field_changes_the_legend_and_the_frame() {
    let tmp = tempfile::tempdir().unwrap();
    let mut h = harness("column_collapse", tmp.path(), &[]);
    until(&mut h, "a first frame", |a| a.frame().is_some());
    assert!(h.query_by_label(&Field::Pressure.title()).is_some(), "legend shows the pressure");
    h.state_mut().set_field(Field::SigmaXx);
    until(&mut h, "a frame of σxx", |a| a.frame().is_some_and(|f| f.field == Some(Field::SigmaXx)));
    assert!(h.query_by_label("σxx (kPa)").is_some(), "legend shows σxx in kPa");
    assert!(h.query_by_label(&Field::Pressure.title()).is_none(), "and no longer the pressure");
    let (lo, hi) = h.state().range();
    assert!(lo < 0.0 && hi > 0.0 && (lo + hi).abs() < 1e-3 * hi, "diverging range centred on zero: {lo} {hi}");

    // the same through the menu, as a user does it
    h.get_all_by_role_and_label(egui::accesskit::Role::ComboBox, "Colour by").next().expect("the field menu").click();
    h.run_steps(2);
    h.get_by_label(Field::SigmaYy.name()).click();
    until(&mut h, "a frame of σyy", |a| a.frame().is_some_and(|f| f.field == Some(Field::SigmaYy)));
    assert!(h.query_by_label("σyy (kPa)").is_some(), "legend shows σyy in kPa");
}

#[test]
fn save_snapshot_writes_a_readable_vtu_into_the_output_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let mut h = harness("column_collapse", tmp.path(), &[]);
    until(&mut h, "the scene is built", |a| a.solver().status().state == RunState::Paused);
    h.get_by_label("Step").click();
    until(&mut h, "one step", |a| a.solver().status().step == 1);
    h.get_by_label("Save…").click();
    h.run_steps(2);
    h.get_by_label("Save VTK snapshot…").click();
    until(&mut h, "the saved message", |a| a.messages().iter().any(|m| m.starts_with("saved ")));
    let path = tmp.path().join("column_collapse_0000.vtu");
    let snap = tanah::output::read_vtu(&path).expect("a readable .vtu");
    assert_eq!(snap.positions.len(), h.state().solver().status().particles);
    assert!(snap.time > 0.0, "the state after the step");
    assert!(snap.fields.iter().any(|f| f.name == "stress"));
    let msg = h.state().messages().iter().find(|m| m.contains("output folder")).cloned();
    assert!(msg.is_some_and(|m| m.contains(&tmp.path().display().to_string())), "says where it saved");
}

#[test]
fn plate_speed_and_a_soil_preset_set_in_the_panels_reach_the_simulation() {
    let tmp = tempfile::tempdir().unwrap();
    // loading from t = 0 so that the plate's speed shows at once
    let mut h = harness("plate_load", tmp.path(), &["plate.start=0.0"]);
    until(&mut h, "the scene is built", |a| a.solver().status().state == RunState::Paused);
    assert!(h.state().solver().status().plate, "plate_load has a plate");
    let speed = |a: &TanahApp| a.solver().with_history(|hist| hist.plate.last().map(|s| s.speed));
    h.get_by_label("Run").click();
    until(&mut h, "the plate moves at the case's speed", |a| speed(a).is_some_and(|v| (v - 0.25).abs() < 1e-9));
    h.get_by_label("Speed (m/s, live)").set_value_accesskit(0.5);
    until(&mut h, "the new speed", |a| speed(a).is_some_and(|v| (v - 0.5).abs() < 1e-9));

    let preset = tanah::case::presets::presets().unwrap().remove(0);
    h.get_all_by_role_and_label(egui::accesskit::Role::ComboBox, "Preset").next().expect("a preset menu").click();
    h.run_steps(2);
    h.get_by_label(&preset.name).click();
    // materials are in name order: `lower` is material 0
    until(&mut h, "the preset's modulus in the simulation", |a| {
        a.solver().status().materials[0].solid().is_some_and(|s| (s.e - preset.young_modulus).abs() < 1e-6 * s.e)
    });
    let spec = &h.state().scene().materials["lower"];
    assert_eq!(spec.preset.as_deref(), Some(preset.name.as_str()));
    assert_eq!(spec.cohesion, Some(preset.cohesion));
    assert_eq!(spec.density, preset.density, "density taken too (applies at Reset)");
}

/// The app's own frame cost with 132k particles, the GPU rasteriser left out (the harness
/// does not render): ui() time per frame and solver steps per second with the app open,
/// against the same scene stepped headless, alternating to even out machine drift. Two ways
/// of driving the UI: at a steady 60 Hz (the worst case, e.g. while the view is dragged),
/// and as eframe does (a frame when the solver publishes one or the app's repaint timer
/// fires, at most 60 Hz). A measurement, not a check:
/// `cargo test --release --test app measure -- --ignored --nocapture`.
#[test]
#[ignore]
fn measure_frame_cost_with_132k_particles() {
    let tmp = tempfile::tempdir().unwrap();
    let set = ["solver.dx=0.0004"];
    let scene = load("column_collapse", &set.map(String::from)).unwrap();
    let secs = 15.0;
    let frame = Duration::from_secs_f64(1.0 / 60.0);
    let mut headless = Vec::new();
    let mut open = [Vec::new(), Vec::new()];
    for round in 0..4 {
        let steady = round % 2 == 0;
        let mut sim = tanah::case::build(&scene).unwrap();
        let (rate, n) = tanah::with_sim!(&mut sim, s => {
            let t0 = Instant::now();
            let mut k = 0;
            while t0.elapsed().as_secs_f64() < secs {
                s.step().unwrap();
                k += 1;
            }
            (k as f64 / t0.elapsed().as_secs_f64(), s.particles.len())
        });
        headless.push(rate);
        drop(sim);

        let mut h = harness("column_collapse", tmp.path(), &set);
        until(&mut h, "built", |a| a.solver().status().state == RunState::Paused);
        h.state().solver().send(tanah::app::solver_thread::Command::Run);
        until(&mut h, "running", |a| a.solver().status().step > 2);
        let (t0, s0) = (Instant::now(), h.state().solver().status().step);
        let mut frames = Vec::new();
        let mut last = Instant::now();
        while t0.elapsed().as_secs_f64() < secs {
            let delay = h.output().viewport_output.get(&egui::ViewportId::ROOT).map_or(frame, |o| o.repaint_delay);
            let due = steady || h.state().solver().has_frame() || last.elapsed() >= delay;
            if last.elapsed() >= frame && due {
                last = Instant::now();
                h.step();
                frames.push(last.elapsed().as_secs_f64());
            } else {
                std::thread::sleep(Duration::from_millis(1));
            }
        }
        let steps = h.state().solver().status().step - s0;
        let with_app = steps as f64 / t0.elapsed().as_secs_f64();
        open[round % 2].push(with_app);
        frames.sort_by(f64::total_cmp);
        let mean = frames.iter().sum::<f64>() / frames.len() as f64 * 1e3;
        println!(
            "{n} particles, UI {}: headless {rate:.2} steps/s, app open {with_app:.2} steps/s ({:+.1} %); \
             {} UI frames in {secs} s, {mean:.2} ms mean, {:.2} ms p95",
            if steady { "at a steady 60 Hz" } else { "driven as eframe does" },
            100.0 * (with_app / rate - 1.0),
            frames.len(),
            frames[frames.len() * 95 / 100] * 1e3
        );
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let hm = mean(&headless);
    for (k, what) in ["steady 60 Hz", "as eframe drives it"].iter().enumerate() {
        println!("mean, UI {what}: app open {:+.1} % against headless", 100.0 * (mean(&open[k]) / hm - 1.0));
    }
    assert!(hm > 0.0 && open.iter().all(|v| mean(v) > 0.0));
}

#[test]
fn a_diverging_run_stops_with_a_message_and_reset_recovers() {
    let tmp = tempfile::tempdir().unwrap();
    // a fixed time step far above the stability limit
    let mut h = harness("dam_break", tmp.path(), &["solver.dx=0.05", "solver.dt=0.02"]);
    until(&mut h, "the scene is built", |a| a.solver().status().state == RunState::Paused);
    h.get_by_label("Run").click();
    until(&mut h, "the divergence", |a| matches!(a.solver().status().state, RunState::Diverged(_)));
    let RunState::Diverged(m) = h.state().solver().status().state else { unreachable!() };
    assert!(m.contains("run diverged at step") && m.contains("particle"), "{m}");
    h.run_steps(2);
    assert!(h.query_all_by_label(&m).next().is_some(), "the banner shows the divergence message");
    assert!(h.query_by_label_contains("Press Reset").is_some());
    // Run is refused until Reset
    h.key_press(egui::Key::Space);
    until(&mut h, "the refusal", |a| a.messages().iter().any(|m| m.contains("Reset to start again")));
    h.key_press(egui::Key::R);
    until(&mut h, "reset", |a| a.solver().status().state == RunState::Paused && a.solver().status().step == 0);
}

/// The unphysical-state monitor's warning reaches the status bar: water with a tenth of its
/// sound speed (Mach and density warnings within the first 0.3 s).
#[test]
fn a_monitor_warning_shows_in_the_status_bar() {
    let tmp = tempfile::tempdir().unwrap();
    let mut h = harness("dam_break", tmp.path(), &["solver.dx=0.05", "materials.water.sound_speed=4.5"]);
    until(&mut h, "the scene is built", |a| a.solver().status().state == RunState::Paused);
    h.get_by_label("Run").click();
    until(&mut h, "a warning", |a| !a.solver().status().warnings.is_empty());
    h.run_steps(2);
    let w = h.state().solver().status().warnings.last().cloned().unwrap();
    assert!(w.contains("sound_speed") || w.contains("density"), "{w}");
    assert!(h.query_by_label_contains("warning").is_some(), "the status bar counts the warnings");
    assert!(h.query_all_by_label(&w).next().is_some(), "the status bar shows the last warning: {w}");
}

/// While the run goes on the colour range only widens (a colour keeps its value from frame to
/// frame); Rescale fits it to the particles again, inside the held range.
#[test]
fn the_colour_range_holds_still_while_running_until_rescaled() {
    let tmp = tempfile::tempdir().unwrap();
    let mut h = harness("column_collapse", tmp.path(), &["solver.dx=0.005"]);
    until(&mut h, "the scene is built", |a| a.solver().status().state == RunState::Paused);
    h.state_mut().set_field(Field::PlasticStrain);
    assert_eq!(h.state().display().range, tanah::app::RangeMode::Percentile(2.0), "percentiles for plastic strain");
    h.get_by_label("Run").click();
    until(&mut h, "frames of plastic strain", |a| a.frame_field() == Some(Field::PlasticStrain));
    let mut last = h.state().colour_range();
    let mut changes = 0;
    let start = Instant::now();
    while h.state().solver().status().time < 0.08 && start.elapsed() < Duration::from_secs(60) {
        h.step();
        let r = h.state().colour_range();
        assert!(r.0 <= last.0 && r.1 >= last.1, "the range shrank while running: {last:?} -> {r:?}");
        changes += usize::from(r != last);
        last = r;
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(changes >= 2 && last.1 > 0.0, "the range followed the growing strain: {last:?}");
    h.state_mut().rescale();
    let fresh = h.state().colour_range();
    assert!(fresh.0 >= last.0 && fresh.1 <= last.1 + 1e-6 * last.1.abs() + 1e-3, "{fresh:?} inside {last:?}");
}

/// The deformation exaggeration draws particles at x0 + f u.
#[test]
fn deformation_is_drawn_exaggerated_when_asked() {
    let sim = tanah::case::build(&load("cohesive_block", &["solver.dx=0.05".into()]).unwrap()).unwrap();
    let tanah::case::AnySimulation::D2(mut s) = sim else { panic!("2D") };
    for _ in 0..200 {
        s.step().unwrap();
    }
    let mut out = Vec::new();
    fill_points(&s, &DisplaySpec { exaggeration: 10.0, ..DisplaySpec::plain(Field::Displacement) }, &mut out);
    let p = &s.particles;
    let moved = (0..p.len())
        .max_by(|&a, &b| (p.pos[a] - p.pos0[a]).length().total_cmp(&(p.pos[b] - p.pos0[b]).length()))
        .unwrap();
    let u = p.pos[moved] - p.pos0[moved];
    assert!(u.length() > 1e-6, "the block settled a little");
    let want = p.pos0[moved] + u * 10.0;
    assert!((out[moved][0] as f64 - want.x).abs() < 1e-5 && (out[moved][1] as f64 - want.y).abs() < 1e-5);
}

/// Walls and the plate are drawn in the neutral grey (no field value) unless asked.
#[test]
fn walls_are_drawn_in_the_neutral_colour() {
    let sim = tanah::case::build(&load("plate_load", &["solver.dx=0.2".into()]).unwrap()).unwrap();
    tanah::with_sim!(&sim, s => {
        let walls = (0..s.particles.len()).filter(|&i| s.particles.kind[i] == Kind::Wall).count();
        let mut out = Vec::new();
        fill_points(s, &DisplaySpec { colour_walls: false, ..DisplaySpec::plain(Field::Pressure) }, &mut out);
        assert!(walls > 0);
        assert_eq!(out.iter().filter(|p| p[3] == NO_VALUE).count(), walls, "every wall grey, no soil");
        fill_points(s, &DisplaySpec::plain(Field::Pressure), &mut out);
        assert_eq!(out.iter().filter(|p| p[3] == NO_VALUE).count(), 0, "coloured by the field when asked");
    });
    let tmp = tempfile::tempdir().unwrap();
    let h = harness("plate_load", tmp.path(), &["solver.dx=0.2"]);
    assert!(!h.state().display().colour_walls, "neutral by default");
}

const SEEPAGE_FIELDS: [Field; 3] = [Field::PorePressure, Field::SeepageSpeed, Field::Porosity];

#[test]
fn the_field_list_offers_the_seepage_fields_only_in_seepage_scenes() {
    for (case, seepage) in
        [("submerged_column", true), ("darcy_column", true), ("plate_load", false), ("geostatic", false)]
    {
        let sim = tanah::case::build(&load(case, &[]).unwrap()).unwrap();
        let kinds = tanah::with_sim!(&sim, s => SceneKinds::of(s));
        assert_eq!(kinds.seepage, seepage, "{case}");
        let offered = Field::available_in(kinds);
        for f in SEEPAGE_FIELDS {
            assert_eq!(offered.contains(&f), seepage, "{case}: {} offered: {offered:?}", f.key());
        }
    }
    assert_eq!(Field::from_key("seepage_velocity"), Ok(Field::SeepageSpeed));
    assert_eq!(Field::from_key("porosity"), Ok(Field::Porosity));
    assert_eq!(Field::from_key("pore_pressure"), Ok(Field::PorePressure));
    assert_eq!(Field::SeepageSpeed.title(), "seepage velocity |q| (m/s)");
    assert_eq!(Field::Porosity.title(), "porosity n");

    // and in the app's menu, as a user sees it
    let tmp = tempfile::tempdir().unwrap();
    for (case, seepage) in [("submerged_column", true), ("plate_load", false)] {
        let mut h = harness(case, tmp.path(), &[]);
        until(&mut h, "a first frame", |a| a.frame().is_some() && a.solver().status().particles > 0);
        // plate_load's panels push the Display panel below the window's edge: fold the materials
        h.get_by_label("Materials").click();
        h.run_steps(2);
        field_menu(&h).click();
        h.run_steps(2);
        assert!(h.query_by_label(Field::Density.name()).is_some(), "{case}: the menu is open");
        for f in SEEPAGE_FIELDS {
            assert_eq!(h.query_by_label(f.name()).is_some(), seepage, "{case}: {} in the menu", f.name());
        }
        if seepage {
            // the menu opens upwards here, where its entries' accesskit rectangles are not
            // where they are drawn: pick by the accesskit action instead of a pointer click
            h.get_by_label(Field::Porosity.name()).click_accesskit();
            until(&mut h, "a frame of porosity", |a| a.frame().is_some_and(|f| f.field == Some(Field::Porosity)));
            let f = h.state().frame().unwrap();
            let n: Vec<f32> = f.points.iter().map(|p| p[3]).filter(|v| *v < NO_VALUE).collect();
            // water above the soil is free water (n = 1); the sand is n = 0.4 at the start
            assert!(n.iter().all(|v| (0.0..=1.0).contains(v)), "porosity in [0, 1]");
            assert!(n.iter().any(|v| (v - 0.4).abs() < 0.02), "the sand's porosity is shown");
            assert!(n.iter().any(|v| *v > 0.99), "the free water's porosity is shown");
        }
    }
}

/// `[x, y, z]` of particle i as a frame has it.
fn xyz(x: [f64; 3]) -> [f32; 3] {
    x.map(|c| c as f32)
}

#[test]
fn hiding_the_water_leaves_the_soil_with_its_pore_pressure() {
    let mut sim = tanah::case::build(&load("submerged_column", &[]).unwrap()).unwrap();
    tanah::with_sim!(&mut sim, s => {
        for _ in 0..20 {
            s.step().unwrap();
        }
        let p = &s.particles;
        let kinds = |k: Kind| (0..p.len()).filter(|&i| p.kind[i] == k).count();
        let (water, soil, walls) = (kinds(Kind::Fluid), kinds(Kind::Solid), kinds(Kind::Wall));
        assert!(water > 0 && soil > 0 && walls > 0);
        let seepage = s.seepage().expect("submerged_column has seepage");
        let mut out = Vec::new();

        // everything
        fill_points(s, &DisplaySpec::plain(Field::PorePressure), &mut out);
        assert_eq!(out.len(), p.len());

        // water hidden, walls shown: the soil and wall particles, in particle order
        fill_points(s, &DisplaySpec { visible: Visible { water: false, ..Visible::ALL }, ..DisplaySpec::plain(Field::PorePressure) }, &mut out);
        assert_eq!(out.len(), soil + walls);
        let shown: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i] != Kind::Fluid).collect();
        let mut pore = Vec::new();
        for (pt, &i) in out.iter().zip(&shown) {
            assert_eq!(pt[..3], xyz(p.pos[i].to_array3()), "point of particle {i}");
            match p.kind[i] {
                Kind::Solid => {
                    assert_eq!(pt[3], seepage.pore_pressure[i] as f32, "soil particle {i}");
                    pore.push(pt[3]);
                }
                _ => assert_eq!(pt[3], NO_VALUE, "wall particle {i}: no pore pressure"),
            }
        }
        // hydrostatic under 0.5 m of water: γw (z + 0.5) at the soil, ~5 kPa at its top, ~25 kPa at its base
        let hi = pore.iter().copied().fold(f32::MIN, f32::max);
        let lo = pore.iter().copied().fold(f32::MAX, f32::min);
        assert!(hi > 15e3 && lo < 10e3 && lo > 0.0, "soil pore pressure from {lo} to {hi} Pa");

        // soil only: no water and no walls
        fill_points(s, &DisplaySpec { visible: Visible { water: false, solid: true, walls: false }, ..DisplaySpec::plain(Field::PorePressure) }, &mut out);
        assert_eq!(out.len(), soil);
        let soil_ids: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i] == Kind::Solid).collect();
        for (pt, &i) in out.iter().zip(&soil_ids) {
            assert_eq!(pt[..3], xyz(p.pos[i].to_array3()));
            assert_eq!(pt[3], seepage.pore_pressure[i] as f32);
        }

        // water only: the water's own pressure; the seepage fields there too
        fill_points(s, &DisplaySpec { visible: Visible { water: true, solid: false, walls: false }, ..DisplaySpec::plain(Field::PorePressure) }, &mut out);
        assert_eq!(out.len(), water);
        let water_ids: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid).collect();
        for (pt, &i) in out.iter().zip(&water_ids) {
            assert_eq!(pt[3], p.pressure[i] as f32, "water particle {i}");
        }
        fill_points(s, &DisplaySpec::plain(Field::SeepageSpeed), &mut out);
        for (i, pt) in out.iter().enumerate() {
            let expected = if p.kind[i] == Kind::Wall { NO_VALUE } else { seepage.seepage_velocity[i].length() as f32 };
            assert_eq!(pt[3], expected, "seepage speed of particle {i}");
        }
    });

    // a dry scene has no pore pressure at its soil
    let dry = tanah::case::build(&load("geostatic", &[]).unwrap()).unwrap();
    tanah::with_sim!(&dry, s => {
        let mut out = Vec::new();
        fill_points(s, &DisplaySpec { visible: Visible { walls: false, ..Visible::ALL }, ..DisplaySpec::plain(Field::PorePressure) }, &mut out);
        assert!(!out.is_empty() && out.iter().all(|p| p[3] == NO_VALUE));
    });
}

#[test]
fn the_water_and_soil_boxes_hide_their_particles_in_the_frames() {
    let tmp = tempfile::tempdir().unwrap();
    let sim = tanah::case::build(&load("submerged_column", &[]).unwrap()).unwrap();
    let kinds: Vec<Kind> = tanah::with_sim!(&sim, s => s.particles.kind.clone());
    let count = |k: Kind| kinds.iter().filter(|&&x| x == k).count();
    let (water, soil, walls) = (count(Kind::Fluid), count(Kind::Solid), count(Kind::Wall));
    drop(sim);
    let mut h = harness("submerged_column", tmp.path(), &[]);
    until(&mut h, "a first frame", |a| a.frame().is_some_and(|f| !f.points.is_empty()));
    assert_eq!(h.state().visible(), Visible::ALL, "2D: everything shown at the start");
    assert_eq!(h.state().frame().unwrap().points.len(), water + soil + walls);

    click_box(&mut h, "water");
    until(&mut h, "a frame without water", |a| a.frame().is_some_and(|f| !f.visible.water));
    assert_eq!(h.state().visible(), Visible { water: false, ..Visible::ALL });
    assert_eq!(h.state().frame().unwrap().points.len(), soil + walls);

    click_box(&mut h, "boundary");
    until(&mut h, "a frame of the soil only", |a| a.frame().is_some_and(|f| !f.visible.walls));
    assert_eq!(h.state().frame().unwrap().points.len(), soil);

    click_box(&mut h, "water");
    click_box(&mut h, "soil");
    until(&mut h, "a frame of the water only", |a| a.frame().is_some_and(|f| f.visible.water && !f.visible.solid));
    assert_eq!(h.state().frame().unwrap().points.len(), water);
}

/// Clicks the Display panel's checkbox of that label (the Materials folded away first).
fn click_box(h: &mut Harness<'static, TanahApp>, name: &str) {
    if h.query_by_label("Materials").is_some() && h.query_by_label("Sound speed c0 (m/s)").is_some() {
        // the Display panel below the fold: fold the materials away
        h.get_by_label("Materials").click();
        h.run_steps(2);
    }
    checkbox(h, name).click();
}

/// The Display panel's checkbox of that label.
fn checkbox<'a>(h: &'a Harness<'static, TanahApp>, name: &'a str) -> egui_kittest::Node<'a> {
    h.get_all_by_role_and_label(egui::accesskit::Role::CheckBox, name)
        .next()
        .unwrap_or_else(|| panic!("a `{name}` box"))
}

/// The Display panel's field menu.
fn field_menu<'a>(h: &'a Harness<'static, TanahApp>) -> egui_kittest::Node<'a> {
    h.get_all_by_role_and_label(egui::accesskit::Role::ComboBox, "Colour by").next().expect("the field menu")
}

/// A case with `[kerr]`: the plate plot draws the Kerr curve beside the SPH one, settlement
/// against time for an impact (the model's closed form from the plate's start), load against
/// settlement (K w / B) for a driven plate.
#[test]
fn the_plate_plot_draws_the_kerr_curve_beside_the_sph_one() {
    let tmp = tempfile::tempdir().unwrap();
    let mut h = harness("impact_kerr", tmp.path(), &["solver.dx=0.1", "plate.start=0.0"]);
    until(&mut h, "the scene is built", |a| a.solver().status().state == RunState::Paused);
    h.get_by_label("Run").click();
    until(&mut h, "some impact history", |a| a.plate_curves().sph.len() > 20);
    h.get_by_label("Pause").click();
    h.run_steps(2);
    let c = h.state().plate_curves();
    assert_eq!(c.title, "Plate: settlement against time (SPH and Kerr)");
    assert!(h.query_by_label(&c.title).is_some(), "the plot's title is shown");
    assert_eq!((c.x_label, c.y_label), ("t (s)", "settlement (mm)"));
    let p = tanah::kerr::Prediction::from_scene(h.state().scene()).unwrap();
    let i = p.impact.unwrap();
    assert!(c.kerr.len() > 100);
    for q in &c.kerr {
        assert!((q[1] - 1e3 * i.settlement(q[0] - p.start)).abs() < 1e-12, "{q:?}");
    }
    let t_last = c.sph.last().unwrap()[0];
    assert!((c.kerr.last().unwrap()[0] - t_last).abs() < 1e-12, "the Kerr curve spans the SPH one");

    let tmp = tempfile::tempdir().unwrap();
    let mut h =
        harness("plate_load", tmp.path(), &["solver.dx=0.2", "plate.start=0.0", "kerr.preset=\"karawang_silt\""]);
    until(&mut h, "the scene is built", |a| a.solver().status().state == RunState::Paused);
    h.get_by_label("Run").click();
    until(&mut h, "some settlement", |a| a.plate_curves().sph.iter().any(|p| p[0] > 5.0));
    h.get_by_label("Pause").click();
    h.run_steps(2);
    let c = h.state().plate_curves();
    assert_eq!(c.title, "Plate: load against settlement (SPH and Kerr)");
    assert!(h.query_by_label(&c.title).is_some());
    let p = tanah::kerr::Prediction::from_scene(h.state().scene()).unwrap();
    let [_, end] = [c.kerr[0], *c.kerr.last().unwrap()];
    // x in mm, y in kPa: kPa = K w / B with w in m
    assert!((end[1] - p.stiffness * 1e-3 * end[0] / p.width / 1e3).abs() < 1e-9 * end[1].abs(), "kPa = K w / B");
}

/// Background pixels enclosed by particles closer than `k` pixels on the left and right and
/// above and below: black cracks between sprites inside the soil.
fn cracks(img: &image::RgbaImage, rect: egui::Rect, k: u32) -> (usize, usize) {
    let bg = |x: u32, y: u32| img.get_pixel(x, y).0[..3].iter().all(|&c| c.abs_diff(24) <= 3);
    let (x0, x1) = (rect.min.x as u32 + k, (rect.max.x as u32).min(img.width()) - k);
    let (y0, y1) = (rect.min.y as u32 + k, (rect.max.y as u32).min(img.height()) - k);
    let (mut holes, mut drawn) = (0, 0);
    for y in y0..y1 {
        for x in x0..x1 {
            if !bg(x, y) {
                drawn += 1;
                continue;
            }
            let hit =
                |dx: i64, dy: i64| (1..=k as i64).any(|s| !bg((x as i64 + s * dx) as u32, (y as i64 + s * dy) as u32));
            if hit(-1, 0) && hit(1, 0) && hit(0, -1) && hit(0, 1) {
                holes += 1;
            }
        }
    }
    (holes, drawn)
}

/// Sprites cover the particle spacing: after the collapse has sheared and turned the column
/// into its run-out, the default sprites leave no black cracks inside the soil, where sprites
/// one spacing wide do (at 0.4 s: 20 crack pixels at 1.6 dx, 49 at 1.45 dx, 274 at 1 dx).
#[test]
fn sprites_cover_the_sheared_soil_without_cracks() {
    let tmp = tempfile::tempdir().unwrap();
    // the run pauses itself at the end time: the same step on every machine, however fast
    let mut h = harness("column_collapse", tmp.path(), &["solver.dx=0.005", "solver.end_time=0.4"]);
    until(&mut h, "the scene is built", |a| a.solver().status().state == RunState::Paused);
    h.get_by_label("Run").click();
    until(&mut h, "the column has collapsed", |a| {
        let s = a.solver().status();
        s.time >= 0.4 && s.state == RunState::Paused
    });
    // this step drawn, its colour range fitted to it alone (held, it would depend on the
    // frames seen while running)
    until(&mut h, "the last step drawn", |a| a.frame().is_some_and(|f| f.step == a.solver().status().step));
    h.state_mut().rescale();
    let rect = h.state().view_rect().unwrap();
    let below_legend = clear_part(&mut h, rect);
    let scale = h.state().view().scale;
    let count = |size: f32, h: &mut Harness<'static, TanahApp>| {
        h.state_mut().set_drawing(size, false, Default::default());
        h.run_steps(2);
        let img = h.render().expect("renders");
        let k = (size * 0.005 * scale).ceil() as u32;
        if let Ok(dir) = std::env::var("TANAH_SCREENSHOT_DIR") {
            img.save(std::path::Path::new(&dir).join(format!("app_sprites_{size}.png"))).unwrap();
        }
        cracks(&img, below_legend, k.max(2))
    };
    let (thin, drawn) = count(1.0, &mut h);
    let (default, _) = count(tanah::app::default_point_size(2), &mut h);
    assert!(drawn > 5000, "particles drawn: {drawn}");
    assert!(thin > 50, "sprites one spacing wide leave cracks in the sheared soil: {thin}");
    // what is left are real openings at the toe, wider than a sprite's overlap
    assert!(
        default * 10 < thin && default * 200 < drawn,
        "{default} crack pixels of {drawn} with the default sprites ({thin} at 1 dx)"
    );
}

/// The kernel-averaged display: every smoothed value is a weighted mean of its neighbours
/// (inside their range), a particle-scale checkerboard laid on the stress is averaged away,
/// walls stay grey.
#[test]
fn smoothed_stresses_are_neighbour_averages() {
    let sim = tanah::case::build(&load("plate_load", &["solver.dx=0.2".into()]).unwrap()).unwrap();
    let tanah::case::AnySimulation::D2(mut s) = sim else { panic!("2D") };
    s.step().unwrap();
    // a checkerboard of +-1 kPa in the mean stress, on the lattice of the initial positions
    let dx = s.settings.dx;
    let parity: Vec<f64> = (0..s.particles.len())
        .map(|i| {
            let x = s.particles.pos0[i];
            if ((x.x / dx).round() + (x.y / dx).round()) as i64 % 2 == 0 { 1.0 } else { -1.0 }
        })
        .collect();
    for (i, sign) in parity.iter().enumerate() {
        if s.particles.kind[i] == Kind::Solid {
            for c in 0..3 {
                s.particles.stress[i][c] += 1e3 * sign;
            }
        }
    }
    let spec = DisplaySpec { colour_walls: false, ..DisplaySpec::plain(Field::Pressure) };
    let (mut raw, mut smooth) = (Vec::new(), Vec::new());
    fill_points(&s, &spec, &mut raw);
    fill_points(&s, &DisplaySpec { smooth: true, ..spec }, &mut smooth);
    let p = &s.particles;
    let support2 = s.grid.support2();
    let near: Vec<Vec<usize>> = (0..p.len())
        .map(|i| {
            (0..p.len())
                .filter(|&j| p.kind[j] == p.kind[i] && (p.pos[i] - p.pos[j]).length_squared() < support2)
                .collect()
        })
        .collect();
    let full = near.iter().map(Vec::len).max().unwrap();
    let (mut board_raw, mut board_smooth, mut interior) = (0.0f64, 0.0f64, 0);
    for i in 0..p.len() {
        if p.kind[i] == Kind::Wall {
            assert_eq!(smooth[i][3], NO_VALUE, "walls stay grey");
            continue;
        }
        let lo = near[i].iter().map(|&j| raw[j][3]).fold(f32::MAX, f32::min);
        let hi = near[i].iter().map(|&j| raw[j][3]).fold(f32::MIN, f32::max);
        let v = smooth[i][3];
        assert!(v >= lo - 1e-3 * hi.abs() && v <= hi + 1e-3 * hi.abs(), "particle {i}: {v} outside {lo} .. {hi}");
        if near[i].len() == full {
            // the checkerboard's amplitude: the parity-weighted mean (the smooth geostatic
            // part cancels between the two colours of the board)
            board_raw += parity[i] * raw[i][3] as f64;
            board_smooth += parity[i] * smooth[i][3] as f64;
            interior += 1;
        }
    }
    assert!(interior > 100, "{interior} particles with full neighbourhoods");
    let (board_raw, board_smooth) = (board_raw / interior as f64, board_smooth / interior as f64);
    assert!((board_raw + 1e3).abs() < 100.0, "the board is in the raw field: {board_raw}");
    // one pass of the kernel average keeps about a tenth of the board (the kernel's response
    // at the lattice's shortest wavelength); at most a fifth is asked
    assert!(board_smooth.abs() < 0.2 * board_raw.abs(), "smoothed board {board_smooth} vs raw {board_raw}");
}

/// A 3D clip hides the half toward the viewer and draws the cut; the view keeps its floor
/// grid and axes (kept as a picture with TANAH_SCREENSHOT_DIR).
#[test]
fn the_3d_clip_shows_the_cut_face() {
    let tmp = tempfile::tempdir().unwrap();
    let mut h = harness("column_collapse_3d", tmp.path(), &["solver.dx=0.025"]);
    until(&mut h, "a first frame", |a| a.frame().is_some_and(|f| !f.points.is_empty()));
    h.run_steps(2);
    let rect = h.state().view_rect().unwrap();
    let below_legend = clear_part(&mut h, rect);
    let before = h.render().unwrap();
    let whole = coloured_pixels(&before, below_legend);
    let size = tanah::app::default_point_size(3);
    h.state_mut().set_drawing(size, false, tanah::app::view::Clip { enabled: true, axis: 1, fraction: 0.5 });
    h.run_steps(2);
    let img = h.render().unwrap();
    let cut = coloured_pixels(&img, below_legend);
    assert!(whole > 2000 && cut > whole / 10, "coloured pixels {whole} whole, {cut} cut");
    let changed = img
        .pixels()
        .zip(before.pixels())
        .filter(|(a, b)| a.0[..3].iter().zip(&b.0[..3]).any(|(x, y)| x.abs_diff(*y) > 30))
        .count();
    assert!(changed > 1000, "the clip changed {changed} pixels");
    if let Ok(dir) = std::env::var("TANAH_SCREENSHOT_DIR") {
        img.save(std::path::Path::new(&dir).join("app_clip.png")).unwrap();
    }
}

/// The docs' pictures of plate_load (its references, the curve and a cohesion edit marked) at
/// 1920x1080 and 1280x800: `TANAH_SCREENSHOT_DIR=docs/images cargo test --release --test app
/// docs_pictures -- --ignored`.
#[test]
#[ignore]
fn docs_pictures_of_plate_load() {
    let Ok(dir) = std::env::var("TANAH_SCREENSHOT_DIR") else { return };
    let tmp = tempfile::tempdir().unwrap();
    for (w, hgt, name) in [(1920.0, 1080.0, "app_plate_load.png"), (1280.0, 800.0, "app_plate_load_1280.png")] {
        let overrides = tanah::app::DEMO_OVERRIDES.map(String::from).to_vec();
        let scene = load("plate_load", &overrides).unwrap();
        let opts = AppOptions {
            out: Some(tmp.path().into()),
            dialogs: false,
            field: Field::PlasticStrain,
            ..AppOptions::default()
        };
        let mut h = Harness::builder()
            .with_size(egui::Vec2::new(w, hgt))
            .wgpu()
            .build_eframe(move |cc| TanahApp::new(cc, opts.settings(), scene, "cases/plate_load.toml".into()));
        h.get_by_label("Run").click();
        let at = |a: &TanahApp, s: f64| a.solver().with_history(|h| h.plate.last().is_some_and(|p| p.settlement > s));
        until_long(&mut h, |a| at(a, 0.25));
        h.get_all_by_label("Cohesion c (kPa)").nth(1).expect("the upper layer's cohesion").set_value_accesskit(3.0);
        until_long(&mut h, |a| at(a, 0.4));
        h.get_by_label("Pause").click();
        h.run_steps(5);
        h.render().unwrap().save(std::path::Path::new(&dir).join(name)).unwrap();
    }
}

fn until_long(h: &mut Harness<'static, TanahApp>, done: impl Fn(&TanahApp) -> bool) {
    let start = Instant::now();
    while !done(h.state()) && start.elapsed() < Duration::from_secs(900) {
        h.step();
        std::thread::sleep(Duration::from_millis(20));
    }
}
