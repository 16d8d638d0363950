//! The window's surface: the film's sRGB bytes in a texture, shown by one full-screen
//! pass (`shaders/view/display.wgsl`), and screenshots of exactly what that pass draws.

use crate::gpu::GpuContext;
use crate::output::AtomicFile;
use anyhow::Context as _;
use std::path::Path;

/// The display shader.
const SHADER: &str = include_str!("../../shaders/view/display.wgsl");

/// The display pass's uniform.
///
/// Must be kept in sync with `DisplayTarget` in `shaders/view/display.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct DisplayTarget {
    /// Size of the window's surface in pixels.
    pub size: [f32; 2],
    /// Padding to 16 bytes.
    pub pad: [f32; 2],
}

/// A window's surface and the pass that shows the film on it.
pub struct Display {
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    /// The format the pass writes: the surface's without sRGB encoding, so that the
    /// film's bytes (encoded once, on the host) reach the screen unchanged.
    view_format: wgpu::TextureFormat,
    pipeline: wgpu::RenderPipeline,
    target: wgpu::Buffer,
    /// The film's texture and its bind group.
    image: Option<(wgpu::Texture, wgpu::BindGroup)>,
}

impl Display {
    /// Configure a surface of `width` x `height` on the context's device.
    pub fn new(
        ctx: &GpuContext,
        surface: wgpu::Surface<'static>,
        width: u32,
        height: u32,
    ) -> anyhow::Result<Self> {
        let caps = surface.get_capabilities(&ctx.adapter);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .context("the window's surface offers no format on this adapter")?;
        let view_format = format.remove_srgb_suffix();
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            color_space: wgpu::SurfaceColorSpace::Auto,
            width: width.max(1),
            height: height.max(1),
            desired_maximum_frame_latency: 2,
            present_mode: wgpu::PresentMode::Fifo,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: if view_format == format {
                vec![]
            } else {
                vec![view_format]
            },
        };
        surface.configure(&ctx.device, &config);
        let device = &ctx.device;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("display"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("display"),
            layout: None,
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: Default::default(),
            depth_stencil: None,
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(view_format.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        let target = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("display target"),
            size: size_of::<DisplayTarget>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Ok(Self {
            surface,
            config,
            view_format,
            pipeline,
            target,
            image: None,
        })
    }

    /// The surface's size in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.config.width, self.config.height)
    }

    /// Follow the window to a new size.
    pub fn resize(&mut self, ctx: &GpuContext, width: u32, height: u32) {
        self.config.width = width.max(1);
        self.config.height = height.max(1);
        self.surface.configure(&ctx.device, &self.config);
    }

    /// Upload the film's image: `rgba` holds `width` x `height` sRGB-encoded pixels.
    pub fn upload(&mut self, ctx: &GpuContext, width: u32, height: u32, rgba: &[u8]) {
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let fits = self
            .image
            .as_ref()
            .is_some_and(|(t, _)| t.width() == width && t.height() == height);
        if !fits {
            let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("film image"),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba8Unorm,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            });
            let view = texture.create_view(&Default::default());
            let group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("display"),
                layout: &self.pipeline.get_bind_group_layout(0),
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::TextureView(&view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: self.target.as_entire_binding(),
                    },
                ],
            });
            self.image = Some((texture, group));
        }
        let (texture, _) = self.image.as_ref().expect("created above");
        ctx.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            rgba,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * width),
                rows_per_image: Some(height),
            },
            size,
        );
    }

    /// Record the full-screen pass into `view` of `width` x `height`.
    fn draw(&self, ctx: &GpuContext, view: &wgpu::TextureView, width: u32, height: u32) {
        let target = DisplayTarget {
            size: [width as f32, height as f32],
            pad: [0.0; 2],
        };
        ctx.queue
            .write_buffer(&self.target, 0, bytemuck::bytes_of(&target));
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("display"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            if let Some((_, group)) = &self.image {
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, group, &[]);
                pass.draw(0..3, 0..1);
            }
        }
        ctx.queue.submit([encoder.finish()]);
    }

    /// Draw the film on the window and present it. A lost or outdated surface is
    /// configured again (the frame is skipped).
    pub fn present(&mut self, ctx: &GpuContext) {
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f)
            | wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&ctx.device, &self.config);
                return;
            }
            _ => return,
        };
        let view = frame.texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(self.view_format),
            ..Default::default()
        });
        self.draw(ctx, &view, self.config.width, self.config.height);
        ctx.queue.present(frame);
    }

    /// Draw the pass as it would appear on the window into a texture of the surface's
    /// format and size, and write it as an 8-bit RGB PNG (atomically).
    pub fn screenshot(&self, ctx: &GpuContext, path: &Path) -> anyhow::Result<()> {
        use wgpu::TextureFormat::{Bgra8Unorm, Rgba8Unorm};
        if !matches!(self.view_format, Bgra8Unorm | Rgba8Unorm) {
            anyhow::bail!(
                "screenshots need an 8-bit RGBA or BGRA surface (this one is {:?})",
                self.view_format
            );
        }
        let (width, height) = self.size();
        let texture = ctx
            .device
            .create_texture(&crate::gpu::geometry::texture_2d(
                "screenshot",
                [width, height],
                self.view_format,
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            ));
        self.draw(
            ctx,
            &texture.create_view(&Default::default()),
            width,
            height,
        );
        let row = (4 * width).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
        let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("screenshot readback"),
            size: row as u64 * height as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: Some(height),
                },
            },
            texture.size(),
        );
        ctx.queue.submit([encoder.finish()]);
        let slice = buffer.slice(..);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        ctx.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| anyhow::anyhow!("reading the screenshot back failed: {e}"))?;
        let bgra = self.view_format == Bgra8Unorm;
        let mut rgb = Vec::with_capacity((3 * width * height) as usize);
        {
            let data = slice
                .get_mapped_range()
                .map_err(|e| anyhow::anyhow!("reading the screenshot back failed: {e}"))?;
            for y in 0..height as usize {
                for p in data[y * row as usize..][..4 * width as usize].chunks_exact(4) {
                    if bgra {
                        rgb.extend([p[2], p[1], p[0]]);
                    } else {
                        rgb.extend([p[0], p[1], p[2]]);
                    }
                }
            }
        }
        let mut file = AtomicFile::create(path)?;
        let encoder = image::codecs::png::PngEncoder::new(file.writer());
        image::ImageEncoder::write_image(
            encoder,
            &rgb,
            width,
            height,
            image::ExtendedColorType::Rgb8,
        )
        .with_context(|| format!("writing {}", path.display()))?;
        file.commit()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_display_shader_validates_and_its_uniform_matches_naga() {
        let module = naga::front::wgsl::parse_str(SHADER).expect("parses");
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
        .validate(&module)
        .expect("validates");
        let (members, span) = module
            .types
            .iter()
            .find_map(|(_, t)| match &t.inner {
                naga::TypeInner::Struct { members, span }
                    if t.name.as_deref() == Some("DisplayTarget") =>
                {
                    Some((members.clone(), *span))
                }
                _ => None,
            })
            .expect("a DisplayTarget struct");
        assert_eq!(span as usize, size_of::<DisplayTarget>());
        let fields: Vec<(String, u32)> = members
            .iter()
            .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
            .collect();
        assert_eq!(
            fields,
            vec![
                (
                    "size".to_string(),
                    std::mem::offset_of!(DisplayTarget, size) as u32
                ),
                (
                    "pad".to_string(),
                    std::mem::offset_of!(DisplayTarget, pad) as u32
                ),
            ]
        );
    }
}
