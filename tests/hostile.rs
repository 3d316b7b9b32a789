//! Hostile use of the command line, the output folder and checkpoints: nothing a run wrote is
//! lost, no result is silently wrong, every refusal is clear, nothing panics or hangs.

use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn tanah(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tanah")).args(args).output().expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn ok(args: &[&str]) {
    let o = tanah(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
}

fn refused(args: &[&str], want: &str) -> String {
    let o = tanah(args);
    let m = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {m}");
    assert!(m.contains(want) && !m.contains("panicked"), "{args:?}: wants `{want}` in: {m}");
    m
}

/// Every file of a folder with its bytes.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| (e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).unwrap()))
        .collect();
    v.sort();
    v
}

/// A short dam break with checkpoints every 0.01 s into `out`.
fn dam_break_with_checkpoints(out: &Path, until: &str) {
    ok(&[
        "run",
        "dam_break",
        "--set",
        "solver.dx=0.1",
        "--set",
        "output.interval=0.01",
        "--until",
        until,
        "--checkpoint-every",
        "0.01",
        "--out",
        out.to_str().unwrap(),
    ]);
}

#[test]
fn resume_until_before_the_checkpoint_is_refused_and_deletes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    dam_break_with_checkpoints(&out, "0.035");
    let before = files(&out);
    let m = refused(&["resume", out.to_str().unwrap(), "--until", "0.005"], "nothing to resume");
    assert!(m.contains("nothing changed"), "{m}");
    assert_eq!(files(&out), before, "a refused resume changes no file");
}

#[test]
fn a_checkpoint_resumes_only_in_the_folder_of_its_run() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    dam_break_with_checkpoints(&a, "0.035");
    ok(&["run", "plate_load", "--set", "solver.dx=0.2", "--until", "0.02", "--out", b.to_str().unwrap()]);
    std::fs::copy(a.join("checkpoint.bin"), b.join("checkpoint.bin")).unwrap();
    let before = files(&b);
    refused(&["resume", b.to_str().unwrap(), "--until", "0.05"], "only in the folder of the run that wrote it");
    assert_eq!(files(&b), before, "B's files are untouched");
    // a later run into A's folder replaces A's files: A's checkpoint no longer resumes there
    ok(&["run", "dam_break", "--set", "solver.dx=0.1", "--until", "0.01", "--out", a.to_str().unwrap()]);
    refused(&["resume", a.to_str().unwrap(), "--until", "0.05"], "written by another run");
}

#[test]
fn a_damaged_checkpoint_is_refused_wherever_the_damage_is() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    dam_break_with_checkpoints(&out, "0.035");
    let good = std::fs::read(out.join("checkpoint.bin")).unwrap();
    for k in 1..10 {
        let mut bad = good.clone();
        let at = 12 + (bad.len() - 13) * k / 10;
        bad[at] ^= 1 << (k % 8);
        std::fs::write(out.join("checkpoint.bin"), &bad).unwrap();
        refused(&["resume", out.to_str().unwrap(), "--until", "0.05"], "damaged checkpoint");
    }
}

/// A run that takes a while (seconds), writing into `out`.
fn long_run(out: &Path) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_tanah"))
        .args(["run", "plate_load", "--threads", "1", "--set", "solver.dx=0.1", "--out", out.to_str().unwrap()])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

fn wait_for(path: &Path) {
    let started = Instant::now();
    while !path.exists() && started.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(200));
}

#[cfg(unix)]
#[test]
fn a_second_run_into_a_busy_folder_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut first = long_run(&out);
    wait_for(&out.join("plate.csv"));
    let m = refused(
        &["run", "dam_break", "--set", "solver.dx=0.1", "--until", "0.01", "--out", out.to_str().unwrap()],
        "another tanah run",
    );
    assert!(m.contains("--out"), "{m}");
    first.kill().unwrap();
    first.wait().unwrap();
    assert!(!out.join("dam_break.pvd").exists(), "the refused run wrote nothing");
}

#[cfg(unix)]
#[test]
fn sighup_ends_a_run_like_sigint() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let child = long_run(&out);
    wait_for(&out.join("plate.csv"));
    assert!(Command::new("kill").args(["-HUP", &child.id().to_string()]).status().unwrap().success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"], "interrupted");
    assert!(s["message"].as_str().unwrap().contains("SIGHUP"), "{s}");
    assert!(s["snapshots"].as_u64().unwrap() >= 2, "a final snapshot: {s}");
}

#[test]
fn the_last_step_ends_at_the_end_time_and_the_plate_log_has_no_double_row() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    ok(&["run", "plate_load", "--set", "solver.dx=0.2", "--until", "0.0234", "--out", out.to_str().unwrap()]);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["simulated_time"].as_f64(), Some(0.0234));
    let csv = std::fs::read_to_string(out.join("plate.csv")).unwrap();
    let times: Vec<&str> = csv.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    assert!(times.windows(2).all(|w| w[0] != w[1]), "a row twice: {times:?}");
    assert_eq!(times.last().copied(), Some("2.340000e-2"));
}

#[test]
fn a_run_shorter_than_the_monitor_interval_is_checked_at_its_end() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    // water started at Mach 0.5: the monitor's sound-speed warning, within a few steps
    let sets = ["solver.dx=0.1", "materials.water.sound_speed=10", "regions.0.velocity=[5.0, 0.0]"];
    let mut args = vec!["run", "dam_break", "--until", "0.002", "--out", out.to_str().unwrap()];
    args.extend(sets.iter().flat_map(|s| ["--set", s]));
    let o = tanah(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(s["steps"].as_u64().unwrap() < 20, "{s}");
    assert!(!s["warnings"].as_array().unwrap().is_empty(), "no warning: {s}");
    assert!(stderr(&o).contains("warning: "), "{}", stderr(&o));
}

#[test]
fn kerr_refuses_inputs_out_of_range_with_the_range() {
    let p = ["kerr", "--preset", "aceh_gravelly_silt"];
    let with = |extra: &[&'static str]| [&p[..], extra].concat();
    refused(&with(&["--width", "1e300"]), "--width 1e300: must be in (0, 1000]");
    refused(&with(&["--width", "1", "--mass", "1e300", "--speed", "1"]), "--mass 1e300: must be in (0, 1e9]");
    refused(&with(&["--width", "1", "--mass", "1000", "--speed", "1e300"]), "--speed 1e300: must be in [0, 1000]");
    refused(&with(&["--width", "1", "--load", "1e300"]), "--load 1e300");
    let o = tanah(&with(&["--width", "1000", "--mass", "1e9", "--speed", "1000", "--json"]));
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in ["stiffness", "static_settlement", "w_max", "f_max", "contact_time"] {
        assert!(j[key].as_f64().is_some_and(f64::is_finite), "{key}: {j}");
    }
}

#[test]
fn stability_refuses_an_end_time_that_cannot_judge_stability() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("st");
    let base = ["stability", "dam_break", "--set", "solver.dx=0.1", "--out", out.to_str().unwrap(), "--until"];
    let m = refused(&[&base[..], &["1e-300"]].concat(), "too short to judge stability");
    assert!(m.contains("at least 40 steps") && m.contains("--until 0.0"), "{m}");
    let started = Instant::now();
    let m = refused(&[&base[..], &["1e300"]].concat(), "--until 1e300");
    assert!(started.elapsed() < Duration::from_secs(10) && m.len() < 300, "{m}");
    assert!(!out.join("stability.json").exists());
}

#[test]
fn a_million_regions_are_refused_at_once() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("many.toml");
    let mut text = String::from(
        "name = \"many\"\ndimension = 2\n[solver]\ndx = 0.1\nend_time = 0.1\n[materials.w]\ntype = \"fluid\"\n\
         density = 1000.0\nsound_speed = 20.0\n",
    );
    for _ in 0..1_000_000 {
        text.push_str("[[regions]]\nmaterial=\"w\"\nshape={type=\"box\",min=[0,0],max=[1,1]}\n");
    }
    std::fs::write(&path, text).unwrap();
    let started = Instant::now();
    refused(&["run", path.to_str().unwrap(), "--out", tmp.path().join("o").to_str().unwrap()], "at most");
    assert!(started.elapsed() < Duration::from_secs(5), "took {:?}", started.elapsed());
}

#[cfg(target_os = "linux")]
#[test]
fn output_that_cannot_be_written_exits_2_without_a_panic() {
    let full = || std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
    for args in [&["cases"][..], &["presets"], &["kerr", "--preset", "aceh_gravelly_silt", "--width", "1"]] {
        let o = Command::new(env!("CARGO_BIN_EXE_tanah")).args(args).stdout(full()).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked") && stderr(&o).contains("cannot write to stdout"), "{}", stderr(&o));
    }
    // stderr full: a refused run still exits 2 (not 101)
    let o = Command::new(env!("CARGO_BIN_EXE_tanah")).args(["run", "no_such_case"]).stderr(full()).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn messages_are_short_and_bad_input_exits_2() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("o");
    let o = out.to_str().unwrap();
    let m = refused(&["run", "dam_break", "--until", "1e300", "--out", o], "--until 1e300");
    assert!(m.len() < 200, "{m}");
    refused(&["validate", "poiseuille", "--set", "solver.dx=nan", "--out", o], "solver.dx");
    refused(&["validate", "terzaghi", "--set", "solver.end_time=0.01", "--out", o], "at least three");
    // a geometry the dam break's reference cannot use is bad input, not a failed bound
    refused(&["validate", "dam_break", "--set", "regions.0.shape.max=[1.0,1.5]", "--out", o], "n^2 = 2");
    refused(&["run", "dam_break", "--set", "regions.-1.x=1", "--out", o], "`-1` is not an index of `regions`");
    refused(&["run", "/dev/zero", "--out", o], "is not a regular file");
    #[cfg(unix)]
    {
        let fifo = tmp.path().join("fifo");
        assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
        refused(&["run", fifo.to_str().unwrap(), "--out", o], "is not a regular file");
    }
    // an OS error is said once
    let m = refused(&["run", "dam_break", "--until", "0.001", "--out", "/proc/no/such"], "No such file");
    assert_eq!(m.matches("os error").count(), 1, "{m}");
}

/// A position a hair below a periodic edge wraps into the period, not onto its far edge.
#[test]
fn a_position_just_below_a_periodic_edge_wraps_inside_the_period() {
    use tanah::solver::core::neighbours::Grid;
    let g = Grid::new(2, [0.0, -0.2, 0.0], [0.4, 1.6, 0.0], [true, false, false], 0.13);
    let mut x = glam::DVec2::new(-1e-18, 1.0);
    g.wrap(&mut x);
    assert!(x.x >= 0.0 && x.x < 0.4, "{}", x.x);
}

/// Copies the files of `from` (a run's output folder) into a new folder `to`.
fn copy_folder(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}

/// A footing run to 0.3 s with checkpoints every 0.1 s: its last checkpoint is at 0.2 s, and
/// the snapshot of 0.3 s and plate.csv's last rows come after it.
fn footing_with_checkpoints(out: &Path) {
    ok(&[
        "run",
        "footing_prandtl",
        "--set",
        "solver.dx=0.1",
        "--until",
        "0.3",
        "--threads",
        "1",
        "--checkpoint-every",
        "0.1",
        "--out",
        out.to_str().unwrap(),
    ]);
}

#[test]
fn a_damaged_plate_log_is_refused_before_any_file_changes() {
    let tmp = tempfile::tempdir().unwrap();
    let good = tmp.path().join("good");
    footing_with_checkpoints(&good);
    assert!(good.join("footing_prandtl_0003.vtu").is_file(), "a snapshot after the checkpoint");
    let csv = std::fs::read(good.join("plate.csv")).unwrap();
    for (how, damage) in [("deleted", None), ("emptied", Some(&csv[..0])), ("shortened", Some(&csv[..csv.len() / 4]))] {
        let dir = tmp.path().join(how);
        copy_folder(&good, &dir);
        match damage {
            None => std::fs::remove_file(dir.join("plate.csv")).unwrap(),
            Some(bytes) => std::fs::write(dir.join("plate.csv"), bytes).unwrap(),
        }
        let before = files(&dir);
        refused(&["resume", dir.to_str().unwrap(), "--until", "0.5", "--threads", "1"], "plate.csv");
        assert!(files(&dir) == before, "{how}: the refused resume changed the folder");
    }
    // reservoir.csv likewise, and a .pvd that is a directory
    let tank = tmp.path().join("tank");
    let o = tank.to_str().unwrap();
    ok(&[
        "run",
        "tank_fill",
        "--until",
        "0.6",
        "--checkpoint-every",
        "0.5",
        "--set",
        "output.interval=0.2",
        "--out",
        o,
    ]);
    assert!(tank.join("tank_fill_0003.vtu").is_file(), "a snapshot after the checkpoint");
    let csv = std::fs::read(tank.join("reservoir.csv")).unwrap();
    std::fs::write(tank.join("reservoir.csv"), &csv[..csv.len() / 4]).unwrap();
    let before = files(&tank);
    refused(&["resume", o, "--until", "1", "--threads", "1"], "reservoir.csv");
    assert!(files(&tank) == before, "reservoir.csv: the refused resume changed the folder");
    std::fs::write(tank.join("reservoir.csv"), &csv).unwrap();
    std::fs::remove_file(tank.join("tank_fill.pvd")).unwrap();
    std::fs::create_dir(tank.join("tank_fill.pvd")).unwrap();
    let before = files_but(&tank, "tank_fill.pvd");
    refused(&["resume", o, "--until", "1", "--threads", "1"], "tank_fill.pvd: is not a regular file");
    assert!(files_but(&tank, "tank_fill.pvd") == before, ".pvd: the refused resume changed the folder");
}

/// Waits at most `limit` for a child; kills it and fails if it is still running.
fn wait_at_most(mut child: std::process::Child, limit: Duration) -> Output {
    let started = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > limit {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

#[cfg(unix)]
#[test]
fn a_checkpoint_that_is_a_pipe_is_refused_without_waiting_on_it() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    dam_break_with_checkpoints(&out, "0.035");
    let checkpoint = out.join("checkpoint.bin");
    std::fs::remove_file(&checkpoint).unwrap();
    assert!(Command::new("mkfifo").arg(&checkpoint).status().unwrap().success());
    let before = files_but(&out, "checkpoint.bin");
    let child = Command::new(env!("CARGO_BIN_EXE_tanah"))
        .args(["resume", out.to_str().unwrap(), "--until", "0.05"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let o = wait_at_most(child, Duration::from_secs(30));
    let m = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{m}");
    assert!(m.contains("checkpoint.bin") && m.contains("not a regular file"), "{m}");
    assert!(files_but(&out, "checkpoint.bin") == before, "the refused resume changed the folder");
}

/// Every file of a folder with its bytes, but the one named.
fn files_but(dir: &Path, name: &str) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name() != name)
        .map(|e| (e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).unwrap()))
        .collect();
    v.sort();
    v
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// A resumed run's particle-steps per second count the steps it computed, not those before
/// its checkpoint: particles x (steps - the checkpoint's) / its own wall time.
#[test]
fn a_resumed_run_reports_the_rate_of_its_own_steps() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    dam_break_with_checkpoints(&out, "0.035");
    let (_, body) = tanah::output::checkpoint::read_header(&out).unwrap();
    let (_, state) = tanah::output::checkpoint::read_body::<glam::DVec2>(&out, &body).unwrap();
    ok(&["resume", out.to_str().unwrap(), "--until", "0.06", "--threads", "1"]);
    let s = summary(&out);
    let (n, steps) = (s["particles"].as_f64().unwrap(), s["steps"].as_f64().unwrap());
    let (wall, rate) = (s["wall_seconds"].as_f64().unwrap(), s["particle_steps_per_second"].as_f64().unwrap());
    let own = steps - state.step as f64;
    assert!(state.step > 0 && own > 0.0, "{s}");
    assert!((rate * wall / n - own).abs() < 1e-6 * own, "{} steps from the rate, {own} computed: {s}", rate * wall / n);
}

/// A run or resume holding the folder's lock removes the checkpoint temporaries that killed
/// processes left (the pid in their name is no process), and no other file.
#[cfg(unix)]
#[test]
fn a_killed_writers_checkpoint_temporary_is_removed_by_the_next_resume() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    dam_break_with_checkpoints(&out, "0.035");
    // 4194304 is the largest pid Linux gives (pid_max), so no process has a pid above it
    let dead = out.join(".checkpoint.bin.999999999.tmp");
    let alive = out.join(format!(".checkpoint.bin.{}.tmp", std::process::id()));
    let other = out.join(".notes.999999999.tmp");
    for f in [&dead, &alive, &other] {
        std::fs::write(f, b"partial").unwrap();
    }
    ok(&["resume", out.to_str().unwrap(), "--until", "0.05", "--threads", "1"]);
    assert!(!dead.exists(), "the dead process's temporary stays");
    assert!(alive.exists() && other.exists(), "a live process's temporary and other files stay");
}

#[cfg(target_os = "linux")]
#[test]
fn help_and_version_on_a_full_device_exit_2() {
    let full = || std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
    for args in [&["--help"][..], &["--version"], &["run", "--help"], &["help", "run"]] {
        let o = Command::new(env!("CARGO_BIN_EXE_tanah")).args(args).stdout(full()).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("cannot write to stdout"), "{args:?}: {}", stderr(&o));
    }
    let o = tanah(&["--version"]);
    assert!(o.status.success() && String::from_utf8_lossy(&o.stdout).starts_with("tanah "), "{o:?}");
    let o = tanah(&["help", "run"]);
    assert!(o.status.success() && String::from_utf8_lossy(&o.stdout).contains("--checkpoint-every"), "{o:?}");
}

/// A case path that is no UTF-8 (a Linux file name may be any bytes) is a path like any
/// other: it runs, and a missing one is named (lossily) as missing.
#[cfg(unix)]
#[test]
fn a_case_path_that_is_not_utf8_is_a_path() {
    use std::os::unix::ffi::OsStrExt;
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join(std::ffi::OsStr::from_bytes(b"case_\xff.toml"));
    std::fs::write(&case, tanah::case::builtin::get("dam_break").unwrap().text).unwrap();
    let out = tmp.path().join("out");
    let run = |case: &Path| {
        Command::new(env!("CARGO_BIN_EXE_tanah"))
            .arg("run")
            .arg(case)
            .args(["--set", "solver.dx=0.1", "--until", "0.001", "--out", out.to_str().unwrap()])
            .output()
            .unwrap()
    };
    let o = run(&case);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(summary(&out)["status"], "completed");
    let o = run(&tmp.path().join(std::ffi::OsStr::from_bytes(b"gone_\xff.toml")));
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("gone_\u{fffd}.toml") && stderr(&o).contains("cannot read the file"), "{}", stderr(&o));
}

#[test]
fn kerr_prints_its_inputs_short() {
    let o =
        tanah(&["kerr", "--preset", "aceh_gravelly_silt", "--width", "1e-300", "--mass", "1e-300", "--speed", "0.1"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(text.contains("width B = 1e-300 m") && text.contains("mass 1e-300 kg/m at 0.1 m/s"), "{text}");
    assert!(text.lines().all(|l| l.len() < 300), "{text}");
    let o = tanah(&["kerr", "--preset", "aceh_gravelly_silt", "--width", "1", "--load", "1e-300"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("load 1e-300 N/m"), "{o:?}");
}

#[test]
fn checkpoint_every_has_the_range_of_until() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("o");
    let o = out.to_str().unwrap();
    let m = refused(
        &["run", "dam_break", "--set", "solver.dx=0.1", "--until", "0.01", "--checkpoint-every", "1e300", "--out", o],
        "1e300",
    );
    assert!(m.contains("--checkpoint-every 1e300: must be in (0, 10000000]"), "{m}");
    assert!(!out.exists(), "nothing written");
}
