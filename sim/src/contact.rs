//! Contacts between the robot's pieces and the table or the objects, by parry3d, with a cheap
//! bounding-sphere test first. A contact is a penetration: depth, normal (from the robot into
//! the other body) and point; the force is `stiffness * depth` along the normal.

use nalgebra::Vector3;
use parry3d::query;

use crate::robot_geometry::Piece;
use crate::world::{Body, TableGeometry};

/// What the robot touches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Touched {
    /// The table slab.
    Table,
    /// An object, by its index in [`crate::world::World::bodies`].
    Body(usize),
}

/// One contact.
///
/// A finger lying along a face touches it along a line, but parry reports one deepest point,
/// anywhere on that line. For capsules the point is therefore moved to the middle of the part of
/// the capsule's axis that overlaps the touched part's bounding box: the centroid of the line
/// contact, which is what the finger torques and an object's tipping moment depend on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Index into the robot's pieces.
    pub piece: usize,
    /// What the piece touches.
    pub touched: Touched,
    /// World point between the two surfaces.
    pub point: Vector3<f64>,
    /// Unit normal from the robot into the touched body.
    pub normal: Vector3<f64>,
    /// Penetration (m), positive.
    pub depth: f64,
}

/// All contacts of `pieces` with the table and `bodies`, in a fixed order (pieces, then table,
/// then bodies by index, then parts), so a run is repeatable.
pub fn detect(pieces: &[Piece], table: &TableGeometry, bodies: &[Body], out: &mut Vec<Contact>) {
    out.clear();
    for (pi, piece) in pieces.iter().enumerate() {
        let (c, r) = (piece.centre, piece.radius);
        // The table is a box: a sphere-box distance test first.
        let d = (c - table.centre).abs() - table.half_extents;
        if d.map(|v| v.max(0.0)).norm() <= r {
            push(
                out,
                pi,
                piece,
                Touched::Table,
                &table.pose,
                table.shape.0.as_ref(),
            );
        }
        for (bi, body) in bodies.iter().enumerate() {
            if (body.bound_centre_world() - c).norm() > body.bound_radius + r {
                continue;
            }
            for part in &body.parts {
                let pose = (body.pose * part.local).cast::<f32>();
                push(
                    out,
                    pi,
                    piece,
                    Touched::Body(bi),
                    &pose,
                    part.shape.0.as_ref(),
                );
            }
        }
    }
}

fn push(
    out: &mut Vec<Contact>,
    pi: usize,
    piece: &Piece,
    touched: Touched,
    pose: &nalgebra::Isometry3<f32>,
    shape: &dyn parry3d::shape::Shape,
) {
    if let Ok(Some(c)) = query::contact(&piece.pose, piece.shape.0.as_ref(), pose, shape, 0.0)
        && c.dist < 0.0
    {
        let mut point = ((c.point1.coords + c.point2.coords) * 0.5).cast::<f64>();
        if let Some(capsule) = piece.shape.as_capsule() {
            let bb = shape.compute_aabb(pose);
            let r = capsule.radius;
            let (a, b) = (capsule.segment.a.coords, capsule.segment.b.coords);
            if let Some((t0, t1)) = clip(
                &a,
                &b,
                &(bb.mins.coords.add_scalar(-r)),
                &(bb.maxs.coords.add_scalar(r)),
            ) {
                let mid = a + (b - a) * ((t0 + t1) * 0.5);
                // Keep the point on the contact surface: along the normal from the axis.
                let n = c.normal1.into_inner();
                let surface = mid + n * (r - (-c.dist) * 0.5);
                point = surface.cast::<f64>();
            }
        }
        out.push(Contact {
            piece: pi,
            touched,
            point,
            normal: c.normal1.into_inner().cast::<f64>(),
            depth: -c.dist as f64,
        });
    }
}

/// The parameter range of the segment `a + t (b - a)`, `t` in 0..1, inside the box `lo..hi`.
fn clip(
    a: &Vector3<f32>,
    b: &Vector3<f32>,
    lo: &Vector3<f32>,
    hi: &Vector3<f32>,
) -> Option<(f32, f32)> {
    let d = b - a;
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    for k in 0..3 {
        if d[k].abs() < 1e-9 {
            if a[k] < lo[k] || a[k] > hi[k] {
                return None;
            }
        } else {
            let (mut u, mut v) = ((lo[k] - a[k]) / d[k], (hi[k] - a[k]) / d[k]);
            if u > v {
                std::mem::swap(&mut u, &mut v);
            }
            t0 = t0.max(u);
            t1 = t1.min(v);
            if t0 > t1 {
                return None;
            }
        }
    }
    Some((t0, t1))
}
