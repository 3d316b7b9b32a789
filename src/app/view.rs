//! The camera: 2D pan and zoom (mouse drag, wheel at the cursor), 3D orbit, pan and zoom
//! (orthographic; the case's last axis points up), fit-to-view, and the clipping plane.

use eframe::egui::{self, PointerButton, Rect, Response, Vec2};

/// A column-major 4x4 matrix, as WGSL's `mat4x4<f32>` reads it.
pub type Mat4 = [[f32; 4]; 4];

/// The camera of the particle view.
#[derive(Clone, Debug, PartialEq)]
pub struct View {
    /// 2 or 3.
    pub dim: usize,
    /// The point at the centre of the view.
    pub target: [f32; 3],
    /// Screen points per metre.
    pub scale: f32,
    /// 3D: rotation about the vertical axis (radians).
    pub yaw: f32,
    /// 3D: elevation of the viewer (radians).
    pub pitch: f32,
}

impl Default for View {
    fn default() -> Self {
        View { dim: 2, target: [0.0; 3], scale: 100.0, yaw: -0.5, pitch: 0.35 }
    }
}

/// The clipping plane of 3D views: particles with `x[axis] > position` are hidden.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clip {
    /// On or off.
    pub enabled: bool,
    /// 0 = x, 1 = y, 2 = z.
    pub axis: usize,
    /// Where the plane is, as a fraction of the particles' extent on that axis.
    pub fraction: f32,
}

impl Default for Clip {
    fn default() -> Self {
        Clip { enabled: false, axis: 1, fraction: 0.5 }
    }
}

fn mat3_mul(a: &[[f32; 3]; 3], b: &[[f32; 3]; 3]) -> [[f32; 3]; 3] {
    std::array::from_fn(|r| std::array::from_fn(|c| (0..3).map(|k| a[r][k] * b[k][c]).sum()))
}

impl View {
    /// Rotation (row-major) from world to view axes: x right, y up, z toward the viewer.
    pub fn rotation(&self) -> [[f32; 3]; 3] {
        if self.dim == 2 {
            return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        }
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        let rz = [[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]];
        // world z up, the viewer on the -y side
        let base = [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]];
        let rx = [[1.0, 0.0, 0.0], [0.0, cp, -sp], [0.0, sp, cp]];
        mat3_mul(&rx, &mat3_mul(&base, &rz))
    }

    /// View-space coordinates of a world point (before scaling).
    pub fn to_view(&self, r: &[[f32; 3]; 3], p: [f32; 3]) -> [f32; 3] {
        let d = [p[0] - self.target[0], p[1] - self.target[1], p[2] - self.target[2]];
        std::array::from_fn(|k| r[k][0] * d[0] + r[k][1] * d[1] + r[k][2] * d[2])
    }

    /// World → normalised device coordinates of a view `size` points large.
    pub fn matrix(&self, size: Vec2) -> Mat4 {
        let r = self.rotation();
        let sx = 2.0 * self.scale / size.x.max(1.0);
        let sy = 2.0 * self.scale / size.y.max(1.0);
        let s = [sx, sy, 0.0];
        let t = self.to_view(&r, [0.0; 3]);
        // column c of the 3x3 part is S R e_c; the translation is S R (-target)
        let mut m = [[0.0; 4]; 4];
        for c in 0..3 {
            for row in 0..3 {
                m[c][row] = s[row] * r[row][c];
            }
        }
        for row in 0..3 {
            m[3][row] = s[row] * t[row];
        }
        m[3][2] = 0.5;
        m[3][3] = 1.0;
        m
    }

    /// Centres the points' bounding box and zooms so that it fills 90 % of the view.
    pub fn fit(&mut self, points: &[[f32; 4]], size: Vec2) {
        let Some((lo, hi)) = bounds(points) else { return };
        self.fit_box(lo, hi, size);
    }

    /// Centres and scales the view on the box [lo, hi].
    pub fn fit_box(&mut self, lo: [f32; 3], hi: [f32; 3], size: Vec2) {
        self.target = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
        let r = self.rotation();
        let (mut ext_x, mut ext_y) = (0.0f32, 0.0f32);
        for corner in 0..8 {
            let p = std::array::from_fn(|k| if corner >> k & 1 == 1 { hi[k] } else { lo[k] });
            let v = self.to_view(&r, p);
            ext_x = ext_x.max(v[0].abs());
            ext_y = ext_y.max(v[1].abs());
        }
        let sx = size.x / (2.0 * ext_x.max(1e-6));
        let sy = size.y / (2.0 * ext_y.max(1e-6));
        self.scale = 0.9 * sx.min(sy);
    }

    /// Screen position of a world point in the view rectangle `rect`.
    pub fn to_screen(&self, rect: Rect, p: [f32; 3]) -> egui::Pos2 {
        let v = self.to_view(&self.rotation(), p);
        rect.center() + Vec2::new(v[0], -v[1]) * self.scale
    }

    /// Screen direction (unit length, egui's y down) of each world axis: the axes triad.
    pub fn axis_directions(&self) -> [Vec2; 3] {
        let r = self.rotation();
        std::array::from_fn(|k| Vec2::new(r[0][k], -r[1][k]))
    }

    /// The plane `(n, w)` of a clip: particles with dot(n, x) > w are hidden. The hidden half
    /// is the one toward the viewer, so that the cut face looks at the camera (hiding the far
    /// half would show the body's outside, not the cut). `lo`/`hi`: the particles' extent.
    pub fn clip_plane(&self, clip: Clip, lo: [f32; 3], hi: [f32; 3]) -> [f32; 4] {
        let a = clip.axis.min(2);
        let at = lo[a] + clip.fraction * (hi[a] - lo[a]);
        // row 2 of the rotation is the world direction toward the viewer
        let sign = if self.rotation()[2][a] >= 0.0 { 1.0 } else { -1.0 };
        let mut plane = [0.0; 4];
        plane[a] = sign;
        plane[3] = sign * at;
        plane
    }

    /// Mouse input over the view. 2D: drag pans, wheel zooms at the cursor. 3D: drag orbits,
    /// right/middle drag (or shift-drag) pans, wheel zooms. Returns true when the view moved.
    pub fn handle_input(&mut self, ui: &egui::Ui, response: &Response, rect: Rect) -> bool {
        let mut moved = false;
        let shift = ui.input(|i| i.modifiers.shift);
        let delta = response.drag_delta();
        if delta != Vec2::ZERO {
            let pan = self.dim == 2
                || shift
                || response.dragged_by(PointerButton::Secondary)
                || response.dragged_by(PointerButton::Middle);
            if pan {
                self.pan(delta);
            } else {
                self.yaw += delta.x * 0.01;
                self.pitch = (self.pitch + delta.y * 0.01).clamp(-1.55, 1.55);
            }
            moved = true;
        }
        if response.hovered() {
            let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
            let factor = zoom * (scroll * 0.002).exp();
            if (factor - 1.0).abs() > 1e-4 {
                let cursor = ui.input(|i| i.pointer.hover_pos()).unwrap_or(rect.center());
                let off = cursor - rect.center();
                // keep the point under the cursor where it is
                self.pan(-off);
                self.scale = (self.scale * factor).clamp(1e-3, 1e9);
                self.pan(off);
                moved = true;
            }
        }
        moved
    }

    /// Moves the picture by `delta` screen points.
    fn pan(&mut self, delta: Vec2) {
        let r = self.rotation();
        let (dx, dy) = (-delta.x / self.scale, delta.y / self.scale);
        for (k, t) in self.target.iter_mut().enumerate() {
            // inverse rotation = transpose
            *t += r[0][k] * dx + r[1][k] * dy;
        }
    }
}

/// A floor grid under a 3D box: lines at a round spacing (1, 2 or 5 x 10^k m, about ten across
/// the larger side) on the plane z = lo\[2\], as world-space segments, and the spacing.
pub fn floor_grid(lo: [f32; 3], hi: [f32; 3]) -> (Vec<[[f32; 3]; 2]>, f32) {
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-6);
    let step = nice_step(span / 10.0);
    let (mut lines, z) = (Vec::new(), lo[2]);
    for axis in 0..2 {
        let other = 1 - axis;
        let first = (lo[axis] / step - 1e-4).ceil() as i64;
        let last = (hi[axis] / step + 1e-4).floor() as i64;
        for k in first..=last.min(first + 200) {
            let c = k as f32 * step;
            let mut a = [0.0, 0.0, z];
            let mut b = [0.0, 0.0, z];
            a[axis] = c;
            b[axis] = c;
            a[other] = lo[other];
            b[other] = hi[other];
            lines.push([a, b]);
        }
    }
    (lines, step)
}

/// The round number (1, 2 or 5 x 10^k) nearest above `x`.
pub fn nice_step(x: f32) -> f32 {
    let p = 10f32.powf(x.max(1e-12).log10().floor());
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * p).find(|s| *s >= x * 0.999).unwrap_or(10.0 * p)
}

/// Bounding box of the points (None when empty).
pub fn bounds(points: &[[f32; 4]]) -> Option<([f32; 3], [f32; 3])> {
    if points.is_empty() {
        return None;
    }
    let mut lo = [f32::MAX; 3];
    let mut hi = [f32::MIN; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    Some((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn apply(m: &Mat4, p: [f32; 3]) -> [f32; 2] {
        std::array::from_fn(|r| m[0][r] * p[0] + m[1][r] * p[1] + m[2][r] * p[2] + m[3][r])
    }

    #[test]
    fn fit_puts_the_box_inside_the_view_2d() {
        let mut v = View::default();
        let pts = [[0.0, 0.0, 0.0, 0.0], [2.0, 1.0, 0.0, 0.0]];
        let size = Vec2::new(400.0, 400.0);
        v.fit(&pts, size);
        let m = v.matrix(size);
        let a = apply(&m, [0.0, 0.0, 0.0]);
        let b = apply(&m, [2.0, 1.0, 0.0]);
        assert!((a[0] + 0.9).abs() < 1e-5 && (b[0] - 0.9).abs() < 1e-5, "{a:?} {b:?}");
        assert!((a[1] + 0.45).abs() < 1e-5 && (b[1] - 0.45).abs() < 1e-5, "{a:?} {b:?}");
    }

    #[test]
    fn panning_moves_the_picture_with_the_mouse() {
        let mut v = View::default();
        let size = Vec2::new(200.0, 100.0);
        let before = apply(&v.matrix(size), [0.3, 0.2, 0.0]);
        v.pan(Vec2::new(10.0, -20.0)); // right and up on screen (egui y points down)
        let after = apply(&v.matrix(size), [0.3, 0.2, 0.0]);
        assert!((after[0] - before[0] - 10.0 * 2.0 / 200.0).abs() < 1e-5);
        assert!((after[1] - before[1] - 20.0 * 2.0 / 100.0).abs() < 1e-5);
    }

    #[test]
    fn the_clip_hides_the_half_toward_the_viewer() {
        let lo = [0.0, 0.0, 0.0];
        let hi = [1.0, 2.0, 1.0];
        let clip = Clip { enabled: true, axis: 1, fraction: 0.5 };
        for yaw in [-0.5f32, 0.5, 2.5, -2.5] {
            let v = View { dim: 3, yaw, pitch: 0.3, ..View::default() };
            let pl = v.clip_plane(clip, lo, hi);
            let toward = v.rotation()[2];
            // a point a little toward the viewer from the plane's centre is hidden
            let c = [0.5, 1.0, 0.5];
            let p: [f32; 3] = std::array::from_fn(|k| c[k] + 0.1 * toward[k]);
            let d = pl[0] * p[0] + pl[1] * p[1] + pl[2] * p[2];
            assert!(d > pl[3], "yaw {yaw}: the near half is hidden ({pl:?})");
            assert!((pl[1].abs() - 1.0).abs() < 1e-6 && (pl[3].abs() - 1.0).abs() < 1e-6);
        }
    }

    #[test]
    fn the_floor_grid_uses_round_spacings_across_the_box() {
        let near = |a: f32, b: f32| (a - b).abs() < 1e-6 * b;
        assert!(near(nice_step(0.13), 0.2) && near(nice_step(0.03), 0.05) && near(nice_step(1.0), 1.0));
        let (lines, step) = floor_grid([0.0, 0.0, -0.1], [2.0, 1.0, 1.0]);
        assert!(near(step, 0.2), "{step}");
        assert_eq!(lines.len(), 11 + 6, "x = 0, 0.2 .. 2 and y = 0 .. 1");
        assert!(lines.iter().all(|l| l[0][2] == -0.1 && l[1][2] == -0.1), "on the floor");
    }

    #[test]
    fn in_3d_the_last_axis_points_up_and_fit_holds_the_box() {
        let mut v = View { dim: 3, yaw: 0.0, pitch: 0.0, ..View::default() };
        let r = v.rotation();
        let up = v.to_view(&r, [0.0, 0.0, 1.0]);
        assert!((up[1] - 1.0).abs() < 1e-6, "{up:?}");
        v.yaw = 0.7;
        v.pitch = 0.4;
        let pts = [[0.0, 0.0, 0.0, 0.0], [1.0, 2.0, 0.5, 0.0]];
        let size = Vec2::new(300.0, 300.0);
        v.fit(&pts, size);
        let m = v.matrix(size);
        for c in 0..8 {
            let p = [(c & 1) as f32, 2.0 * (c >> 1 & 1) as f32, 0.5 * (c >> 2 & 1) as f32];
            let q = apply(&m, p);
            assert!(q[0].abs() <= 0.9001 && q[1].abs() <= 0.9001, "{p:?} -> {q:?}");
        }
    }
}
