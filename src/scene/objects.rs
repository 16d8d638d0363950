//! `[[objects]]`: analytic primitives, triangles, meshes, glTF scenes and instances,
//! each placed by its `transform`.

use super::file::{self, ObjectSection};
use super::model::{Mesh, SceneObject, Shape};
use super::resolve::{Placed, Resolver, list_or_none};
use super::{frames, models, transform};
use crate::error::Result;
use glam::{Mat4, Vec2, Vec3};
use std::collections::HashMap;
use std::ops::Range;
use toml::Spanned;

impl Resolver<'_> {
    /// Check object `i` and add it to `out`; `mesh_index` finds `[meshes]` by name.
    pub(super) fn object(
        &mut self,
        i: usize,
        o: &Spanned<ObjectSection>,
        mesh_index: &HashMap<String, usize>,
        out: &mut Placed,
    ) -> Result<()> {
        let span = o.span();
        let line = self.lines.line(span.start);
        let field = |k: &str| format!("objects[{i}].{k}");
        let (material, steps) = object_common(o.get_ref());
        let object_to_world = self.transform(span.clone(), &field("transform"), steps)?;
        let material = match material {
            Some(name) => Some(self.material_named(name, span.clone(), &field("material"))?),
            None => None,
        };
        let mut place = |shape: Shape, frame: Mat4, default_ok: bool, this: &mut Self| {
            let material = match material {
                Some(m) => Some(m),
                None if default_ok => None,
                None => Some(this.default_material()),
            };
            out.objects.push(SceneObject {
                shape,
                object_to_world: object_to_world * frame,
                material,
                line,
            });
        };
        match o.get_ref() {
            ObjectSection::Sphere { center, radius, .. } => {
                let c = self.vec3(span.clone(), &field("center"), *center)?;
                let r = self.positive(span.clone(), &field("radius"), *radius)?;
                place(Shape::Sphere, frames::sphere(c, r), false, self);
            }
            ObjectSection::Cylinder {
                base,
                top,
                radius,
                caps,
                ..
            } => {
                let b = self.vec3(span.clone(), &field("base"), *base)?;
                let t = self.vec3(span.clone(), &field("top"), *top)?;
                let r = self.positive(span.clone(), &field("radius"), *radius)?;
                let frame = frames::cylinder(b, t, r)
                    .map_err(|(f, m)| self.invalid(span.clone(), field(f), m))?;
                place(Shape::Cylinder { caps: *caps }, frame, false, self);
            }
            ObjectSection::Quad {
                corner,
                edge_u,
                edge_v,
                ..
            } => {
                let c = self.vec3(span.clone(), &field("corner"), *corner)?;
                let u = self.vec3(span.clone(), &field("edge_u"), *edge_u)?;
                let v = self.vec3(span.clone(), &field("edge_v"), *edge_v)?;
                let frame = frames::quad(c, u, v)
                    .map_err(|(f, m)| self.invalid(span.clone(), field(f), m))?;
                place(Shape::Quad, frame, false, self);
            }
            ObjectSection::Plane { point, normal, .. } => {
                let p = self.vec3(span.clone(), &field("point"), *point)?;
                let n = self.vec3(span.clone(), &field("normal"), *normal)?;
                let frame = frames::plane(p, n)
                    .map_err(|(f, m)| self.invalid(span.clone(), field(f), m))?;
                place(Shape::Plane, frame, false, self);
            }
            ObjectSection::Triangle { vertices, .. } => {
                let mut corners = [Vec3::ZERO; 3];
                for (k, v) in vertices.iter().enumerate() {
                    corners[k] = self.vec3(span.clone(), &field(&format!("vertices[{k}]")), *v)?;
                }
                let material = material.unwrap_or_else(|| self.default_material());
                let tri = Mesh {
                    positions: corners.to_vec(),
                    normals: vec![Vec3::ZERO; 3],
                    uvs: vec![Vec2::ZERO, Vec2::X, Vec2::Y],
                    triangles: vec![[0, 1, 2]],
                    materials: vec![material],
                    ..Default::default()
                };
                out.world_mesh.append_transformed(&tri, &object_to_world);
            }
            ObjectSection::Mesh {
                file: obj,
                smooth,
                smooth_angle,
                ..
            }
            | ObjectSection::Gltf {
                file: obj,
                smooth,
                smooth_angle,
                ..
            } => {
                let obj_path = self.folder.join(obj);
                let mesh = self.load_model(&obj_path, span.clone(), &field("file"))?;
                let mut mesh = self.smoothed(
                    mesh,
                    *smooth,
                    *smooth_angle,
                    span.clone(),
                    &format!("objects[{i}]"),
                )?;
                if let ObjectSection::Gltf { camera: wanted, .. } = o.get_ref() {
                    let (cameras, glights) = self.model_extras(&obj_path);
                    out.lights.extend(
                        glights
                            .iter()
                            .map(|l| models::place_light(l, &object_to_world)),
                    );
                    let picked = models::pick_camera(&cameras, wanted.as_deref())
                        .map_err(|m| self.invalid(span.clone(), field("camera"), m))?
                        .and_then(|c| models::place_camera(&c, &object_to_world));
                    match (&out.camera, wanted, picked) {
                        (Some(_), Some(_), Some(_)) if out.scene_camera => {
                            return Err(self.invalid(
                                span,
                                field("camera"),
                                "names a glTF camera, but the scene has a [camera] too",
                            ));
                        }
                        (None, _, Some(c)) | (Some(_), Some(_), Some(c)) => out.camera = Some(c),
                        _ => {}
                    }
                }
                if let Some(m) = material {
                    mesh.materials.iter_mut().for_each(|x| *x = m);
                }
                out.world_mesh.append_transformed(&mesh, &object_to_world);
            }
            ObjectSection::Instance { mesh, .. } => {
                let Some(&index) = mesh_index.get(mesh) else {
                    let known: Vec<&str> = mesh_index.keys().map(String::as_str).collect();
                    return Err(self.invalid(
                        span,
                        field("mesh"),
                        format!(
                            "unknown mesh `{mesh}` (defined in [meshes]: {})",
                            list_or_none(&known)
                        ),
                    ));
                };
                place(Shape::Instance { mesh: index }, Mat4::IDENTITY, true, self);
            }
        }
        Ok(())
    }

    /// The placement a `transform` list composes, checked to be finite, affine and
    /// invertible.
    pub(super) fn transform(
        &self,
        span: Range<usize>,
        field: &str,
        steps: &[file::TransformStep],
    ) -> Result<Mat4> {
        for (k, step) in steps.iter().enumerate() {
            let values: &[f32] = match step {
                file::TransformStep::Scale(file::ScaleValue::Uniform(s)) => std::slice::from_ref(s),
                file::TransformStep::Scale(file::ScaleValue::PerAxis(s)) => s,
                file::TransformStep::Rotate(r) => r,
                file::TransformStep::Translate(t) => t,
                file::TransformStep::Matrix(m) => m,
            };
            if values.iter().any(|x| !x.is_finite()) {
                return Err(self.invalid(
                    span,
                    format!("{field}[{k}]"),
                    format!("must be finite (got {values:?})"),
                ));
            }
        }
        let m = transform::compose(steps);
        if !transform::is_affine(&m) {
            return Err(self.invalid(
                span,
                field,
                "the matrix's last row must be 0, 0, 0, 1 (projective placement is not supported)",
            ));
        }
        if !transform::is_invertible(&m) {
            return Err(self.invalid(span, field, "the transform is singular (a scale of zero?)"));
        }
        Ok(m)
    }

    /// A vector value, checked to be finite.
    pub(super) fn vec3(&self, span: Range<usize>, field: &str, v: [f32; 3]) -> Result<Vec3> {
        let v = Vec3::from(v);
        if !v.is_finite() {
            return Err(self.invalid(
                span,
                field,
                format!("must be finite (got {:?})", v.to_array()),
            ));
        }
        Ok(v)
    }

    /// A number, checked to be positive.
    pub(super) fn positive(&self, span: Range<usize>, field: &str, x: f32) -> Result<f32> {
        if !(x.is_finite() && x > 0.0) {
            return Err(self.invalid(span, field, format!("must be positive (got {x})")));
        }
        Ok(x)
    }
}

/// The material name and placement every kind of object has.
fn object_common(o: &ObjectSection) -> (Option<&str>, &[file::TransformStep]) {
    match o {
        ObjectSection::Sphere {
            material,
            transform,
            ..
        }
        | ObjectSection::Cylinder {
            material,
            transform,
            ..
        }
        | ObjectSection::Quad {
            material,
            transform,
            ..
        }
        | ObjectSection::Plane {
            material,
            transform,
            ..
        }
        | ObjectSection::Triangle {
            material,
            transform,
            ..
        }
        | ObjectSection::Mesh {
            material,
            transform,
            ..
        }
        | ObjectSection::Instance {
            material,
            transform,
            ..
        }
        | ObjectSection::Gltf {
            material,
            transform,
            ..
        } => (material.as_deref(), transform),
    }
}
