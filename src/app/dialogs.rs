//! File dialogs (rfd, each on its own worker thread so the UI never freezes) and screenshots.
//! Without a dialog service (no desktop portal, no zenity) files go to the output folder and
//! the message says where.

use super::solver_thread::Command;
use eframe::egui;
use std::path::{Path, PathBuf};
use std::sync::mpsc::Sender;

/// Results of worker threads (file dialogs, screenshots) for the UI.
pub(super) enum UiEvent {
    /// A case file was picked (None: cancelled).
    Opened(Option<PathBuf>),
    /// A screenshot was written (or failed).
    Screenshot(Result<PathBuf, String>),
}

/// Can rfd show a dialog here? It needs the desktop portal (over D-Bus) or zenity.
pub fn available() -> bool {
    if std::env::var_os("DBUS_SESSION_BUS_ADDRESS").is_some() {
        return true;
    }
    std::env::var_os("PATH").is_some_and(|paths| std::env::split_paths(&paths).any(|d| d.join("zenity").is_file()))
}

/// Asks for a case file; the answer arrives as [`UiEvent::Opened`].
pub(super) fn open_case(events: Sender<UiEvent>, ctx: egui::Context) {
    std::thread::spawn(move || {
        let picked = rfd::FileDialog::new().set_title("Open a tanah case").add_filter("case", &["toml"]).pick_file();
        let _ = events.send(UiEvent::Opened(picked));
        ctx.request_repaint();
    });
}

/// Asks where to save a snapshot (starting in `dir` with `name`), then has the solver write it.
pub(super) fn save_snapshot(solver: Sender<Command>, dir: PathBuf, name: String) {
    std::thread::spawn(move || {
        let _ = std::fs::create_dir_all(&dir);
        let picked = rfd::FileDialog::new()
            .set_title("Save a VTK snapshot")
            .set_directory(&dir)
            .set_file_name(&name)
            .add_filter("VTK unstructured grid", &["vtu"])
            .save_file();
        if let Some(p) = picked {
            let _ = solver.send(Command::SaveSnapshot(p));
        }
    });
}

/// Asks where to record a series; the solver starts writing into the chosen folder.
pub(super) fn record_series(solver: Sender<Command>, dir: PathBuf) {
    std::thread::spawn(move || {
        let _ = std::fs::create_dir_all(&dir);
        if let Some(p) = rfd::FileDialog::new().set_title("Record a series into").set_directory(&dir).pick_folder() {
            let _ = solver.send(Command::Record(Some(p)));
        }
    });
}

/// Takes a screenshot of the next frame and writes it as PNG; `close` ends the app after.
pub(super) fn screenshot(ctx: &egui::Context, path: PathBuf, events: Sender<UiEvent>, close: bool) {
    let ctx2 = ctx.clone();
    ctx.request_screenshot(move |image| {
        let r = write_png(&path, &image).map(|()| path.clone());
        let _ = events.send(UiEvent::Screenshot(r));
        if close {
            ctx2.send_viewport_cmd(egui::ViewportCommand::Close);
        }
        ctx2.request_repaint();
    });
    ctx.request_repaint();
}

/// Writes an egui image as PNG (creating the folder).
pub fn write_png(path: &Path, image: &egui::ColorImage) -> Result<(), String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    let [w, h] = image.size;
    image::save_buffer(path, image.as_raw(), w as u32, h as u32, image::ExtendedColorType::Rgba8)
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// A file name not yet taken in `dir`: `stem_NNNN.ext`.
pub fn numbered(dir: &Path, stem: &str, ext: &str) -> PathBuf {
    (0..10_000)
        .map(|k| dir.join(format!("{stem}_{k:04}.{ext}")))
        .find(|p| !p.exists())
        .unwrap_or_else(|| dir.join(format!("{stem}.{ext}")))
}
