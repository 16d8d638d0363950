//! Scenes: the TOML scene file, its meshes and textures, checked and resolved into world
//! space. See `docs/scene-format.md` for every key.
//!
//! How a scene file becomes a [`Scene`]:
//! - [`file`]: the file's sections as serde reads them ([`chunks`] parses many
//!   `[[objects]]` in parallel pieces);
//! - the resolver (`resolve.rs`, with `sections.rs`, `lights.rs`, `materials.rs`,
//!   `objects.rs`, [`models`]) checks every value and builds the [`model`] types;
//! - `position.rs` locates errors (file, line, column) from toml's spans.

pub mod bounds;
mod chunks;
pub mod file;
pub mod flatten;
pub mod frames;
pub mod gltf;
pub mod gltf_accessor;
pub mod gltf_material;
mod lights;
pub mod limits;
mod materials;
pub mod mip;
pub mod model;
pub mod models;
pub mod obj;
mod obj_lines;
mod obj_mtl;
mod objects;
pub mod ply;
mod position;
mod resolve;
mod sections;
pub mod smooth;
pub mod spans;
pub mod texture;
pub mod transform;
pub mod warnings;

pub use bounds::{
    MAX_DEPTH, MAX_IMAGE_PIXELS, MAX_IMAGE_SIDE, MAX_SPP, check_image_size, check_radius, check_spp,
};
pub use mip::TextureFilter;
pub use model::{
    Camera, ImageSettings, Light, Material, MaterialDesc, Mesh, Scene, SceneObject, Shape,
};
pub use texture::Texture;

use crate::error::{Error, Result};
use chunks::Parsed;
use position::toml_error;
use resolve::Resolver;
use std::path::Path;

impl Scene {
    /// Read and check a scene file.
    pub fn load(path: &Path) -> Result<Self> {
        let text =
            limits::read_text(path, limits::Input::Scene).map_err(|e| Error::read(path, e))?;
        Self::from_toml(&text, path)
    }

    /// Check and resolve a scene from TOML text; `path` names it in messages, and
    /// relative file paths resolve against its folder.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self> {
        let file = match chunks::parse(text) {
            Parsed::File(file) => *file,
            Parsed::ObjectError(base, e) => return Err(toml_error(text, path, base, &e)),
            Parsed::Whole => toml::from_str(text).map_err(|e| {
                // An error inside the n-th `[[objects]]` table carries the span of the
                // first: parsed alone, the failing table gives its own.
                match chunks::object_error(text) {
                    Some((base, e)) => toml_error(text, path, base, &e),
                    None => toml_error(text, path, 0, &e),
                }
            })?,
        };
        Resolver::new(text, path).resolve(file)
    }
}
