//! `[[lights]]`: point, spot and directional lights, checked.

use super::file;
use super::model::Light;
use super::resolve::Resolver;
use crate::error::Result;
use glam::Vec3;
use std::ops::Range;

impl Resolver<'_> {
    /// Light `i`, checked.
    pub(super) fn light(
        &self,
        span: Range<usize>,
        i: usize,
        l: &file::LightSection,
    ) -> Result<Light> {
        let field = |k: &str| format!("lights[{i}].{k}");
        let color = |this: &Self, c: [f32; 3]| -> Result<Vec3> {
            let c = this.vec3(span.clone(), &field("color"), c)?;
            if c.min_element() < 0.0 {
                return Err(this.invalid(
                    span.clone(),
                    field("color"),
                    format!("must not be negative (got {:?})", c.to_array()),
                ));
            }
            Ok(c)
        };
        let falloff = |this: &Self, f: &Option<String>| -> Result<bool> {
            match f.as_deref() {
                None | Some("none") => Ok(false),
                Some("inverse_square") => Ok(true),
                Some(other) => Err(this.invalid(
                    span.clone(),
                    field("falloff"),
                    format!("unknown falloff `{other}` (one of none, inverse_square)"),
                )),
            }
        };
        match l {
            file::LightSection::Point {
                position,
                color: c,
                falloff: f,
            } => {
                let inverse_square = falloff(self, f)?;
                Ok(Light::Point {
                    position: self.vec3(span.clone(), &field("position"), *position)?,
                    color: color(self, *c)?,
                    inverse_square,
                })
            }
            file::LightSection::Spot {
                position,
                direction,
                color: c,
                falloff: f,
                inner_angle,
                outer_angle,
            } => {
                let inverse_square = falloff(self, f)?;
                let d = self.vec3(span.clone(), &field("direction"), *direction)?;
                if d.length_squared() == 0.0 {
                    return Err(self.invalid(span, field("direction"), "must not be zero"));
                }
                let (inner, outer) = (*inner_angle, *outer_angle);
                if !(outer.is_finite() && outer > 0.0 && outer < 180.0) {
                    return Err(self.invalid(
                        span,
                        field("outer_angle"),
                        format!("must be above 0 and below 180 degrees (got {outer})"),
                    ));
                }
                if !(inner.is_finite() && inner >= 0.0 && inner <= outer) {
                    return Err(self.invalid(
                        span,
                        field("inner_angle"),
                        format!("must be from 0 to outer_angle ({outer}) degrees (got {inner})"),
                    ));
                }
                Ok(Light::Spot {
                    position: self.vec3(span.clone(), &field("position"), *position)?,
                    direction: d.normalize(),
                    color: color(self, *c)?,
                    inverse_square,
                    inner_angle: inner.to_radians(),
                    outer_angle: outer.to_radians(),
                })
            }
            file::LightSection::Directional {
                direction,
                color: c,
            } => {
                let d = self.vec3(span.clone(), &field("direction"), *direction)?;
                if d.length_squared() == 0.0 {
                    return Err(self.invalid(span, field("direction"), "must not be zero"));
                }
                Ok(Light::Directional {
                    direction: d.normalize(),
                    color: color(self, *c)?,
                })
            }
        }
    }
}
