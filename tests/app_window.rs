//! The release binary in a real window: under Xvfb (a virtual X server; the wgpu renderer runs
//! on lavapipe), `tanah app` opens, runs, saves its own screenshot, and the X server's picture
//! of the screen shows the particles too (so the window really presents, not only renders).
//! scripts/test.sh installs Xvfb, ImageMagick and lavapipe.
#![cfg(feature = "app")]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

struct Kill(Child);

impl Drop for Kill {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn on_path(tool: &str) -> bool {
    std::env::var_os("PATH").is_some_and(|p| std::env::split_paths(&p).any(|d| d.join(tool).is_file()))
}

/// Starts Xvfb on a free display number.
fn xvfb() -> (Kill, String) {
    assert!(on_path("Xvfb"), "Xvfb is missing: scripts/test.sh installs it (apt-get install xvfb)");
    for n in 90..140 {
        let socket = PathBuf::from(format!("/tmp/.X11-unix/X{n}"));
        if socket.exists() || Path::new(&format!("/tmp/.X{n}-lock")).exists() {
            continue;
        }
        let child = Command::new("Xvfb")
            .args([format!(":{n}").as_str(), "-screen", "0", "1280x800x24", "-nolisten", "tcp"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("Xvfb starts");
        let guard = Kill(child);
        let start = Instant::now();
        while start.elapsed() < Duration::from_secs(10) {
            if socket.exists() {
                return (guard, format!(":{n}"));
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }
    panic!("no Xvfb display could be started");
}

/// Clearly coloured (not grey) pixels of an image.
fn coloured(path: &Path) -> (usize, u32, u32) {
    let img = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgba8();
    let n = img
        .pixels()
        .filter(|p| {
            let c = &p.0[..3];
            c.iter().max().unwrap() - c.iter().min().unwrap() > 60
        })
        .count();
    (n, img.width(), img.height())
}

#[test]
fn the_release_binary_opens_a_window_that_shows_particles() {
    let (_x, display) = xvfb();
    let tmp = tempfile::tempdir().unwrap();
    let own = tmp.path().join("app.png");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_tanah"));
    cmd.args(["app", "column_collapse", "--run", "--size", "1200x760", "--exit-after", "120"])
        .arg("--screenshot")
        .arg(&own)
        .args(["--screenshot-delay", "3", "--out"])
        .arg(tmp.path())
        .env("DISPLAY", &display)
        .env_remove("WAYLAND_DISPLAY")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let app = Kill(cmd.spawn().expect("the binary starts"));
    let start = Instant::now();
    while !own.exists() {
        if start.elapsed() > Duration::from_secs(100) {
            drop(app);
            panic!("no screenshot from the app after 100 s");
        }
        std::thread::sleep(Duration::from_millis(200));
    }
    std::thread::sleep(Duration::from_millis(500));
    // the X server's own picture of the screen, while the app is still open
    let screen = tmp.path().join("screen.png");
    let st = Command::new("import").args(["-display", &display, "-window", "root"]).arg(&screen).status();
    assert!(st.is_ok_and(|s| s.success()), "ImageMagick `import` takes a screenshot of the X display");
    drop(app);

    let (n_own, w, h) = coloured(&own);
    assert!(w >= 1000 && h >= 600, "app screenshot is {w}x{h}");
    assert!(n_own > 5000, "the app's screenshot shows only {n_own} coloured pixels");
    let (n_screen, ..) = coloured(&screen);
    assert!(n_screen > 5000, "the X screen shows only {n_screen} coloured pixels: the window did not present");
    if let Ok(dir) = std::env::var("TANAH_SCREENSHOT_DIR") {
        let _ = std::fs::copy(&own, Path::new(&dir).join("app_window.png"));
    }
}
