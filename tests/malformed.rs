//! The malformed-file corpus: every case in `tests/malformed/` has one defect and must be
//! refused by `tanah run` with exit code 2, a message naming the file and the key (the
//! substring of its first line, `# expect: ...`), no panic and no snapshot written.

use std::path::Path;
use std::process::Command;

/// The substring a file's message must contain, from its first line.
fn expected(text: &str) -> Option<&str> {
    text.lines().next()?.strip_prefix("# expect:").map(str::trim).filter(|s| !s.is_empty())
}

#[test]
fn every_malformed_case_is_refused_with_its_key_named() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<_> = std::fs::read_dir(root.join("tests/malformed"))
        .expect("the corpus folder exists")
        .map(|e| e.expect("a readable entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 100, "the corpus holds {} files, wants at least 100", files.len());
    let tmp = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for path in &files {
        let stem = path.file_stem().unwrap().to_string_lossy().to_string();
        let rel = format!("tests/malformed/{stem}.toml");
        let text = std::fs::read_to_string(path).unwrap();
        let Some(want) = expected(&text) else {
            failures.push(format!("{rel}: no `# expect: ...` first line"));
            continue;
        };
        let out = tmp.path().join(&stem);
        let o = Command::new(env!("CARGO_BIN_EXE_tanah"))
            .current_dir(root)
            .args(["run", &rel, "--until", "0.001", "--out", out.to_str().unwrap()])
            .output()
            .expect("the binary runs");
        let err = String::from_utf8_lossy(&o.stderr);
        let mut wrong = Vec::new();
        if o.status.code() != Some(2) {
            wrong.push(format!("exit code {:?}, wants 2", o.status.code()));
        }
        if err.contains("panicked") {
            wrong.push("panicked".to_string());
        }
        // the loader and the builder (Scene::refusal) both name the file
        if !err.contains(&rel) {
            wrong.push("the file is not named".to_string());
        }
        if !err.contains(want) {
            wrong.push(format!("no `{want}` in the message"));
        }
        let snapshots = std::fs::read_dir(&out)
            .map(|d| d.filter_map(Result::ok).filter(|e| e.path().extension().is_some_and(|x| x == "vtu")).count())
            .unwrap_or(0);
        if snapshots > 0 {
            wrong.push(format!("{snapshots} snapshots written: refused too late"));
        }
        if !wrong.is_empty() {
            failures.push(format!("{rel}: {}\n    stderr: {}", wrong.join("; "), err.trim()));
        }
    }
    assert!(failures.is_empty(), "{} of {} files:\n{}", failures.len(), files.len(), failures.join("\n"));
}
