//! Lights (directional, point, spot) and their validation at the API boundary.

use glam::Vec3;

use crate::error::{Error, LightError};

/// The three punctual light types of the lighting model (docs/ARCHITECTURE.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LightKind {
    /// Parallel light travelling along `direction`; never attenuates, never culled.
    Directional { direction: Vec3 },
    /// Omnidirectional light; contributes exactly zero at and beyond `range`.
    Point { position: Vec3, range: f32 },
    /// A point light restricted to a cone around `direction`: full strength inside
    /// `inner_angle`, exactly zero outside `outer_angle` (half-angles, radians).
    Spot {
        position: Vec3,
        direction: Vec3,
        range: f32,
        inner_angle: f32,
        outer_angle: f32,
    },
}

/// A light with its linear colour and a scalar intensity multiplying that colour.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Light {
    pub kind: LightKind,
    pub color: Vec3,
    pub intensity: f32,
    /// Whether the light casts a shadow under the default [`crate::render::Shadows::Marked`]
    /// (glTF files' lights and the default rig are marked; the constructors leave it off).
    pub casts_shadow: bool,
}

impl Light {
    pub fn directional(direction: Vec3, color: Vec3, intensity: f32) -> Self {
        Self {
            kind: LightKind::Directional { direction },
            color,
            intensity,
            casts_shadow: false,
        }
    }

    pub fn point(position: Vec3, range: f32, color: Vec3, intensity: f32) -> Self {
        Self {
            kind: LightKind::Point { position, range },
            color,
            intensity,
            casts_shadow: false,
        }
    }

    #[allow(clippy::too_many_arguments)]
    pub fn spot(
        position: Vec3,
        direction: Vec3,
        range: f32,
        inner_angle: f32,
        outer_angle: f32,
        color: Vec3,
        intensity: f32,
    ) -> Self {
        Self {
            kind: LightKind::Spot {
                position,
                direction,
                range,
                inner_angle,
                outer_angle,
            },
            color,
            intensity,
            casts_shadow: false,
        }
    }

    /// The light, marked to cast a shadow.
    pub fn casting_shadow(self) -> Self {
        Self {
            casts_shadow: true,
            ..self
        }
    }

    /// This light in KHR_lights_punctual's units (candela, lux), lighting a surface about as
    /// this light does under Phong, for the metallic-roughness model: a point or spot light
    /// matches Phong's diffuse at half its range, where Phong's window is (1 - 1/4)^2 and the
    /// metallic-roughness diffuse is albedo / pi times (1 - 1/16) / (r/2)^2, so its candela
    /// are `0.15 pi r^2` times its intensity; a directional light's lux are `pi` times it (the
    /// Lambertian 1/pi). Range, colour and shape are kept.
    pub fn photometric_from_phong(self) -> Self {
        Self {
            intensity: self.intensity * self.photometric_scale(),
            ..self
        }
    }

    /// The inverse of [`Light::photometric_from_phong`]: a light in candela or lux as the Phong
    /// light that lights about as brightly.
    pub fn phong_from_photometric(self) -> Self {
        Self {
            intensity: self.intensity / self.photometric_scale(),
            ..self
        }
    }

    /// Candela (or lux) a Phong intensity of 1 becomes: `0.15 pi r^2`, or `pi` for a
    /// directional light.
    fn photometric_scale(&self) -> f32 {
        use std::f32::consts::PI;
        match self.sphere() {
            Some((_, range)) => 0.15 * PI * range * range,
            None => PI,
        }
    }

    /// Position and range of a point or spot light; `None` for a directional light.
    pub fn sphere(&self) -> Option<(Vec3, f32)> {
        match self.kind {
            LightKind::Directional { .. } => None,
            LightKind::Point { position, range }
            | LightKind::Spot {
                position, range, ..
            } => Some((position, range)),
        }
    }

    /// Checks every field; a light that would shade NaN, shade negatively or cull wrongly is
    /// rejected here rather than clamped, so nothing is silently changed.
    pub fn validate(&self) -> Result<(), LightError> {
        finite3("color", self.color)?;
        finite("intensity", self.intensity)?;
        non_negative("intensity", self.intensity)?;
        for (i, c) in self.color.to_array().into_iter().enumerate() {
            non_negative(["color.r", "color.g", "color.b"][i], c)?;
        }
        match self.kind {
            LightKind::Directional { direction } => direction_ok(direction),
            LightKind::Point { position, range } => {
                finite3("position", position)?;
                range_ok(range)
            }
            LightKind::Spot {
                position,
                direction,
                range,
                inner_angle,
                outer_angle,
            } => {
                finite3("position", position)?;
                range_ok(range)?;
                direction_ok(direction)?;
                finite("inner_angle", inner_angle)?;
                finite("outer_angle", outer_angle)?;
                non_negative("inner_angle", inner_angle)?;
                if !(outer_angle > 0.0 && outer_angle <= std::f32::consts::FRAC_PI_2) {
                    return Err(LightError::OuterOutOfRange(outer_angle));
                }
                if inner_angle > outer_angle {
                    return Err(LightError::InnerAboveOuter {
                        inner: inner_angle,
                        outer: outer_angle,
                    });
                }
                Ok(())
            }
        }
    }
}

/// Validates a whole light list, naming the first bad light by its index.
pub fn validate_lights(lights: &[Light]) -> Result<(), Error> {
    for (index, light) in lights.iter().enumerate() {
        light
            .validate()
            .map_err(|reason| Error::InvalidLight { index, reason })?;
    }
    Ok(())
}

fn finite(field: &'static str, value: f32) -> Result<(), LightError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(LightError::NotFinite { field, value })
    }
}

fn finite3(field: &'static str, v: Vec3) -> Result<(), LightError> {
    v.to_array()
        .into_iter()
        .find(|c| !c.is_finite())
        .map_or(Ok(()), |value| Err(LightError::NotFinite { field, value }))
}

fn non_negative(field: &'static str, value: f32) -> Result<(), LightError> {
    if value < 0.0 {
        Err(LightError::Negative { field, value })
    } else {
        Ok(())
    }
}

fn range_ok(range: f32) -> Result<(), LightError> {
    finite("range", range)?;
    non_negative("range", range)?;
    if range == 0.0 {
        return Err(LightError::ZeroRange(range));
    }
    Ok(())
}

fn direction_ok(direction: Vec3) -> Result<(), LightError> {
    finite3("direction", direction)?;
    if direction.length_squared() == 0.0 || !direction.length_squared().is_normal() {
        return Err(LightError::ZeroDirection);
    }
    Ok(())
}
