//! The particle renderer: instanced round sprites drawn by wgpu inside egui's render pass
//! (an egui-wgpu paint callback). Per particle the GPU gets 16 bytes, `[x, y, z, value]`;
//! the colour map is a 256-entry table in the uniform buffer, so changing the field's range
//! or map re-uploads nothing per particle.

use super::colormap::{ColorMap, LUT_SIZE};
use super::view::Mat4;
use eframe::egui::PaintCallbackInfo;
use eframe::egui_wgpu::{self, CallbackResources, CallbackTrait, ScreenDescriptor, wgpu};
use std::sync::Arc;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Uniforms {
    view: Mat4,
    range: [f32; 4],
    clip: [f32; 4],
    flags: [f32; 4],
    water: [f32; 4],
    lut: [[f32; 4]; LUT_SIZE],
}

/// GPU objects, created once and kept in egui-wgpu's callback resources.
struct Gpu {
    pipeline: wgpu::RenderPipeline,
    uniforms: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    instances: wgpu::Buffer,
    capacity: u64,
    count: u32,
    version: u64,
    srgb_target: bool,
}

/// Creates the pipeline; call once with the app's wgpu render state. False when there is none.
pub fn init(render_state: Option<&egui_wgpu::RenderState>) -> bool {
    let Some(rs) = render_state else { return false };
    let device = &rs.device;
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("tanah particles"),
        source: wgpu::ShaderSource::Wgsl(include_str!("particles.wgsl").into()),
    });
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("tanah particles"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: std::num::NonZeroU64::new(std::mem::size_of::<Uniforms>() as u64),
            },
            count: None,
        }],
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("tanah particles"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("tanah particles"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_main"),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: 16,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32],
            })],
        },
        primitive: wgpu::PrimitiveState { topology: wgpu::PrimitiveTopology::TriangleStrip, ..Default::default() },
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_main"),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: rs.target_format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    });
    let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("tanah particle uniforms"),
        size: std::mem::size_of::<Uniforms>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("tanah particles"),
        layout: &layout,
        entries: &[wgpu::BindGroupEntry { binding: 0, resource: uniforms.as_entire_binding() }],
    });
    let capacity = 16 * 1024;
    let instances = instance_buffer(device, capacity);
    rs.renderer.write().callback_resources.insert(Gpu {
        pipeline,
        uniforms,
        bind_group,
        instances,
        capacity,
        count: 0,
        version: u64::MAX,
        srgb_target: rs.target_format.is_srgb(),
    });
    true
}

fn instance_buffer(device: &wgpu::Device, bytes: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("tanah particle instances"),
        size: bytes,
        usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// One draw of the particles: the data (uploaded only when `version` changes) and the view.
pub struct ParticleCallback {
    /// `[x, y, z, value]` per particle, in drawing order.
    pub points: Arc<Vec<[f32; 4]>>,
    /// Identifies `points`; the upload is skipped when the GPU already has this version.
    pub version: u64,
    /// World → NDC of the view rectangle.
    pub view: Mat4,
    /// Value range mapped onto the colour table.
    pub range: (f32, f32),
    /// Colour map.
    pub map: ColorMap,
    /// Sprite diameter in screen points.
    pub point_size: f32,
    /// View size in screen points.
    pub size: [f32; 2],
    /// Clip plane (n, w): hide dot(n, x) > w.
    pub clip: Option<[f32; 4]>,
    /// Particles this close behind the clip plane are drawn flat (unshaded): the cut face.
    pub cut_depth: f32,
    /// Shade sprites as spheres.
    pub shade: bool,
    /// Round sprites (3D spheres); squares otherwise (2D, which tile the lattice).
    pub round: bool,
    /// Paint the top of the range (t >= [`MARKER_FROM`]) in [`MARKER`]: the yield ratio's
    /// yielding points.
    pub marker_top: bool,
    /// Strength of the colour of water particles (z = 1 in 2D frames), a dim tint below 1.
    pub water_alpha: f32,
}

/// The colour of marked values (yielding points): a red no sequential map reaches.
pub const MARKER: [f32; 3] = [0.90, 0.10, 0.12];
/// Marked from this fraction of the range up (a yield ratio of 0.99).
pub const MARKER_FROM: f32 = 0.99;

impl CallbackTrait for ParticleCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &ScreenDescriptor,
        _encoder: &mut wgpu::CommandEncoder,
        resources: &mut CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(gpu) = resources.get_mut::<Gpu>() else { return Vec::new() };
        if gpu.version != self.version {
            let bytes: &[u8] = bytemuck::cast_slice(self.points.as_slice());
            if bytes.len() as u64 > gpu.capacity {
                gpu.capacity = (bytes.len() as u64).next_power_of_two();
                gpu.instances = instance_buffer(device, gpu.capacity);
            }
            if !bytes.is_empty() {
                queue.write_buffer(&gpu.instances, 0, bytes);
            }
            gpu.count = self.points.len() as u32;
            gpu.version = self.version;
        }
        let (lo, hi) = self.range;
        let span = if hi > lo { hi - lo } else { 1.0 };
        let mut lut = self.map.table();
        if self.marker_top {
            let n = lut.len();
            for c in lut.iter_mut().skip(((MARKER_FROM * n as f32) as usize).min(n - 1)) {
                c[..3].copy_from_slice(&MARKER);
            }
        }
        if gpu.srgb_target {
            for c in lut.iter_mut() {
                for x in c.iter_mut().take(3) {
                    *x = srgb_to_linear(*x);
                }
            }
        }
        let u = Uniforms {
            view: self.view,
            range: [lo, 1.0 / span, self.point_size / self.size[0].max(1.0), self.point_size / self.size[1].max(1.0)],
            clip: self.clip.unwrap_or([0.0; 4]),
            flags: [
                f32::from(self.clip.is_some() as u8),
                f32::from(self.shade as u8),
                f32::from(self.round as u8),
                self.cut_depth,
            ],
            water: [self.water_alpha, 0.0, 0.0, 0.0],
            lut,
        };
        queue.write_buffer(&gpu.uniforms, 0, bytemuck::bytes_of(&u));
        Vec::new()
    }

    fn paint(&self, _info: PaintCallbackInfo, pass: &mut wgpu::RenderPass<'static>, resources: &CallbackResources) {
        let Some(gpu) = resources.get::<Gpu>() else { return };
        if gpu.count == 0 {
            return;
        }
        pass.set_pipeline(&gpu.pipeline);
        pass.set_bind_group(0, &gpu.bind_group, &[]);
        pass.set_vertex_buffer(0, gpu.instances.slice(..gpu.count as u64 * 16));
        pass.draw(0..4, 0..gpu.count);
    }
}

fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}
