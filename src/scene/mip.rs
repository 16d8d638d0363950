//! Texture filtering: the filter a material's textures use, and their mip chains.

/// How a material's textures are looked up.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TextureFilter {
    /// Mip-mapped: bilinear in the two levels nearest the ray cone's footprint, blended.
    #[default]
    Trilinear,
    /// Bilinear in the full-size image only (no mip maps), as before filtering existed.
    Bilinear,
}

impl TextureFilter {
    /// The names of the scene format, in order.
    pub const NAMES: [&'static str; 2] = ["trilinear", "bilinear"];

    /// The filter of a scene-file name.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "trilinear" => Some(Self::Trilinear),
            "bilinear" => Some(Self::Bilinear),
            _ => None,
        }
    }
}
