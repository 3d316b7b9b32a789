//! Checkpoint and restart: `tanah run --checkpoint-every T` then `tanah resume DIR` gives
//! bitwise the same snapshots, .pvd and plate.csv as the uninterrupted run, whether the first
//! run ended normally or was killed with SIGKILL, and on any thread count.

use std::path::Path;
use std::process::Command;

fn tanah(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tanah")).args(args).output().expect("the binary runs")
}

fn ok(args: &[&str]) {
    let o = tanah(args);
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
}

/// Every output file of `a` (snapshots, .pvd, plate.csv) is byte for byte in `b`.
fn same_outputs(a: &Path, b: &Path) -> usize {
    let mut n = 0;
    for entry in std::fs::read_dir(a).unwrap().flatten() {
        let name = entry.file_name().to_string_lossy().to_string();
        if name.ends_with(".vtu") || name.ends_with(".pvd") || name == "plate.csv" {
            let (x, y) = (std::fs::read(entry.path()).unwrap(), std::fs::read(b.join(&name)));
            assert!(y.as_ref().is_ok_and(|y| *y == x), "{name} differs after resume");
            n += 1;
        }
    }
    let count = |d: &Path| {
        std::fs::read_dir(d).unwrap().flatten().filter(|e| e.file_name().to_string_lossy().ends_with(".vtu")).count()
    };
    assert_eq!(count(a), count(b), "the same number of snapshots");
    n
}

#[test]
fn a_resumed_run_is_bitwise_the_uninterrupted_run() {
    let tmp = tempfile::tempdir().unwrap();
    // soil + plate, a total-Lagrangian solid, water with porous soil (seepage), soil with
    // hourglass stiffness
    for (case, until, stop, every, set) in [
        ("plate_load", "0.6", "0.35", "0.1", vec!["solver.dx=0.2", "output.interval=0.05"]),
        ("oscillating_plate", "0.06", "0.035", "0.01", vec!["output.interval=0.01"]),
        ("darcy_column", "0.06", "0.03", "0.01", vec!["output.interval=0.01"]),
        // the hourglass displacement is state too
        (
            "cohesive_block",
            "0.3",
            "0.15",
            "0.05",
            vec!["output.interval=0.05", "materials.clay.hourglass_stiffness=0.02"],
        ),
    ] {
        let a = tmp.path().join(format!("{case}_a"));
        let b = tmp.path().join(format!("{case}_b"));
        let sets: Vec<String> = set.iter().flat_map(|s| ["--set".to_string(), s.to_string()]).collect();
        let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
        let mut args = vec!["run", case, "--until", until, "--threads", "2", "--out", a.to_str().unwrap()];
        args.extend(&sets);
        ok(&args);
        let mut args = vec!["run", case, "--until", stop, "--threads", "1", "--checkpoint-every", every];
        args.extend(["--out", b.to_str().unwrap()]);
        args.extend(&sets);
        ok(&args);
        assert!(b.join("checkpoint.bin").is_file());
        ok(&["resume", b.to_str().unwrap(), "--until", until, "--threads", "2"]);
        let n = same_outputs(&a, &b);
        assert!(n >= 4, "{case}: compared {n} files");
    }
}

#[cfg(unix)]
#[test]
fn resume_after_kill_9_is_bitwise_the_uninterrupted_run() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let set = ["--set", "solver.dx=0.1", "--set", "output.interval=0.05"];
    let mut args = vec!["run", "plate_load", "--until", "0.5", "--threads", "1", "--out", a.to_str().unwrap()];
    args.extend(set);
    ok(&args);
    let mut child = Command::new(env!("CARGO_BIN_EXE_tanah"))
        .args(["run", "plate_load", "--until", "0.5", "--threads", "1", "--checkpoint-every", "0.05"])
        .args(["--out", b.to_str().unwrap()])
        .args(set)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // kill it once a checkpoint past the plate's start exists, between two checkpoints
    let started = std::time::Instant::now();
    while !b.join("plate_load_0007.vtu").exists() && started.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(150));
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert!(!b.join("summary.json").exists(), "the run was killed before its end");
    ok(&["resume", b.to_str().unwrap(), "--threads", "2"]);
    same_outputs(&a, &b);
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(b.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"], "completed");
}

#[test]
fn a_missing_damaged_or_foreign_checkpoint_is_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let o = tanah(&["resume", d.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let m = String::from_utf8_lossy(&o.stderr);
    assert!(m.contains("checkpoint.bin") && !m.contains("panicked"), "{m}");
    std::fs::write(d.join("checkpoint.bin"), b"not a checkpoint at all").unwrap();
    let m = String::from_utf8_lossy(&tanah(&["resume", d.to_str().unwrap()]).stderr).to_string();
    assert!(m.contains("not a tanah checkpoint"), "{m}");
    // a real checkpoint cut short
    let run = d.join("run");
    ok(&[
        "run",
        "dam_break",
        "--set",
        "solver.dx=0.1",
        "--until",
        "0.02",
        "--checkpoint-every",
        "0.01",
        "--out",
        run.to_str().unwrap(),
    ]);
    let bytes = std::fs::read(run.join("checkpoint.bin")).unwrap();
    std::fs::write(run.join("checkpoint.bin"), &bytes[..bytes.len() / 2]).unwrap();
    let o = tanah(&["resume", run.to_str().unwrap()]);
    let m = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{m}");
    assert!(m.contains("damaged checkpoint") && !m.contains("panicked"), "{m}");
    let o = tanah(&["run", "dam_break", "--checkpoint-every", "0", "--out", run.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("--checkpoint-every 0: must be"));
}
