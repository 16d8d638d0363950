//! glTF materials, images, cameras and lights mapped onto strahl's scene model (the
//! mapping is documented in `docs/scene-format.md`, "glTF").

use super::gltf::{GltfCamera, error, read_uri};
use super::obj::MtlMaterial;
use super::texture::MAX_TEXTURE_SIDE;
use super::{Camera, Light, MaterialDesc, Texture};
use crate::error::Result;
use glam::{Mat4, Vec3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The images that materials use, decoded once each (an image used as colour and as
/// data is decoded twice, once per encoding).
pub struct Images<'a> {
    path: &'a Path,
    folder: &'a Path,
    doc: &'a gltf::Document,
    buffers: &'a [Vec<u8>],
    decoded: HashMap<(usize, bool), PathBuf>,
    textures: Vec<(PathBuf, Texture)>,
}

impl<'a> Images<'a> {
    /// No image decoded yet.
    pub fn new(
        path: &'a Path,
        folder: &'a Path,
        doc: &'a gltf::Document,
        buffers: &'a [Vec<u8>],
    ) -> Self {
        Self {
            path,
            folder,
            doc,
            buffers,
            decoded: HashMap::new(),
            textures: Vec::new(),
        }
    }

    /// The decoded images, under their names (`file.glb#images[3]`, `#srgb` for colour).
    pub fn into_textures(self) -> Vec<(PathBuf, Texture)> {
        self.textures
    }

    /// The name under which texture `info`'s image is decoded (`srgb` for colour).
    fn image(&mut self, texture: &gltf::Texture, srgb: bool) -> Result<PathBuf> {
        let image = texture.source();
        let i = image.index();
        if let Some(p) = self.decoded.get(&(i, srgb)) {
            return Ok(p.clone());
        }
        let what = format!("images[{i}]");
        let bytes = match image.source() {
            gltf::image::Source::View { view, .. } => {
                let data = &self.buffers[view.buffer().index()];
                let range = view.offset()..view.offset().saturating_add(view.length());
                data.get(range).map(<[u8]>::to_vec).ok_or_else(|| {
                    error(
                        self.path,
                        format!(
                            "{what}: bufferViews[{}] lies outside its buffer",
                            view.index()
                        ),
                    )
                })?
            }
            gltf::image::Source::Uri { uri, .. } => read_uri(uri, self.folder, self.path)
                .map_err(|m| error(self.path, format!("{what}: {m}")))?,
        };
        let decoded = image::load_from_memory(&bytes)
            .map_err(|e| error(self.path, format!("{what} is not a readable image: {e}")))?;
        let mut rgba = decoded.to_rgba8();
        if rgba.width() == 0 || rgba.height() == 0 {
            return Err(error(self.path, format!("{what} has no pixels")));
        }
        if rgba.width() > MAX_TEXTURE_SIDE || rgba.height() > MAX_TEXTURE_SIDE {
            let scale = MAX_TEXTURE_SIDE as f64 / rgba.width().max(rgba.height()) as f64;
            let w = ((rgba.width() as f64 * scale) as u32).max(1);
            let h = ((rgba.height() as f64 * scale) as u32).max(1);
            log::warn!(
                "{}: {what}: {}x{} texture downscaled to {w}x{h}",
                self.path.display(),
                rgba.width(),
                rgba.height()
            );
            rgba = image::imageops::resize(&rgba, w, h, image::imageops::FilterType::Triangle);
        }
        let name = PathBuf::from(format!(
            "{}#{what}{}",
            self.path.display(),
            if srgb { "" } else { "#linear" }
        ));
        let texture = Texture::from_rgba8(
            name.clone(),
            rgba.width(),
            rgba.height(),
            rgba.as_raw(),
            srgb,
        );
        let _ = self.doc;
        self.textures.push((name.clone(), texture));
        self.decoded.insert((i, srgb), name.clone());
        Ok(name)
    }
}

impl Images<'_> {
    /// The mean linear colour of a decoded image.
    fn mean(&self, name: &Path) -> Vec3 {
        let Some((_, t)) = self.textures.iter().find(|(n, _)| n == name) else {
            return Vec3::ONE;
        };
        let decode = |c: u8| {
            let x = c as f32 / 255.0;
            if !t.srgb {
                x
            } else if x <= 0.04045 {
                x / 12.92
            } else {
                ((x + 0.055) / 1.055).powf(2.4)
            }
        };
        let sum = t.texels.iter().fold(Vec3::ZERO, |s, &p| {
            let [r, g, b, _] = p.to_le_bytes();
            s + Vec3::new(decode(r), decode(g), decode(b))
        });
        sum / t.texels.len().max(1) as f32
    }
}

/// Map a glTF material onto strahl's (see the mapping in `docs/scene-format.md`).
pub fn material(m: &gltf::Material, images: &mut Images) -> Result<MtlMaterial> {
    let pbr = m.pbr_metallic_roughness();
    let [r, g, b, _alpha] = pbr.base_color_factor();
    let base = Vec3::new(r, g, b).max(Vec3::ZERO);
    let metallic = pbr.metallic_factor().clamp(0.0, 1.0);
    let roughness = pbr.roughness_factor().clamp(0.0, 1.0);
    let mut d = MaterialDesc::default();
    d.diffuse = base * (1.0 - metallic);
    d.ambient = d.diffuse;
    // Phong from metallic/roughness: the lobe width of alpha = roughness^2 as a Blinn
    // exponent 2/alpha^2 - 2, a quarter of that for Phong's R.V, and the peak of a
    // normalized lobe ((n + 8) / 8) times the reflectance at normal incidence.
    let alpha = (roughness * roughness).max(1e-3);
    let blinn = (2.0 / (alpha * alpha) - 2.0).clamp(0.0, 4096.0);
    d.shininess = (blinn / 4.0).clamp(1.0, 1024.0);
    let f0 = Vec3::splat(0.04).lerp(base, metallic);
    d.specular = (f0 * (blinn + 8.0) / 8.0).min(Vec3::ONE);
    d.reflect = metallic * (1.0 - roughness) * (1.0 - roughness);
    let transmission = m.transmission().map_or(0.0, |t| t.transmission_factor());
    d.transparency = (transmission.clamp(0.0, 1.0) * (1.0 - metallic)).min(1.0 - d.reflect);
    if let Some(ior) = m.ior().filter(|i| i.is_finite() && *i > 0.0) {
        d.ior = ior;
    }
    if let Some(info) = pbr.base_color_texture() {
        if info.tex_coord() != 0 {
            log::warn!(
                "{}: materials[{}]: texture coordinate sets other than 0 are not supported; set 0 is used",
                images.path.display(),
                m.index().unwrap_or(0)
            );
        }
        d.texture = Some(images.image(&info.texture(), true)?);
        if let Some(t) = info.texture_transform() {
            uv_transform(&mut d, &t);
        }
    }
    if let Some(normal) = m.normal_texture() {
        d.normal_map = Some(images.image(&normal.texture(), false)?);
        let scale = normal.scale();
        if scale.is_finite() {
            d.normal_scale = scale;
        }
    }
    let emissive = Vec3::from(m.emissive_factor());
    if emissive.is_finite() && emissive.max_element() > 0.0 {
        d.emission = emissive.max(Vec3::ZERO);
        if let Some(info) = m.emissive_texture() {
            // strahl's emission is one colour: the factor times the texture's mean.
            let name = images.image(&info.texture(), true)?;
            d.emission *= images.mean(&name);
        }
    }
    let name = m
        .name()
        .map(str::to_string)
        .unwrap_or_else(|| format!("materials[{}]", m.index().unwrap_or(0)));
    Ok(MtlMaterial { name, desc: d })
}

/// A KHR_texture_transform (in glTF's texture space, v down) as strahl's uv_offset,
/// uv_rotation and uv_scale (v up: strahl's v is 1 − glTF's v, set at load). With
/// F(u, v) = (u, 1 − v), strahl's transform is F ∘ (T + R(r)·S) ∘ F, which is
/// `(T.x + sin r·s.y, 1 − T.y − cos r·s.y) + R(−r)·S`.
pub fn uv_transform(d: &mut MaterialDesc, t: &gltf::texture::TextureTransform) {
    let [tx, ty] = t.offset();
    let r = t.rotation();
    let [sx, sy] = t.scale();
    if ![tx, ty, r, sx, sy].iter().all(|x| x.is_finite()) || sx == 0.0 || sy == 0.0 {
        return;
    }
    d.uv_scale = glam::Vec2::new(sx, sy);
    d.uv_rotation = -r;
    d.uv_offset = glam::Vec2::new(tx + r.sin() * sy, 1.0 - ty - r.cos() * sy);
}

/// A perspective camera at a node's world matrix (orthographic cameras are skipped with
/// a warning by the caller's absence of a result).
pub fn camera(c: &gltf::Camera, world: &Mat4) -> Option<GltfCamera> {
    let gltf::camera::Projection::Perspective(p) = c.projection() else {
        return None;
    };
    let position = world.transform_point3(Vec3::ZERO);
    let forward = world.transform_vector3(-Vec3::Z);
    let up = world.transform_vector3(Vec3::Y);
    let fov = p.yfov().to_degrees();
    if !(position.is_finite() && forward.length_squared() > 0.0 && fov > 0.0 && fov < 180.0) {
        return None;
    }
    let forward = forward.normalize();
    let right = forward.cross(up);
    if right.length_squared() < 1e-12 {
        return None;
    }
    let up = right.normalize().cross(forward);
    Some(GltfCamera {
        name: c
            .name()
            .map(str::to_string)
            .unwrap_or_else(|| format!("cameras[{}]", c.index())),
        camera: Camera {
            position,
            forward,
            up,
            fov,
        },
        aspect: p.aspect_ratio().filter(|a| a.is_finite() && *a > 0.0),
    })
}

/// A `KHR_lights_punctual` light at a node's world matrix: the colour times the
/// intensity; point lights fall off with the squared distance, as glTF's do.
pub fn light(l: &gltf::khr_lights_punctual::Light, world: &Mat4, path: &Path) -> Option<Light> {
    use gltf::khr_lights_punctual::Kind;
    let color = Vec3::from(l.color()) * l.intensity();
    if !color.is_finite() || color.min_element() < 0.0 {
        log::warn!(
            "{}: lights[{}]: colour times intensity is not a non-negative number; skipped",
            path.display(),
            l.index()
        );
        return None;
    }
    let position = world.transform_point3(Vec3::ZERO);
    let direction = world.transform_vector3(-Vec3::Z).normalize_or_zero();
    match l.kind() {
        Kind::Point => Some(Light::Point {
            position,
            color,
            inverse_square: true,
        }),
        Kind::Directional if direction != Vec3::ZERO => {
            Some(Light::Directional { direction, color })
        }
        Kind::Directional => None,
        Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } if direction != Vec3::ZERO => {
            let outer = outer_cone_angle.clamp(1e-4, std::f32::consts::FRAC_PI_2);
            Some(Light::Spot {
                position,
                direction,
                color,
                inverse_square: true,
                inner_angle: inner_cone_angle.clamp(0.0, outer),
                outer_angle: outer,
            })
        }
        Kind::Spot { .. } => None,
    }
}
