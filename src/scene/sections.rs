//! The sections of one table each: `[image]`, `[camera]` and `[sampling]`.

use super::bounds::{MAX_DEPTH, MAX_IMAGE_SIDE, check_image_size, check_radius, check_spp};
use super::file;
use super::model::{Camera, ImageSettings};
use super::resolve::Resolver;
use super::{TextureFilter, transform};
use crate::error::{Error, Location, Result};
use crate::film::{FilterKind, SamplerKind, SamplingSettings};
use glam::Vec3;
use std::ops::Range;

impl Resolver<'_> {
    /// `[image]`, checked.
    pub(super) fn image(&self, s: &file::ImageSection) -> Result<ImageSettings> {
        let loc = Location::file(self.path);
        let side = |v: i64, key: &str| -> Result<u32> {
            if v <= 0 {
                return Err(Error::invalid(
                    loc.clone(),
                    format!("image.{key}"),
                    format!("must be at least 1 (got {v})"),
                ));
            }
            if v > MAX_IMAGE_SIDE as i64 {
                return Err(Error::invalid(
                    loc.clone(),
                    format!("image.{key}"),
                    format!("must be at most {MAX_IMAGE_SIDE} (got {v})"),
                ));
            }
            Ok(v as u32)
        };
        let width = side(s.width, "width")?;
        let height = side(s.height, "height")?;
        check_image_size(width, height).map_err(|m| Error::invalid(loc.clone(), "image", m))?;
        let color = |v: [f32; 3], key: &str| -> Result<Vec3> {
            let v = Vec3::from(v);
            if !v.is_finite() || v.min_element() < 0.0 {
                return Err(Error::invalid(
                    loc.clone(),
                    format!("image.{key}"),
                    format!("must be finite and not negative (got {:?})", v.to_array()),
                ));
            }
            Ok(v)
        };
        if !(0..=MAX_DEPTH as i64).contains(&s.max_depth) {
            return Err(Error::invalid(
                loc.clone(),
                "image.max_depth",
                format!("must be from 0 to {MAX_DEPTH} (got {})", s.max_depth),
            ));
        }
        let texture_filter = match &s.texture_filter {
            None => TextureFilter::default(),
            Some(name) => texture_filter(name)
                .map_err(|m| Error::invalid(loc.clone(), "image.texture_filter", m))?,
        };
        Ok(ImageSettings {
            width,
            height,
            background: color(s.background, "background")?,
            ambient: color(s.ambient, "ambient")?,
            max_depth: s.max_depth as u32,
            texture_filter,
        })
    }

    /// `[camera]`, checked and placed by its `transform`.
    pub(super) fn camera(&self, span: Range<usize>, c: &file::CameraSection) -> Result<Camera> {
        let position = self.vec3(span.clone(), "camera.position", c.position)?;
        let look_at = self.vec3(span.clone(), "camera.look_at", c.look_at)?;
        let up = self.vec3(span.clone(), "camera.up", c.up)?;
        if let Err((field, message)) = super::frames::check_fov(c.fov) {
            return Err(self.invalid(span, format!("camera.{field}"), message));
        }
        let m = self.transform(span.clone(), "camera.transform", &c.transform)?;
        super::frames::camera(
            transform::point(&m, position),
            transform::vector(&m, look_at - position),
            transform::vector(&m, up),
            c.fov,
        )
        .map_err(|(field, message)| self.invalid(span, format!("camera.{field}"), message))
    }

    /// `[sampling]`, checked.
    pub(super) fn sampling(&self, s: &file::SamplingSection) -> Result<SamplingSettings> {
        let loc = Location::file(self.path);
        let mut out = SamplingSettings::default();
        if let Some(name) = &s.sampler {
            out.sampler = SamplerKind::from_name(name).ok_or_else(|| {
                Error::invalid(
                    loc.clone(),
                    "sampling.sampler",
                    format!(
                        "unknown sampler `{name}` (one of {})",
                        SamplerKind::NAMES.join(", ")
                    ),
                )
            })?;
        }
        if let Some(name) = &s.filter {
            out.filter = FilterKind::from_name(name).ok_or_else(|| {
                Error::invalid(
                    loc.clone(),
                    "sampling.filter",
                    format!(
                        "unknown filter `{name}` (one of {})",
                        FilterKind::NAMES.join(", ")
                    ),
                )
            })?;
        }
        if let Some(spp) = s.spp {
            out.spp = check_spp(spp).map_err(|m| Error::invalid(loc.clone(), "sampling.spp", m))?;
        }
        if let Some(r) = s.radius {
            out.radius =
                check_radius(r).map_err(|m| Error::invalid(loc.clone(), "sampling.radius", m))?;
        }
        if let Some(sigma) = s.sigma {
            if !(sigma.is_finite() && sigma > 0.0) {
                return Err(Error::invalid(
                    loc,
                    "sampling.sigma",
                    format!("must be positive (got {sigma})"),
                ));
            }
            out.sigma = sigma;
        }
        if let Some(seed) = s.seed {
            out.seed = u32::try_from(seed).map_err(|_| {
                Error::invalid(
                    loc.clone(),
                    "sampling.seed",
                    format!("must be from 0 to {} (got {seed})", u32::MAX),
                )
            })?;
        }
        if let Some([a, b]) = s.halton_bases {
            for (k, base) in [a, b].into_iter().enumerate() {
                if !is_small_prime(base) {
                    return Err(Error::invalid(
                        loc.clone(),
                        format!("sampling.halton_bases[{k}]"),
                        format!("must be a prime below 100 (got {base})"),
                    ));
                }
            }
            if a == b {
                return Err(Error::invalid(
                    loc,
                    "sampling.halton_bases",
                    "the two bases must differ",
                ));
            }
            out.halton_bases = [a as u32, b as u32];
        }
        // A scene that names a sampler but no spp gets a useful number of samples.
        if s.spp.is_none() && s.sampler.is_some() && out.sampler != SamplerKind::Center {
            out.spp = 16;
        }
        Ok(out)
    }
}

/// The texture filter of a scene-file name, or the message for an unknown one.
pub(super) fn texture_filter(name: &str) -> Result<TextureFilter, String> {
    TextureFilter::from_name(name).ok_or_else(|| {
        format!(
            "unknown texture filter `{name}` (one of {})",
            TextureFilter::NAMES.join(", ")
        )
    })
}

/// Whether `n` is a prime below 100 (a Halton base).
fn is_small_prime(n: i64) -> bool {
    (2..100).contains(&n) && (2..n).take_while(|d| d * d <= n).all(|d| n % d != 0)
}
