//! The GPU backend: the scene's buffers on the device, and per tile one submission per
//! sample batch (trace, then reconstruct into the film; where the filter reaches no
//! neighbouring pixel the trace stage adds its samples to the film itself), then one
//! readback.

use super::GpuContext;
use super::geometry::{Geometry, Tables, non_empty};
use super::sample_words::{self, SampleWords};
use super::wavefront as wave;
use crate::buffers::SceneBuffers;
use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::tile::{
    DispatchCounts, RenderOptions, TileFilm, TileRenderer, Window, filter_reach, tile_batch,
};
use crate::types::*;
use wgpu::util::DeviceExt;

/// The device-side scene and the per-tile working buffers.
pub struct GpuRenderer<'a> {
    ctx: &'a GpuContext,
    pipelines: std::sync::Arc<super::Pipelines>,
    trace_group: wgpu::BindGroup,
    /// In the wavefront form, the bind group of its second kernel, and its buffers.
    shade_group: Option<wgpu::BindGroup>,
    wave: wave::WaveBuffers,
    reconstruct_group: wgpu::BindGroup,
    params: wgpu::Buffer,
    tile: wgpu::Buffer,
    samples: wgpu::Buffer,
    /// The samples as the reconstruction stage reads them on lavapipe (or a stand-in).
    sample_words: SampleWords,
    film: wgpu::Buffer,
    aov_film: wgpu::Buffer,
    counters: wgpu::Buffer,
    readback: wgpu::Buffer,
    max_tile_pixels: u64,
    max_batch: u32,
    aovs: bool,
    /// Whether each invocation traces four pixels in 2x2 cells: the row packets
    /// (shared/rows.wgsl, the lanes of a row sharing their loads) without a ray tree
    /// (`GpuContext::quads_for`).
    quads: bool,
    /// Whether the trace stage adds its samples to the film (`Features::film_in_trace`)
    /// and the reconstruction stage does not run.
    film_in_trace: bool,
}

/// Longest wait for one submission before the render is given up as hung.
const GPU_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(600);

/// Bytes of the two ray counters (shadow, secondary).
const COUNTER_BYTES: u64 = 8;

impl<'a> GpuRenderer<'a> {
    /// The trace stage's invocations for a trace window: one per pixel, or with the row
    /// packets' quads one per four pixels, 2x2 cells of them (shaders/trace.wgsl,
    /// `main_quads`).
    fn trace_invocations(&self, trace: &Window) -> [u32; 2] {
        if self.quads {
            [trace.width.div_ceil(2), trace.height.div_ceil(2)]
        } else {
            [trace.width, trace.height]
        }
    }

    /// Upload a scene and compile both stages.
    ///
    /// The sample buffer holds one batch of the largest trace window; batches are capped
    /// so that it stays within the device's binding limit.
    pub fn new(
        ctx: &'a GpuContext,
        buffers: &SceneBuffers,
        frame: &Frame,
        options: &RenderOptions,
    ) -> Result<(Self, RenderOptions)> {
        let device = &ctx.device;
        let params = &frame.params;
        let max_binding = ctx.max_binding();
        let scope = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);

        let storage = |label: &str, data: &[u8]| -> Result<wgpu::Buffer> {
            if data.len() as u64 > max_binding {
                return Err(Error::Gpu(format!(
                    "the scene's {label} need {} bytes, over this device's binding limit of {} bytes ({})",
                    data.len(),
                    max_binding,
                    crate::scene::limits::size_text(max_binding)
                )));
            }
            Ok(
                device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(label),
                    contents: data,
                    usage: wgpu::BufferUsages::STORAGE,
                }),
            )
        };
        // The geometry arrays, each cut into chunks that fit one binding.
        let packets = ctx.packets_for(&frame.features);
        let split = ctx.split_for(buffers);
        let storage_bindings = 7 + split.all_bindings(packets).len() as u32;
        let allowed = device.limits().max_storage_buffers_per_shader_stage;
        if storage_bindings > allowed {
            return Err(Error::Gpu(format!(
                "the scene needs {storage_bindings} storage bindings to fit this device's {} MiB binding limit, over its {allowed} per stage",
                max_binding >> 20
            )));
        }
        let geometry = Geometry::upload(ctx, buffers, &split, packets, &storage)?;
        let lights = storage("lights", &non_empty(&buffers.lights))?;
        let tables = Tables::upload(device, buffers, &frame.features, packets);
        let sample_table = storage("sample table", &non_empty(&frame.sample_table))?;

        let params_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("params"),
            contents: bytemuck::bytes_of(params),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let tile = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("tile"),
            size: size_of::<Tile>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });

        // Working buffers sized for the largest tile and batch that fit a binding.
        let mut options = *options;
        let tile_side = match options.tile_size {
            crate::tile::AUTO_TILE if ctx.info.device_type == wgpu::DeviceType::Cpu => {
                crate::tile::CPU_ADAPTER_TILE
            }
            crate::tile::AUTO_TILE => crate::tile::GPU_TILE,
            t => t.clamp(8, 4096),
        };
        // No tile larger than the image: small images get bigger sample batches.
        let mut tile_side = tile_side.min(params.width.max(params.height).max(8));
        let reach = 2 * filter_reach(params.filter_radius) as u64;
        let wavefront = ctx.form_for(&frame.features) == super::trace::Form::Wavefront;
        if wavefront {
            tile_side = tile_side.min(wave::widest_tile(&device.limits(), reach as u32));
        }
        // And no tile whose one-sample batch would not fit a binding.
        while tile_side > 8
            && (tile_side as u64 + reach).pow(2) * size_of::<AovSample>() as u64 > max_binding
        {
            tile_side /= 2;
        }
        options.tile_size = tile_side;
        let trace_side = tile_side as u64 + 2 * filter_reach(params.filter_radius) as u64;
        let trace_pixels = trace_side * trace_side;
        let aovs = params.flags & PARAMS_AOVS != 0;
        let mut sample_bytes = if aovs {
            size_of::<AovSample>()
        } else {
            size_of::<Sample>()
        } as u64;
        if wavefront {
            // And the wavefront's hits, one per sample.
            sample_bytes = sample_bytes.max(wave::HIT_BYTES);
        }
        let mut fit = (max_binding / (trace_pixels * sample_bytes)).max(1) as u32;
        let words_on = ctx.samples_from_texture(&frame.features);
        if words_on {
            let rows = device.limits().max_texture_dimension_2d;
            fit = fit.min((sample_words::max_slots(rows) / trace_pixels).max(1) as u32);
        }
        options.batch_spp = options.batch_spp.clamp(1, fit).min(params.spp.max(1));
        // The trace stage writes no samples where it adds them to the film itself.
        let film_in_trace = frame.features.film_in_trace;
        let sample_slots = if film_in_trace {
            1
        } else {
            trace_pixels * options.batch_spp as u64
        };
        let samples = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("samples"),
            size: sample_words::buffer_bytes(sample_slots, words_on),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let max_tile_pixels = tile_side as u64 * tile_side as u64;
        let film_bytes = max_tile_pixels * size_of::<FilmPixel>() as u64;
        let film = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("film"),
            size: film_bytes,
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        // With AOVs off these are one element each (bindings must not be empty).
        let aov_samples = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("aov samples"),
            size: if aovs {
                sample_slots * size_of::<AovSample>() as u64
            } else {
                size_of::<AovSample>() as u64
            },
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let aov_film_bytes = if aovs {
            max_tile_pixels * size_of::<AovPixel>() as u64
        } else {
            size_of::<AovPixel>() as u64
        };
        let aov_film = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("aov film"),
            size: aov_film_bytes,
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let counters = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("counters"),
            size: COUNTER_BYTES,
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: film_bytes + COUNTER_BYTES + if aovs { aov_film_bytes } else { 0 },
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });

        let wave = wave::WaveBuffers::new(device, trace_side, options.batch_spp, wavefront);
        let pipelines = ctx.pipelines(&frame.features, &split)?;
        // By the names the stages give them; the geometry chunks by the numbers split.rs
        // generated their declarations with.
        let generated = geometry.numbered();
        let bind_err =
            |stage: &str, e: String| Error::Gpu(format!("binding the {stage} stage: {e}"));
        let mut trace_named: Vec<(&str, &wgpu::Buffer)> = vec![
            ("params_uniform", &params_buffer),
            ("tile_uniform", &tile),
            ("lights", &lights),
            ("samples", &samples),
            ("counters", &counters),
            ("sample_table", &sample_table),
            ("aov_samples", &aov_samples),
            ("film", &film),
            ("aov_film", &aov_film),
        ];
        trace_named.extend(wave.named());
        trace_named.extend(tables.named());
        let views = geometry.texture_views();
        let trace_group = |stage: &super::pipeline::StagePipeline| {
            stage
                .bind_group_with_textures(device, &trace_named, &generated, &views)
                .map_err(|e| bind_err("trace", e))
        };
        let shade_group = match &pipelines.shade {
            Some(shade) => Some(trace_group(shade)?),
            None => None,
        };
        let trace_group = trace_group(&pipelines.trace)?;
        let sample_words = SampleWords::new(device, sample_slots, words_on);
        let words_binding = pipelines.reconstruct.binding_number(sample_words::NAME);
        let reconstruct_group = pipelines
            .reconstruct
            .bind_group_with_textures(
                device,
                &[
                    ("params_uniform", &params_buffer),
                    ("tile_uniform", &tile),
                    ("samples", &samples),
                    ("film", &film),
                    ("aov_samples", &aov_samples),
                    ("aov_film", &aov_film),
                ],
                &[],
                &[(words_binding, sample_words.view())],
            )
            .map_err(|e| bind_err("reconstruct", e))?;
        if let Some(e) = pollster::block_on(validation.pop()) {
            return Err(Error::Gpu(format!("setting up the render failed: {e}")));
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Gpu(format!(
                "out of GPU memory while uploading the scene: {e}"
            )));
        }
        let renderer = Self {
            ctx,
            pipelines: pipelines.clone(),
            trace_group,
            shade_group,
            wave,
            reconstruct_group,
            params: params_buffer,
            tile,
            samples,
            sample_words,
            film,
            aov_film,
            counters,
            readback,
            max_tile_pixels,
            max_batch: options.batch_spp,
            quads: ctx.quads_for(&frame.features),
            aovs,
            film_in_trace,
        };
        Ok((renderer, options))
    }

    /// Replace the scene constants for the tiles that follow (the viewer's moved camera
    /// or smaller image): the features, sampling and filter must be those the renderer
    /// was built for, and the image no larger.
    pub fn set_params(&mut self, params: &Params) {
        self.ctx
            .queue
            .write_buffer(&self.params, 0, bytemuck::bytes_of(params));
    }

    /// The device in use.
    pub fn context(&self) -> &GpuContext {
        self.ctx
    }

    /// Run only the trace stage for one batch and read its samples back (for tests and
    /// figures: the positions the GPU actually used).
    pub fn trace_samples(
        &mut self,
        out: &Window,
        trace: &Window,
        first: u32,
        count: u32,
    ) -> Result<Vec<Sample>> {
        if self.film_in_trace {
            return Err(Error::Gpu(
                "this renderer adds its samples to the film in the trace stage and keeps none"
                    .into(),
            ));
        }
        let device = &self.ctx.device;
        let bytes = trace.pixels() * count as u64 * size_of::<Sample>() as u64;
        assert!(
            count <= self.max_batch && bytes <= self.samples.size(),
            "batch larger than planned"
        );
        let staging = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("samples readback"),
            size: bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let tile = tile_batch(out, trace, first, count);
        self.ctx
            .queue
            .write_buffer(&self.tile, 0, bytemuck::bytes_of(&tile));
        let mut encoder = device.create_command_encoder(&Default::default());
        self.record_trace(&mut encoder, trace);
        encoder.copy_buffer_to_buffer(&self.samples, 0, &staging, 0, bytes);
        self.ctx.queue.submit([encoder.finish()]);
        let slice = staging.slice(..);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        self.wait()?;
        let view = slice
            .get_mapped_range()
            .map_err(|e| Error::Gpu(format!("reading samples back failed: {e}")))?;
        Ok(bytemuck::cast_slice(&view).to_vec())
    }

    /// Record the trace stage over trace window `trace`: one kernel, or the wavefront's
    /// two.
    fn record_trace(&self, encoder: &mut wgpu::CommandEncoder, trace: &Window) {
        let size = self.trace_invocations(trace);
        match (&self.pipelines.shade, &self.shade_group) {
            (Some(shade), Some(group)) => self.wave.record(
                encoder,
                (&self.pipelines.trace, &self.trace_group),
                (shade, group),
                size,
            ),
            _ => self.pipelines.trace.dispatch(encoder, &self.trace_group, size),
        }
    }

    fn wait(&self) -> Result<()> {
        self.ctx
            .device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: Some(GPU_TIMEOUT),
            })
            .map(|_| ())
            .map_err(|e| {
                Error::Gpu(format!(
                    "waiting for the GPU failed (device lost or hung?): {e}"
                ))
            })
    }
}

impl TileRenderer for GpuRenderer<'_> {
    fn render_tile(
        &mut self,
        out: &Window,
        trace: &Window,
        batches: &[(u32, u32)],
        progress: &mut dyn FnMut(u64),
    ) -> Result<(TileFilm, DispatchCounts)> {
        assert!(
            out.pixels() <= self.max_tile_pixels,
            "tile larger than planned"
        );
        let device = &self.ctx.device;
        let queue = &self.ctx.queue;
        let film_bytes = out.pixels() * size_of::<FilmPixel>() as u64;
        let aov_bytes = if self.aovs {
            out.pixels() * size_of::<AovPixel>() as u64
        } else {
            0
        };
        let errors = device.push_error_scope(wgpu::ErrorFilter::Validation);
        for (i, &(first, count)) in batches.iter().enumerate() {
            assert!(count <= self.max_batch, "batch larger than planned");
            // The first batch writes every film pixel of the window without reading it.
            let tile = Tile {
                film_fresh: u32::from(i == 0),
                ..tile_batch(out, trace, first, count)
            };
            queue.write_buffer(&self.tile, 0, bytemuck::bytes_of(&tile));
            let mut encoder = device.create_command_encoder(&Default::default());
            if i == 0 {
                encoder.clear_buffer(&self.counters, 0, None);
            }
            self.record_trace(&mut encoder, trace);
            if self.film_in_trace {
                debug_assert!(out == trace, "the filter reaches beyond the pixel");
            } else {
                let slots = trace.pixels() * count as u64;
                self.sample_words.record_copy(&mut encoder, &self.samples, slots);
                self.pipelines.reconstruct.dispatch(
                    &mut encoder,
                    &self.reconstruct_group,
                    [out.width, out.height],
                );
            }
            if i + 1 == batches.len() {
                encoder.copy_buffer_to_buffer(&self.film, 0, &self.readback, 0, film_bytes);
                encoder.copy_buffer_to_buffer(
                    &self.counters,
                    0,
                    &self.readback,
                    film_bytes,
                    COUNTER_BYTES,
                );
                if self.aovs {
                    encoder.copy_buffer_to_buffer(
                        &self.aov_film,
                        0,
                        &self.readback,
                        film_bytes + COUNTER_BYTES,
                        aov_bytes,
                    );
                }
            }
            queue.submit([encoder.finish()]);
            if i + 1 < batches.len() {
                // Keep progress truthful and every submission short.
                self.wait()?;
                progress(out.pixels() * count as u64);
            }
        }
        if let Some(e) = pollster::block_on(errors.pop()) {
            return Err(Error::Gpu(format!("the render failed: {e}")));
        }
        let counter_end = film_bytes + COUNTER_BYTES;
        let slice = self.readback.slice(0..counter_end + aov_bytes);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.wait()?;
        // The last batch is done once the readback is.
        if let Some(&(_, count)) = batches.last() {
            progress(out.pixels() * count as u64);
        }
        rx.recv()
            .map_err(|_| Error::Gpu("the GPU stopped before the readback".into()))?
            .map_err(|e| Error::Gpu(format!("reading the image back failed: {e}")))?;
        let result = {
            let view = slice
                .get_mapped_range()
                .map_err(|e| Error::Gpu(format!("reading the image back failed: {e}")))?;
            let pixels: Vec<FilmPixel> =
                bytemuck::cast_slice(&view[..film_bytes as usize]).to_vec();
            let c: &[u32] = bytemuck::cast_slice(&view[film_bytes as usize..counter_end as usize]);
            let counts = DispatchCounts {
                // One camera ray per sample (the shader does not count them).
                primary: trace.pixels() * batches.iter().map(|b| b.1 as u64).sum::<u64>(),
                shadow: c[0] as u64,
                secondary: c[1] as u64,
            };
            let aovs: Vec<AovPixel> = bytemuck::cast_slice(&view[counter_end as usize..]).to_vec();
            (TileFilm { pixels, aovs }, counts)
        };
        self.readback.unmap();
        Ok(result)
    }

    fn device_name(&self) -> String {
        super::describe(&self.ctx.info)
    }
}
