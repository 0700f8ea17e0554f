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
    Table,
    Body(usize),
}

/// One contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Index into the robot's pieces.
    pub piece: usize,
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
        out.push(Contact {
            piece: pi,
            touched,
            point: ((c.point1.coords + c.point2.coords) * 0.5).cast::<f64>(),
            normal: c.normal1.into_inner().cast::<f64>(),
            depth: -c.dist as f64,
        });
    }
}
