//! The reconstruction stage. Twin of `shaders/reconstruct.wgsl`.

use crate::film::FilterKind;
use crate::types::{AovPixel, AovSample, FilmPixel, PARAMS_AOVS, Params, Sample, Tile};

fn sinc(x: f32) -> f32 {
    let px = std::f32::consts::PI * x;
    if x.abs() < 1e-5 { 1.0 } else { px.sin() / px }
}

/// The 1D filter at offset x (pixels) from the centre; the support is [-radius, radius).
pub fn filter_1d(params: &Params, x: f32) -> f32 {
    let r = params.filter_radius;
    if x < -r || x >= r {
        return 0.0;
    }
    match params.filter_kind {
        k if k == FilterKind::Triangle as u32 => (1.0 - x.abs() / r).max(0.0),
        k if k == FilterKind::Gaussian as u32 => {
            let s = params.filter_sigma;
            (-x * x / (2.0 * s * s)).exp()
        }
        k if k == FilterKind::Mitchell as u32 => {
            let t = (2.0 * x / r).abs();
            if t < 1.0 {
                (7.0 * t * t * t - 12.0 * t * t + 16.0 / 3.0) / 6.0
            } else {
                (-7.0 / 3.0 * t * t * t + 12.0 * t * t - 20.0 * t + 32.0 / 3.0) / 6.0
            }
        }
        k if k == FilterKind::Lanczos as u32 => {
            let t = 2.0 * x / r;
            sinc(t) * sinc(t / 2.0)
        }
        _ => 1.0,
    }
}

/// Reconstruct pixel (id_x, id_y) of the tile's output window from the batch's samples
/// (laid out as the trace stage writes them) and add it to `film`.
pub fn reconstruct_pixel(
    params: &Params,
    tile: &Tile,
    samples: &[Sample],
    id_x: u32,
    id_y: u32,
    film: &mut FilmPixel,
) {
    let mut unused = AovPixel::default();
    reconstruct_pixel_aov(params, tile, samples, &[], id_x, id_y, film, &mut unused);
}

/// [`reconstruct_pixel`] with the AOVs: with `PARAMS_AOVS`, also add the AOV sums of the
/// batch's `aov_samples` to `aov`.
#[expect(
    clippy::too_many_arguments,
    reason = "the twin of one WGSL entry point's bindings"
)]
pub fn reconstruct_pixel_aov(
    params: &Params,
    tile: &Tile,
    samples: &[Sample],
    aov_samples: &[AovSample],
    id_x: u32,
    id_y: u32,
    film: &mut FilmPixel,
    aov: &mut AovPixel,
) {
    let aovs = params.flags & PARAMS_AOVS != 0 && !aov_samples.is_empty();
    let px = (tile.out_origin[0] + id_x) as i32;
    let py = (tile.out_origin[1] + id_y) as i32;
    let cx = px as f32 + 0.5;
    let cy = py as f32 + 0.5;
    let reach = (params.filter_radius - 0.5).ceil() as i32;
    let x0 = (px - reach).max(tile.trace_origin[0] as i32);
    let y0 = (py - reach).max(tile.trace_origin[1] as i32);
    let x1 = (px + reach).min((tile.trace_origin[0] + tile.trace_size[0]) as i32 - 1);
    let y1 = (py + reach).min((tile.trace_origin[1] + tile.trace_size[1]) as i32 - 1);
    let mut sum = [0.0f32; 4];
    let mut a = AovPixel::default();
    for qy in y0..=y1 {
        for qx in x0..=x1 {
            let base = (qy as u32 - tile.trace_origin[1]) * tile.trace_size[0]
                + (qx as u32 - tile.trace_origin[0]);
            for s in 0..tile.sample_count {
                let k = (base * tile.sample_count + s) as usize;
                let smp = &samples[k];
                let w = filter_1d(params, smp.x - cx) * filter_1d(params, smp.y - cy);
                sum[0] += w * smp.r;
                sum[1] += w * smp.g;
                sum[2] += w * smp.b;
                sum[3] += w;
                if aovs {
                    let o = &aov_samples[k];
                    if o.depth >= 0.0 {
                        a.depth += w * o.depth;
                        a.hit_weight += w;
                    }
                    a.normal_x += w * o.normal_x;
                    a.normal_y += w * o.normal_y;
                    a.normal_z += w * o.normal_z;
                    a.albedo_r += w * o.albedo_r;
                    a.albedo_g += w * o.albedo_g;
                    a.albedo_b += w * o.albedo_b;
                }
            }
        }
    }
    film.r += sum[0];
    film.g += sum[1];
    film.b += sum[2];
    film.weight += sum[3];
    if aovs {
        aov.add(&a);
    }
}
