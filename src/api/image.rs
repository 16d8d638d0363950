//! A rendered image in memory: linear RGB, its sRGB encoding, the AOVs, and saving it
//! the way `strahl render` writes files.

use crate::error::Result;
use crate::film::{Aovs, linear_to_srgb8};
use crate::output::{ImageWriter, OutputSpec};
use crate::tile::{Film, Window};
use std::path::Path;

/// A rendered image: row-major pixels from the top left.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    width: u32,
    height: u32,
    film: Film,
    linear: Vec<[f32; 3]>,
}

impl Image {
    /// The image of a finished film.
    pub(crate) fn from_film(width: u32, height: u32, film: Film) -> Self {
        let linear = film.radiance();
        Self {
            width,
            height,
            film,
            linear,
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Linear RGB of every pixel, row-major (what EXR and HDR files hold).
    pub fn pixels(&self) -> &[[f32; 3]] {
        &self.linear
    }

    /// Linear RGB of pixel (x, y), from the top left.
    pub fn pixel(&self, x: u32, y: u32) -> [f32; 3] {
        self.linear[(y * self.width + x) as usize]
    }

    /// 8-bit sRGB, three bytes a pixel, row-major (what PNG files hold).
    pub fn to_srgb8(&self) -> Vec<u8> {
        self.linear
            .iter()
            .flat_map(|p| p.map(linear_to_srgb8))
            .collect()
    }

    /// Whether the AOVs were rendered ([`RenderOptions::aovs`](super::RenderOptions::aovs)).
    pub fn has_aovs(&self) -> bool {
        !self.film.aovs.is_empty()
    }

    /// Distance along the camera ray to the first hit per pixel (infinite where nothing
    /// was hit); `None` without AOVs.
    pub fn depth(&self) -> Option<Vec<f32>> {
        self.resolved(|r| r.0)
    }

    /// Shading normal of the first hit per pixel; `None` without AOVs.
    pub fn normal(&self) -> Option<Vec<[f32; 3]>> {
        self.resolved(|r| r.1)
    }

    /// Diffuse colour (times texture) of the first hit per pixel; `None` without AOVs.
    pub fn albedo(&self) -> Option<Vec<[f32; 3]>> {
        self.resolved(|r| r.2)
    }

    fn resolved<T>(&self, pick: impl Fn((f32, [f32; 3], [f32; 3])) -> T) -> Option<Vec<T>> {
        self.has_aovs().then(|| {
            self.film
                .pixels
                .iter()
                .zip(&self.film.aovs)
                .map(|(p, a)| pick(a.resolve(p.weight)))
                .collect()
        })
    }

    /// Write the image to `path` as `strahl render -o PATH` would: PNG (8-bit sRGB), EXR
    /// (32-bit float, AOVs as channels) or HDR by the extension; with AOVs, PNG and HDR
    /// get `NAME.depth.png` and the like beside them. Written to a temporary file and
    /// renamed, so an old file is replaced only by a complete new one.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let aovs = if self.has_aovs() {
            Aovs {
                depth: true,
                normal: true,
                albedo: true,
            }
        } else {
            Aovs::default()
        };
        let spec = OutputSpec {
            path: path.as_ref().to_path_buf(),
            image: (self.width, self.height),
            window: Window::full(self.width, self.height),
            film: false,
            aovs,
            identity: None,
        };
        let mut writer = ImageWriter::create(&spec)?;
        writer.push_film(&self.film)?;
        writer.finish()
    }
}
