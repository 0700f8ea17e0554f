//! Object geometry: boxes, cylinders, spheres and compounds of them, as scenes describe them
//! (z up, metres) and as parry3d collides and ray-casts them.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::shape::SharedShape;
use serde::{Deserialize, Serialize};

/// A shape as written in a scene or the library: a map with exactly one of `box`, `cylinder`,
/// `sphere` or `compound`.
///
/// A primitive is centred on its own frame (a cylinder's axis along z). A top-level primitive is
/// lifted so that the object's frame sits at the centre of its bottom face; compound parts are
/// posed explicitly in the object frame. Resting poses are found from the bounding box, so the
/// origin convention only matters to someone writing a compound.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ShapeRepr", into = "ShapeRepr")]
pub enum ShapeSpec {
    /// A box of full size `[x, y, z]` (m).
    Box {
        /// Full edge lengths along the object's x, y and z (m), each in (0, 10).
        size: [f64; 3],
    },
    /// A cylinder, axis along z.
    Cylinder {
        /// Radius (m), in (0, 10).
        radius: f64,
        /// Length along the axis (m), in (0, 10).
        height: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius (m), in (0, 10).
        radius: f64,
    },
    /// Primitives posed in the object frame.
    Compound(Vec<PartSpec>),
}

/// The YAML form of [`ShapeSpec::Box`]: `box: { size: [x, y, z] }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BoxRepr {
    size: [f64; 3],
}

/// The YAML form of [`ShapeSpec::Cylinder`]: `cylinder: { radius, height }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CylinderRepr {
    radius: f64,
    height: f64,
}

/// The YAML form of [`ShapeSpec::Sphere`]: `sphere: { radius }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SphereRepr {
    radius: f64,
}

/// The YAML form of [`ShapeSpec`] (one key names the kind).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ShapeRepr {
    #[serde(rename = "box", default, skip_serializing_if = "Option::is_none")]
    cuboid: Option<BoxRepr>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    cylinder: Option<CylinderRepr>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sphere: Option<SphereRepr>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    compound: Option<Vec<PartSpec>>,
}

impl TryFrom<ShapeRepr> for ShapeSpec {
    type Error = String;
    fn try_from(r: ShapeRepr) -> Result<Self, String> {
        let mut kinds = Vec::new();
        if let Some(b) = r.cuboid {
            kinds.push(ShapeSpec::Box { size: b.size });
        }
        if let Some(c) = r.cylinder {
            kinds.push(ShapeSpec::Cylinder {
                radius: c.radius,
                height: c.height,
            });
        }
        if let Some(s) = r.sphere {
            kinds.push(ShapeSpec::Sphere { radius: s.radius });
        }
        if let Some(parts) = r.compound {
            kinds.push(ShapeSpec::Compound(parts));
        }
        match kinds.len() {
            1 => Ok(kinds.remove(0)),
            0 => Err("a shape needs one of `box`, `cylinder`, `sphere`, `compound`".into()),
            _ => Err("a shape has exactly one of `box`, `cylinder`, `sphere`, `compound`".into()),
        }
    }
}

impl From<ShapeSpec> for ShapeRepr {
    fn from(s: ShapeSpec) -> Self {
        let mut r = ShapeRepr::default();
        match s {
            ShapeSpec::Box { size } => r.cuboid = Some(BoxRepr { size }),
            ShapeSpec::Cylinder { radius, height } => {
                r.cylinder = Some(CylinderRepr { radius, height })
            }
            ShapeSpec::Sphere { radius } => r.sphere = Some(SphereRepr { radius }),
            ShapeSpec::Compound(parts) => r.compound = Some(parts),
        }
        r
    }
}

/// One part of a compound.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartSpec {
    /// The part's primitive (not itself a compound), centred on the part's frame.
    pub shape: ShapeSpec,
    /// Centre of the part in the object frame (m).
    #[serde(default)]
    pub position: [f64; 3],
    /// Roll, pitch, yaw of the part (degrees).
    #[serde(default)]
    pub rpy_deg: [f64; 3],
}

/// A collision part: a parry shape and its pose in the object frame.
#[derive(Clone)]
pub struct Part {
    /// The part's pose in the object frame (`part_in_object`), including the turn that puts
    /// parry's y-axis cylinder along z.
    pub local: Isometry3<f64>,
    /// The parry shape (f32), centred on the part's frame.
    pub shape: SharedShape,
}

impl std::fmt::Debug for Part {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Part")
            .field("local", &self.local)
            .field("shape", &self.shape.shape_type())
            .finish()
    }
}

pub(crate) fn rpy(r: [f64; 3]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(r[0].to_radians(), r[1].to_radians(), r[2].to_radians())
}

/// A pose at `position` (f64) as parry's f32 isometry.
pub fn to_f32(iso: &Isometry3<f64>) -> Isometry3<f32> {
    iso.cast::<f32>()
}

impl ShapeSpec {
    /// Why this shape is not usable, if it is not.
    pub fn check(&self) -> Result<(), String> {
        let pos = |what: &str, v: f64| {
            if v.is_finite() && v > 0.0 && v < 10.0 {
                Ok(())
            } else {
                Err(format!("{what} must be a positive size in metres, got {v}"))
            }
        };
        match self {
            ShapeSpec::Box { size } => size.iter().try_for_each(|&s| pos("box size", s)),
            ShapeSpec::Cylinder { radius, height } => {
                pos("cylinder radius", *radius)?;
                pos("cylinder height", *height)
            }
            ShapeSpec::Sphere { radius } => pos("sphere radius", *radius),
            ShapeSpec::Compound(parts) => {
                if parts.is_empty() {
                    return Err("a compound needs at least one part".into());
                }
                for (i, p) in parts.iter().enumerate() {
                    if matches!(p.shape, ShapeSpec::Compound(_)) {
                        return Err(format!("compound part {i}: parts must be primitives"));
                    }
                    if p.position.iter().chain(&p.rpy_deg).any(|v| !v.is_finite()) {
                        return Err(format!("compound part {i}: pose is not finite"));
                    }
                    p.shape
                        .check()
                        .map_err(|e| format!("compound part {i}: {e}"))?;
                }
                Ok(())
            }
        }
    }

    fn primitive(&self) -> Option<(SharedShape, f64)> {
        match *self {
            ShapeSpec::Box { size } => Some((
                SharedShape::cuboid(
                    size[0] as f32 / 2.0,
                    size[1] as f32 / 2.0,
                    size[2] as f32 / 2.0,
                ),
                size[2] / 2.0,
            )),
            // parry's cylinder axis is y: the part frame turns it to z.
            ShapeSpec::Cylinder { radius, height } => Some((
                SharedShape::cylinder(height as f32 / 2.0, radius as f32),
                height / 2.0,
            )),
            ShapeSpec::Sphere { radius } => Some((SharedShape::ball(radius as f32), radius)),
            ShapeSpec::Compound(_) => None,
        }
    }

    fn axis_fix(&self) -> UnitQuaternion<f64> {
        match self {
            ShapeSpec::Cylinder { .. } => {
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2)
            }
            _ => UnitQuaternion::identity(),
        }
    }

    /// The collision parts in the object frame. Call `check` first.
    pub fn parts(&self) -> Vec<Part> {
        match self {
            ShapeSpec::Compound(parts) => parts
                .iter()
                .filter_map(|p| {
                    let (shape, _) = p.shape.primitive()?;
                    let local = Isometry3::from_parts(
                        Translation3::new(p.position[0], p.position[1], p.position[2]),
                        rpy(p.rpy_deg) * p.shape.axis_fix(),
                    );
                    Some(Part { local, shape })
                })
                .collect(),
            prim => prim
                .primitive()
                .map(|(shape, half_height)| Part {
                    local: Isometry3::from_parts(
                        Translation3::new(0.0, 0.0, half_height),
                        prim.axis_fix(),
                    ),
                    shape,
                })
                .into_iter()
                .collect(),
        }
    }
}

/// Bounding box of `parts` placed at `pose`, in f64.
pub fn parts_aabb(parts: &[Part], pose: &Isometry3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let mut bb: Option<Aabb> = None;
    for p in parts {
        let a = p.shape.compute_aabb(&to_f32(&(pose * p.local)));
        bb = Some(match bb {
            Some(b) => b.merged(&a),
            None => a,
        });
    }
    let b = bb.unwrap_or_else(|| Aabb::new(Point3::origin(), Point3::origin()));
    (b.mins.coords.cast::<f64>(), b.maxs.coords.cast::<f64>())
}

/// A bounding sphere (centre in the object frame, radius) of `parts`.
pub fn bounding_sphere(parts: &[Part]) -> (Vector3<f64>, f64) {
    let (lo, hi) = parts_aabb(parts, &Isometry3::identity());
    ((lo + hi) * 0.5, (hi - lo).norm() * 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_primitive_sits_on_its_frame() {
        let parts = ShapeSpec::Cylinder {
            radius: 0.03,
            height: 0.1,
        }
        .parts();
        let (lo, hi) = parts_aabb(&parts, &Isometry3::identity());
        assert!(lo.z.abs() < 1e-6 && (hi.z - 0.1).abs() < 1e-6);
        assert!((hi.x - 0.03).abs() < 1e-6 && (hi.y - 0.03).abs() < 1e-6);
    }

    #[test]
    fn bad_sizes_are_reported() {
        let e = ShapeSpec::Box {
            size: [0.1, -1.0, 0.1],
        }
        .check()
        .unwrap_err();
        assert!(e.contains("box size"), "{e}");
        let e = ShapeSpec::Compound(vec![]).check().unwrap_err();
        assert!(e.contains("at least one part"));
    }
}
