//! `[materials.NAME]` and the textures they load: checked values, shared texture files,
//! the default material.

use super::Texture;
use super::file;
use super::model::{Material, MaterialDesc};
use super::resolve::{Resolver, list_or_none};
use super::sections::texture_filter;
use crate::error::{Error, Location, Result};
use glam::{Vec2, Vec3};
use std::ops::Range;
use std::path::Path;

impl Resolver<'_> {
    /// The values of a material section, checked (`field` names it in messages); texture
    /// paths resolve against the scene's folder.
    pub(super) fn material_desc(
        &mut self,
        span: Range<usize>,
        field: &str,
        m: &file::MaterialSection,
    ) -> Result<MaterialDesc> {
        let mut d = MaterialDesc::default();
        let color = |this: &Self, v: Option<[f32; 3]>, key: &str| -> Result<Option<Vec3>> {
            match v {
                None => Ok(None),
                Some(v) => {
                    let v = this.vec3(span.clone(), &format!("{field}.{key}"), v)?;
                    if v.min_element() < 0.0 {
                        return Err(this.invalid(
                            span.clone(),
                            format!("{field}.{key}"),
                            format!("must not be negative (got {:?})", v.to_array()),
                        ));
                    }
                    Ok(Some(v))
                }
            }
        };
        if let Some(emission) = color(self, m.emission, "emission")? {
            d.emission = emission;
        }
        if let Some(diffuse) = color(self, m.diffuse, "diffuse")? {
            d.diffuse = diffuse;
            d.ambient = diffuse;
        }
        if let Some(ambient) = color(self, m.ambient, "ambient")? {
            d.ambient = ambient;
        }
        if let Some(specular) = color(self, m.specular, "specular")? {
            d.specular = specular;
        }
        let scalar = |this: &Self,
                      v: Option<f32>,
                      key: &str,
                      range: Range<f32>,
                      closed: bool|
         -> Result<Option<f32>> {
            match v {
                None => Ok(None),
                Some(x) => {
                    let ok = x.is_finite()
                        && x >= range.start
                        && (if closed {
                            x <= range.end
                        } else {
                            x < range.end
                        });
                    if !ok {
                        let upper = if range.end.is_infinite() {
                            String::new()
                        } else {
                            format!(" and at most {}", range.end)
                        };
                        return Err(this.invalid(
                            span.clone(),
                            format!("{field}.{key}"),
                            format!("must be at least {}{upper} (got {x})", range.start),
                        ));
                    }
                    Ok(Some(x))
                }
            }
        };
        if let Some(s) = scalar(self, m.shininess, "shininess", 0.0..f32::INFINITY, false)? {
            d.shininess = s;
        }
        if let Some(r) = scalar(self, m.reflect, "reflect", 0.0..1.0, true)? {
            d.reflect = r;
        }
        if let Some(t) = scalar(self, m.transparency, "transparency", 0.0..1.0, true)? {
            d.transparency = t;
        }
        if d.reflect + d.transparency > 1.0 + 1e-6 {
            return Err(self.invalid(
                span,
                format!("{field}.reflect"),
                format!(
                    "reflect + transparency must be at most 1 (got {} + {})",
                    d.reflect, d.transparency
                ),
            ));
        }
        if let Some(ior) = m.ior {
            if !(ior.is_finite() && ior > 0.0) {
                return Err(self.invalid(
                    span,
                    format!("{field}.ior"),
                    format!("must be positive (got {ior})"),
                ));
            }
            d.ior = ior;
        }
        if let Some(s) = m.bump_strength {
            if !s.is_finite() {
                return Err(self.invalid(
                    span,
                    format!("{field}.bump_strength"),
                    format!("must be finite (got {s})"),
                ));
            }
            d.bump_strength = s;
        }
        if let Some([su, sv]) = m.uv_scale {
            if !(su.is_finite() && sv.is_finite()) || su == 0.0 || sv == 0.0 {
                return Err(self.invalid(
                    span,
                    format!("{field}.uv_scale"),
                    format!("must be finite and not zero (got [{su}, {sv}])"),
                ));
            }
            d.uv_scale = Vec2::new(su, sv);
        }
        if let Some([ou, ov]) = m.uv_offset {
            if !(ou.is_finite() && ov.is_finite()) {
                return Err(self.invalid(
                    span,
                    format!("{field}.uv_offset"),
                    format!("must be finite (got [{ou}, {ov}])"),
                ));
            }
            d.uv_offset = Vec2::new(ou, ov);
        }
        if let Some(r) = m.uv_rotation {
            if !r.is_finite() {
                return Err(self.invalid(
                    span,
                    format!("{field}.uv_rotation"),
                    format!("must be finite (got {r})"),
                ));
            }
            d.uv_rotation = r.to_radians();
        }
        if let Some(s) = m.normal_scale {
            if !s.is_finite() {
                return Err(self.invalid(
                    span,
                    format!("{field}.normal_scale"),
                    format!("must be finite (got {s})"),
                ));
            }
            d.normal_scale = s;
        }
        if let Some(name) = &m.texture_filter {
            d.texture_filter = Some(texture_filter(name).map_err(|msg| {
                self.invalid(span.clone(), format!("{field}.texture_filter"), msg)
            })?);
        }
        d.texture = m.texture.as_ref().map(|t| self.folder.join(t));
        d.bump = m.bump.as_ref().map(|t| self.folder.join(t));
        d.normal_map = m.normal_map.as_ref().map(|t| self.folder.join(t));
        Ok(d)
    }

    /// Add a material under `name`, loading its textures; its index.
    pub(super) fn add_material(
        &mut self,
        name: String,
        desc: MaterialDesc,
        span: Range<usize>,
    ) -> Result<u32> {
        let field = |k: &str| format!("materials.{name}.{k}");
        let location = self.at(span);
        let texture = match &desc.texture {
            Some(p) => Some(self.texture(p, true, &location, &field("texture"))?),
            None => None,
        };
        let bump = match &desc.bump {
            Some(p) => Some(self.texture(p, false, &location, &field("bump"))?),
            None => None,
        };
        let normal_map = match &desc.normal_map {
            Some(p) => Some(self.texture(p, false, &location, &field("normal_map"))?),
            None => None,
        };
        let index = self.materials.len() as u32;
        self.material_index.insert(name.clone(), index);
        self.materials.push(Material {
            name,
            desc,
            texture,
            bump,
            normal_map,
        });
        Ok(index)
    }

    /// Load a texture file once per path and colour space; its index.
    fn texture(
        &mut self,
        path: &Path,
        srgb: bool,
        location: &Location,
        field: &str,
    ) -> Result<usize> {
        if let Some(&i) = self.texture_index.get(&(path.to_path_buf(), srgb)) {
            return Ok(i);
        }
        let texture = Texture::load(path, srgb, location).map_err(|e| match e {
            Error::Invalid {
                location, message, ..
            } => Error::Invalid {
                location,
                field: field.to_string(),
                message,
            },
            other => other,
        })?;
        let index = self.textures.len();
        self.textures.push(texture);
        self.texture_index.insert((path.to_path_buf(), srgb), index);
        Ok(index)
    }

    /// The index of the material called `name`, or an error listing the defined ones.
    pub(super) fn material_named(
        &self,
        name: &str,
        span: Range<usize>,
        field: &str,
    ) -> Result<u32> {
        self.material_index.get(name).copied().ok_or_else(|| {
            let mut known: Vec<&str> = self
                .material_index
                .keys()
                .map(String::as_str)
                .filter(|k| !k.contains(':'))
                .collect();
            known.sort_unstable();
            self.invalid(
                span,
                field,
                format!(
                    "unknown material `{name}` (defined: {})",
                    list_or_none(&known)
                ),
            )
        })
    }

    /// The default material, added the first time an object needs it.
    pub(super) fn default_material(&mut self) -> u32 {
        if let Some(m) = self.default_material {
            return m;
        }
        let index = self.materials.len() as u32;
        self.materials.push(Material {
            name: "<default>".into(),
            desc: MaterialDesc::default(),
            texture: None,
            bump: None,
            normal_map: None,
        });
        self.default_material = Some(index);
        index
    }
}
