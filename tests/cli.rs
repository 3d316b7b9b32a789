//! The `tanah` binary as a user runs it.

use std::path::Path;
use std::process::Command;
use tanah::output::{FieldData, read_vtu};

fn tanah(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tanah")).args(args).output().expect("the binary runs")
}

fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json exists");
    serde_json::from_str(&text).expect("summary.json is JSON")
}

#[test]
fn every_built_in_case_runs_and_writes_its_series() {
    let tmp = tempfile::tempdir().unwrap();
    // Short runs at the cases' own resolution (the 3D case coarser to stay quick).
    for (case, until, extra) in [
        ("hydrostatic", "0.02", None),
        ("poiseuille", "0.01", None),
        ("couette", "0.01", None),
        ("dam_break", "0.02", None),
        ("dam_break_3d", "0.02", Some("solver.dx=0.1")),
    ] {
        let out = tmp.path().join(case);
        let out_s = out.to_str().unwrap();
        let mut args = vec!["run", case, "--out", out_s, "--until", until, "--set", "output.interval=0.005"];
        if let Some(e) = extra {
            args.extend(["--set", e]);
        }
        let o = tanah(&args);
        assert!(o.status.success(), "{case}: {}", String::from_utf8_lossy(&o.stderr));
        let s = summary(&out);
        for key in
            ["case", "dimension", "particles", "steps", "simulated_time", "wall_seconds", "particle_steps_per_second"]
        {
            assert!(s.get(key).is_some(), "{case}: summary.json lacks {key}");
        }
        assert_eq!(s["case"], case);
        assert_eq!(s["status"], "completed");
        assert!(["portable", "avx2", "avx512"].contains(&s["simd"].as_str().unwrap()), "{case}: simd {}", s["simd"]);
        assert!(s["simulated_time"].as_f64().unwrap() >= until.parse::<f64>().unwrap());
        let pvd = std::fs::read_to_string(out.join(format!("{case}.pvd"))).unwrap();
        let n = s["snapshots"].as_u64().unwrap() as usize;
        assert!(n >= 2, "{case}: {n} snapshots");
        assert_eq!(pvd.matches("<DataSet").count(), n);
        let last = read_vtu(&out.join(format!("{case}_{:04}.vtu", n - 1))).unwrap();
        assert_eq!(last.positions.len() as u64, s["particles"].as_u64().unwrap());
        assert!(last.fields.iter().any(|f| f.name == "pressure"));
    }
}

#[test]
fn cases_lists_every_built_in_case() {
    let o = tanah(&["cases"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for name in ["hydrostatic", "poiseuille", "couette", "dam_break", "dam_break_3d"] {
        assert!(text.lines().any(|l| l.starts_with(name)), "{name} missing in:\n{text}");
    }
}

#[test]
fn bad_input_gets_a_clear_error_and_exit_code_2() {
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("bad.toml");
    std::fs::write(&bad, "name = \"x\"\ndimension = 2\n[solver]\ndx = -1.0\nend_time = 1.0\n").unwrap();
    let o = tanah(&["run", bad.to_str().unwrap(), "--out", tmp.path().join("o").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.toml") && err.contains("materials"), "{err}");
    let o = tanah(&["run", "dam_break", "--set", "solver.dx=-0.1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("solver.dx"));
    let o = tanah(&["run", "dam_break", "--until", "-1"]);
    assert_eq!(o.status.code(), Some(2));
    let o = tanah(&["validate", "no_such_case"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("poiseuille"));
    // an experiment's geometry cannot be overridden: refused before anything runs
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("v");
    let o = tanah(&[
        "validate",
        "poiseuille",
        "column_collapse",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "regions.0.shape.max=[0.3, 0.1]",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("column_collapse") && err.contains("regions.0.shape.max") && err.contains("solver.*"),
        "{err}"
    );
    assert!(!out.join("validation.json").exists(), "nothing ran");
}

#[test]
fn a_diverging_run_stops_with_step_time_particle_and_keeps_its_snapshots() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("div");
    // A fixed time step far above the stability limit.
    let o = tanah(&[
        "run",
        "dam_break",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "solver.dx=0.05",
        "--set",
        "solver.dt=0.02",
        "--set",
        "output.interval=0.02",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("step") && err.contains("t = ") && err.contains("particle"), "{err}");
    let s = summary(&out);
    assert_eq!(s["status"], "diverged");
    let n = s["snapshots"].as_u64().unwrap();
    assert!(n >= 1);
    for k in 0..n {
        let snap = read_vtu(&out.join(format!("dam_break_{k:04}.vtu"))).expect("earlier snapshots stay readable");
        for f in &snap.fields {
            if let FieldData::Vector(v) = &f.data {
                assert!(v.iter().flatten().all(|x| x.is_finite()), "snapshot {k} holds only good values");
            }
        }
    }
}

/// An earlier run's output directory named like a built-in case (`tanah run dam_break --out
/// dam_break`) does not hide that case when the next run starts in the same directory; a
/// directory that is no case name gets an error that says it is a directory.
#[test]
fn a_directory_named_like_a_built_in_case_does_not_hide_it() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::create_dir(tmp.path().join("couette")).unwrap();
    std::fs::create_dir(tmp.path().join("results")).unwrap();
    let run = |case: &str| {
        Command::new(env!("CARGO_BIN_EXE_tanah"))
            .current_dir(tmp.path())
            .args(["run", case, "--out", "out", "--until", "0.001"])
            .output()
            .expect("the binary runs")
    };
    let o = run("couette");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(summary(&tmp.path().join("out")).get("case").is_some());
    let o = run("results");
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("results") && e.contains("is a directory") && e.contains("couette"), "{e}");
}

/// `tanah bench CASE --passes`: only that scene, with where each run's time went.
#[test]
fn bench_of_one_scene_reports_its_passes() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().to_str().unwrap();
    let o = tanah(&["bench", "embankment", "--passes", "--steps", "1", "--out", out]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("SeepageDrag") && stdout.contains("s/step"), "{stdout}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("bench.json")).unwrap()).unwrap();
    let runs = json["runs"].as_array().unwrap();
    assert!(!runs.is_empty() && runs.iter().all(|r| r["case"] == "embankment"), "only the named scene");
    for r in runs {
        let passes = r["passes"].as_array().unwrap();
        let share: f64 = passes.iter().map(|p| p["share"].as_f64().unwrap()).sum();
        assert!((share - 1.0).abs() < 1e-9, "shares sum to one: {share}");
        assert!(passes.iter().any(|p| p["pass"] == "Porosity" && p["seconds_per_step"].as_f64().unwrap() > 0.0));
        assert!(["portable", "avx2", "avx512"].contains(&r["simd"].as_str().unwrap()), "{}", r["simd"]);
        assert!(r["memory_bytes_per_particle"].as_f64().unwrap() >= 0.0);
    }
    // the work the scene skips, forced back in: idle walls (the tank's far walls get a list
    // then) and the moving-wall pass (its walls stand still); not the fluid or solid passes,
    // which the scene has
    let skipped = json["skipped"].as_array().unwrap();
    let names: Vec<&str> = skipped.iter().map(|k| k["skipped"].as_str().unwrap()).collect();
    assert_eq!(names.len(), 2 * runs.len(), "{names:?}");
    assert!(names.iter().all(|n| ["idle_walls", "move_walls"].contains(n)), "{names:?}");
    for k in skipped {
        assert!(k["assembled"].as_f64().unwrap() > 0.0 && k["forced"].as_f64().unwrap() > 0.0);
        let listed = k["listed"].as_u64().unwrap();
        let own = runs[0]["listed"].as_u64().unwrap();
        if k["skipped"] == "idle_walls" {
            assert!(listed > own && listed == k["particles"].as_u64().unwrap(), "{listed} vs {own}");
        } else {
            assert_eq!(listed, own);
        }
    }
    assert!(stdout.contains("forced back in"), "{stdout}");
    // the scene's own arrays alone are hundreds of bytes per particle (the first run's growth
    // of resident memory; later runs may reuse what the allocator kept)
    let memory = runs[0]["memory_bytes_per_particle"].as_f64().unwrap();
    assert!(!cfg!(target_os = "linux") || memory > 100.0, "memory per particle {memory}");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_tanah"))
        .args(["bench", "embankment", "--steps", "1", "--out", out])
        .env("TANAH_SIMD", "sse9")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("TANAH_SIMD=sse9: allowed are portable, avx2, avx512"));
    let o = tanah(&["bench", "no_such_scene", "--out", out]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a benchmark scene"));
}

/// `tanah bench --precision --quick`: two rungs each of poiseuille and couette; the error
/// falls with refinement at an observed order above 0.8; precision.json has the runs' keys
/// and the orders, precision.csv a line per run, and there is a figure per case.
#[test]
fn bench_precision_quick_shows_the_error_falling() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().to_str().unwrap();
    let o = tanah(&["bench", "--precision", "--quick", "--out", out]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("precision.json")).unwrap()).unwrap();
    let runs = json["runs"].as_array().unwrap();
    for case in ["poiseuille", "couette"] {
        let mine: Vec<&serde_json::Value> = runs.iter().filter(|r| r["case"] == case).collect();
        assert_eq!(mine.len(), 2, "{case}: two rungs");
        for r in &mine {
            for key in ["case", "dx", "kernel", "scheme", "error", "wall_seconds", "particles", "steps"] {
                assert!(r.get(key).is_some(), "{case}: a run lacks {key}");
            }
            assert!(r["steps"].as_u64().unwrap() > 0 && r["particles"].as_u64().unwrap() > 0);
        }
        let mut rungs: Vec<(f64, f64)> =
            mine.iter().map(|r| (r["dx"].as_f64().unwrap(), r["error"].as_f64().unwrap())).collect();
        rungs.sort_by(|a, b| a.0.total_cmp(&b.0));
        assert!(rungs[0].1 < rungs[1].1, "{case}: the finer rung has the smaller error: {rungs:?}");
        let order = json["orders"].as_array().unwrap().iter().find(|o| o["case"] == case).expect("an order");
        let p = order["order"].as_f64().unwrap();
        let want = (rungs[1].1 / rungs[0].1).ln() / (rungs[1].0 / rungs[0].0).ln();
        assert!((p - want).abs() < 1e-9 && p > 0.8, "{case}: order {p} (two rungs: {want})");
        assert!(tmp.path().join(format!("precision_{case}.png")).exists(), "{case}: its figure");
    }
    let csv = std::fs::read_to_string(tmp.path().join("precision.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + runs.len());
    let o = tanah(&["bench", "--precision", "--quick", "no_such_case", "--out", out]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no precision ladder"));
    let o = tanah(&["bench", "--quick", "--out", out]);
    assert!(!o.status.success(), "--quick needs --precision");
}

/// An output interval of 0 ("only the first and the last snapshot") or one far below the
/// time step must not hang the plate log or the series writer.
#[test]
fn zero_and_tiny_output_intervals_do_not_hang() {
    let tmp = tempfile::tempdir().unwrap();
    for (k, set) in ["output.interval=0", "plate.log_interval=1e-300"].iter().enumerate() {
        let out = tmp.path().join(format!("r{k}"));
        let o = tanah(&[
            "run",
            "plate_load",
            "--until",
            "0.01",
            "--set",
            "solver.dx=0.2",
            "--set",
            set,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{set}: {}", String::from_utf8_lossy(&o.stderr));
        let s = summary(&out);
        assert_eq!(s["status"], "completed", "{set}");
        let rows = std::fs::read_to_string(out.join("plate.csv")).unwrap().lines().count();
        assert!(rows >= 3, "{set}: the plate log has its rows ({rows})");
    }
}

/// What cannot run is refused before it starts, with the key and the number named.
#[test]
fn what_cannot_run_is_refused_up_front() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let out = out.to_str().unwrap();
    let err = |args: &[&str]| {
        let started = std::time::Instant::now();
        let o = tanah(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
        assert!(started.elapsed().as_secs() < 20, "{args:?} refused at once");
        String::from_utf8_lossy(&o.stderr).to_string()
    };
    // 2e8 particles: refused from the shapes' volumes, before any allocation
    let m = err(&["run", "dam_break", "--set", "solver.dx=1e-4", "--out", out]);
    assert!(m.contains("solver.dx = 0.0001") && m.contains("particles") && m.contains("GB"), "{m}");
    let m = err(&["run", "dam_break", "--max-particles", "100", "--out", out]);
    assert!(m.contains("--max-particles"), "{m}");
    // a step far below any useful one
    let m = err(&["run", "dam_break", "--set", "solver.dt=1e-300", "--out", out]);
    assert!(m.contains("solver.dt") && m.contains("steps"), "{m}");
    // the stiffest and lightest solid the loader allows (E = 1e13 Pa, 0.1 kg/m³): c = 1e7 m/s
    let m = err(&[
        "run",
        "cohesive_block",
        "--set",
        "materials.clay.young_modulus=1e13",
        "--set",
        "materials.clay.density=0.1",
        "--out",
        out,
    ]);
    assert!(m.contains("stability limit") && m.contains("1e9"), "{m}");
    // beyond the allowed magnitudes: refused by the loader, naming the key and the range
    let m = err(&["run", "cohesive_block", "--set", "materials.clay.young_modulus=1e300", "--out", out]);
    assert!(m.contains("materials.clay.young_modulus") && m.contains("[1, 1e13] Pa"), "{m}");
    // a case file that is a device
    #[cfg(unix)]
    {
        let link = tmp.path().join("zero.toml");
        std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
        let m = err(&["run", link.to_str().unwrap(), "--out", out]);
        assert!(m.contains("not a regular file"), "{m}");
    }
    // more threads than cores: a note, and the cores
    let o = tanah(&["run", "dam_break", "--until", "0.001", "--threads", "100000", "--out", out]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--threads 100000: this machine has"));
    assert!(summary(Path::new(out))["threads"].as_u64().unwrap() <= 1024);
}

/// `tanah presets | head -1`: a closed output pipe is ignored quietly (no panic), and the exit
/// code is the command's own, whenever the reader closed it (here before the first line).
#[test]
fn a_closed_output_pipe_ends_quietly() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let run = ["run", "dam_break", "--set", "solver.dx=0.1", "--until", "0.001", "--out", out.to_str().unwrap()];
    for args in [&["presets"][..], &["cases"], &["--help"], &run] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_tanah"))
            .args(args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // the reader is dropped at once: the pipe is closed before the program writes
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!stderr.contains("panicked") && !stderr.contains("Broken pipe"), "{args:?}: {stderr}");
        assert_eq!(o.status.code(), Some(0), "{args:?}: {stderr}");
    }
    assert_eq!(summary(&out)["status"], "completed");
}

/// Negative numbers reach the program's own checks (not clap's "unexpected argument").
#[test]
fn negative_numbers_get_the_programs_own_message() {
    let o = tanah(&["run", "dam_break", "--until", "-1"]);
    assert_eq!(o.status.code(), Some(2));
    let m = String::from_utf8_lossy(&o.stderr);
    assert!(m.contains("--until -1: must be") && !m.contains("unexpected argument"), "{m}");
    let o = tanah(&["run", "dam_break", "--threads", "-1"]);
    assert_eq!(o.status.code(), Some(2));
    let m = String::from_utf8_lossy(&o.stderr);
    assert!(m.contains("--threads") && m.contains("-1") && !m.contains("unexpected argument"), "{m}");
    assert!(m.contains("must be a whole number of threads >= 1"), "{m}");
    let o = tanah(&["resume", "nowhere", "--threads", "0"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("0: must be a whole number of threads >= 1"));
    let o = tanah(&["bench", "--steps", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--steps 0: must be at least 1"));
}

/// Ctrl-C (a real SIGINT) stops a run at the next step with a complete, labelled output folder.
#[cfg(unix)]
#[test]
fn sigint_leaves_a_complete_labelled_output_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let child = Command::new(env!("CARGO_BIN_EXE_tanah"))
        .args(["run", "plate_load", "--threads", "1", "--out", out.to_str().unwrap()])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // wait until the run is under way (its plate log has rows beyond the first)
    let started = std::time::Instant::now();
    loop {
        let rows = std::fs::read_to_string(out.join("plate.csv")).map(|t| t.lines().count()).unwrap_or(0);
        if rows >= 2 || started.elapsed().as_secs() > 60 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    let kill = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("interrupted") && stderr.contains(out.to_str().unwrap()), "{stderr}");
    let s = summary(&out);
    assert_eq!(s["status"], "interrupted");
    let t = s["simulated_time"].as_f64().unwrap();
    assert!(t > 0.0 && t < 1.0, "stopped early: t = {t}");
    // the final snapshot is the stopping time's, and the plate log ends in whole rows
    let n = s["snapshots"].as_u64().unwrap() as usize;
    let pvd = std::fs::read_to_string(out.join("plate_load.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), n);
    let csv = std::fs::read_to_string(out.join("plate.csv")).unwrap();
    assert!(csv.ends_with('\n'));
    let last: Vec<f64> = csv.lines().last().unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    assert!(last.len() >= 4 && (last[0] - t).abs() < 1e-9 * t.max(1.0) + 1e-6, "last row at the stop: {last:?} vs {t}");
}

/// A second run into the same --out leaves only its own series (the earlier run's numbered
/// snapshots and temporaries go; other files stay).
#[test]
fn a_reused_output_folder_holds_only_the_new_series() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = out.to_str().unwrap();
    let first = tanah(&["run", "dam_break", "--until", "0.02", "--set", "output.interval=0.004", "--out", o]);
    assert!(first.status.success());
    assert!(summary(&out)["snapshots"].as_u64().unwrap() >= 5);
    std::fs::write(out.join(".dam_break_0042.vtu.tmp"), b"stale").unwrap();
    std::fs::write(out.join("notes.txt"), b"mine").unwrap();
    let second = tanah(&["run", "dam_break", "--until", "0.01", "--set", "output.interval=0", "--out", o]);
    assert!(second.status.success());
    let n = summary(&out)["snapshots"].as_u64().unwrap() as usize;
    let mut vtu: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|f| f.ends_with(".vtu") || f.ends_with(".tmp"))
        .collect();
    vtu.sort();
    assert_eq!(vtu.len(), n, "only the new run's snapshots: {vtu:?}");
    assert!(out.join("notes.txt").exists(), "other files stay");
}

/// A plate that reaches `plate.max_settlement` ends the run before its end time, and the
/// summary says so (a `completed` run whose `simulated_time` is not the end time).
#[test]
fn a_run_ended_by_the_plates_max_settlement_says_so() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("f");
    let o = tanah(&[
        "run",
        "footing_prandtl",
        "--set",
        "solver.dx=0.1",
        "--set",
        "plate.max_settlement=0.002",
        "--until",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&out);
    let t = s["simulated_time"].as_f64().unwrap();
    assert_eq!(s["status"], "completed", "{s}");
    assert!(t < 0.5, "{s}");
    assert!(s["message"].as_str().is_some_and(|m| m.contains("plate.max_settlement")), "{s}");
}
