//! The library's public face: a [`Scene`] (from a file, TOML text or a [`SceneBuilder`]),
//! a [`Renderer`] on a [`Backend`], and the [`Image`] it returns. Everything else in the
//! crate is internal.

mod builder;
mod image;
mod render;
mod types;

pub use builder::SceneBuilder;
pub use image::Image;
pub use render::{Backend, Cancel, RenderOptions, Renderer};
pub use types::{Camera, Light, Material, MaterialId, Mesh, MeshId};

use crate::error::{Error, Result};
use std::path::Path;

/// A scene, checked and resolved, ready to render.
#[derive(Clone, Debug)]
pub struct Scene {
    pub(crate) inner: crate::scene::Scene,
}

impl Scene {
    /// Read and check a scene file (`.toml`), or a bare model (`.obj`, `.gltf`, `.glb`,
    /// `.ply`) framed by a camera and lights placed from its bounds, as `strahl render
    /// MODEL` does.
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let inner = if crate::scene::models::is_model(path) {
            crate::model::bare_scene(path, &crate::model::BareOptions::default())?
        } else {
            crate::scene::Scene::load(path)?
        };
        Ok(Self { inner })
    }

    /// Check and resolve a scene from TOML text; `path` names it in messages, and
    /// relative file paths in it resolve against its folder.
    pub fn from_toml(text: &str, path: impl AsRef<Path>) -> Result<Self> {
        Ok(Self {
            inner: crate::scene::Scene::from_toml(text, path.as_ref())?,
        })
    }

    /// A builder for a scene in code.
    pub fn builder() -> SceneBuilder {
        SceneBuilder::new()
    }

    /// The image size, width by height.
    pub fn size(&self) -> (u32, u32) {
        (self.inner.image.width, self.inner.image.height)
    }

    /// Render at another size (the camera's vertical field of view stays).
    pub fn set_size(&mut self, width: u32, height: u32) -> Result<()> {
        crate::scene::check_image_size(width, height).map_err(|message| Error::Argument {
            flag: "size".into(),
            message,
        })?;
        self.inner.image.width = width;
        self.inner.image.height = height;
        Ok(())
    }

    /// Samples per pixel.
    pub fn samples_per_pixel(&self) -> u32 {
        self.inner.sampling.spp
    }

    /// Render with `spp` samples per pixel (1 to the scene format's limit).
    pub fn set_samples_per_pixel(&mut self, spp: u32) -> Result<()> {
        self.inner.sampling.spp =
            crate::scene::check_spp(spp as i64).map_err(|message| Error::Argument {
                flag: "samples per pixel".into(),
                message,
            })?;
        Ok(())
    }

    /// Most bounces of reflection and refraction.
    pub fn max_depth(&self) -> u32 {
        self.inner.image.max_depth
    }

    /// Trace reflection and refraction to at most `depth` bounces (0 to 16).
    pub fn set_max_depth(&mut self, depth: u32) -> Result<()> {
        if depth > crate::scene::MAX_DEPTH {
            return Err(Error::Argument {
                flag: "max depth".into(),
                message: format!("{depth} is over {}", crate::scene::MAX_DEPTH),
            });
        }
        self.inner.image.max_depth = depth;
        Ok(())
    }

    /// Triangles in the scene, every instance counted.
    pub fn triangle_count(&self) -> u64 {
        self.inner.triangle_count()
    }
}
