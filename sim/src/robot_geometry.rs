//! The robot's collision geometry at one configuration: the LWR-4's upper arm, forearm and wrist
//! as capsules, the palm as a box, each finger segment as a capsule, as
//! `rosie_drivers::body::RobotBody` poses them (the shapes the motion controller keeps clear). Each piece knows how many of
//! the arm's joints move it, so a force on it becomes joint torques through the right Jacobian.
//! The pieces collide with the table and the objects, not with each other or the robot's torso:
//! self-collision is the motion controller's business and is not simulated.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d::shape::SharedShape;
use rosie_drivers::body::{BodyPart, Capsule, FINGERS, HandShape, PartShape, RobotBody};
use rosie_drivers::frames::RobotModel;
use rosie_drivers::{ChainFrames, Finger, HandJoints, JointVector};

/// Which part of the robot a piece is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PieceKind {
    /// An arm link moved by the first `moving` joints.
    ArmLink {
        /// How many joints, counted from the base, move the link (3 upper arm, 5 forearm,
        /// 7 wrist and flange).
        moving: usize,
    },
    /// The palm box (moved by all seven joints).
    Palm,
    /// Finger segment 0 (proximal), 1 (middle) or 2 (distal).
    Finger {
        /// Which finger.
        finger: Finger,
        /// The segment, 0 (proximal) to 2 (distal).
        segment: usize,
    },
}

impl PieceKind {
    /// Number of arm joints that move this piece.
    pub fn moving_joints(&self) -> usize {
        match self {
            PieceKind::ArmLink { moving } => *moving,
            _ => 7,
        }
    }
}

/// One collision piece in world coordinates.
#[derive(Clone)]
pub struct Piece {
    /// Which part of the robot this is, and so which joints a force on it loads.
    pub kind: PieceKind,
    /// The parry shape (capsule or box), placed by `pose`; capsules are built directly in world
    /// coordinates, so their `pose` is the identity.
    pub shape: SharedShape,
    /// Pose of `shape` in the world (f32, parry's precision).
    pub pose: Isometry3<f32>,
    /// Centre of the piece's bounding sphere (m, world frame), for the quick reject.
    pub centre: Vector3<f64>,
    /// Radius of that bounding sphere (m).
    pub radius: f64,
}

/// The robot's posed geometry and the frames it was built from.
///
/// The LWR-4's upper arm, forearm and wrist are capsules, the palm a box, each finger segment a
/// capsule. Each piece knows how many of the arm's joints move it, so a force on it becomes joint
/// torques through the right Jacobian. The pieces collide with the table and the objects, not with
/// each other or the robot's torso: self-collision is the motion controller's business and is not
/// simulated.
#[derive(Clone)]
pub struct RobotGeometry {
    /// The arm base's pose in the world (calibration offset included).
    pub arm_base_in_world: Isometry3<f64>,
    /// The arm's joint frames and flange in the arm-base frame at these joints.
    pub chain: ChainFrames,
    /// The palm frame's pose in the world.
    pub palm_in_world: Isometry3<f64>,
    /// Each finger posed in the palm frame, indexed by `Finger::index`.
    pub fingers: [rosie_drivers::FingerChain; 4],
    /// The collision pieces, in a fixed order: upper arm, forearm, wrist, palm, then each
    /// finger's proximal, middle and distal segment, thumb first. Contacts index into it.
    pub pieces: Vec<Piece>,
}

fn capsule(kind: PieceKind, c: &Capsule) -> Piece {
    Piece {
        kind,
        shape: SharedShape::capsule(
            Point3::from(c.a.cast::<f32>()),
            Point3::from(c.b.cast::<f32>()),
            c.radius as f32,
        ),
        pose: Isometry3::identity(),
        centre: (c.a + c.b) * 0.5,
        radius: (c.a - c.b).norm() * 0.5 + c.radius,
    }
}

/// The simulator's piece for one part of the robot's body (`rosie_drivers::body`, the shapes
/// the motion controller measures its clearances from).
fn piece(part: BodyPart, shape: &PartShape) -> Piece {
    let kind = match part {
        BodyPart::UpperArm | BodyPart::Forearm | BodyPart::Wrist => PieceKind::ArmLink {
            moving: part.moving_joints(),
        },
        BodyPart::Palm => PieceKind::Palm,
        BodyPart::Finger { finger, segment } => PieceKind::Finger { finger, segment },
    };
    match shape {
        PartShape::Capsule(c) => capsule(kind, c),
        PartShape::Cuboid(b) => Piece {
            kind,
            shape: SharedShape::cuboid(
                b.half_extents.x as f32,
                b.half_extents.y as f32,
                b.half_extents.z as f32,
            ),
            pose: b.pose.cast::<f32>(),
            centre: b.pose.translation.vector,
            radius: b.half_extents.norm(),
        },
    }
}

impl RobotGeometry {
    /// Pose the geometry of `model` at these joints.
    pub fn new(model: &RobotModel, q: &JointVector, hand: &HandJoints) -> Self {
        let arm_base_in_world = model.arm_base_in_world();
        let chain = model.arm.chain(q);
        let palm_in_world = arm_base_in_world * chain.flange * model.palm_in_flange;
        // The finger kinematics once, for the pieces and for the contacts' torques.
        let fingers = model.hand.fingers(hand);
        let body = RobotBody::pose(
            &arm_base_in_world,
            &chain,
            &model.palm_in_flange,
            &model.links,
            &HandShape::of_fingers(&model.hand, &fingers),
        );
        Self {
            arm_base_in_world,
            chain,
            palm_in_world,
            fingers,
            pieces: body
                .parts()
                .map(|(part, shape)| piece(part, shape))
                .collect(),
        }
    }

    /// Pose the fingers again at `hand`, the arm where it is: after a physics step, whose arm
    /// pose was already posed for the step, only the fingers have moved.
    pub fn pose_fingers(&mut self, model: &RobotModel, hand: &HandJoints) {
        self.pieces.truncate(FINGERS);
        self.fingers = model.hand.fingers(hand);
        let shape = HandShape::of_fingers(&model.hand, &self.fingers);
        let capsules = shape.finger_capsules(&self.palm_in_world);
        self.pieces.extend(
            BodyPart::ALL[FINGERS..]
                .iter()
                .zip(capsules)
                .map(|(part, c)| piece(*part, &PartShape::Capsule(c))),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d::query;

    /// Whether `p` (world) is inside the simulator's piece, by parry.
    fn in_piece(piece: &Piece, p: &Vector3<f64>) -> bool {
        let probe = Isometry3::translation(p.x as f32, p.y as f32, p.z as f32);
        query::distance(
            &piece.pose,
            piece.shape.as_ref(),
            &probe,
            &parry3d::shape::Ball::new(1e-6),
        )
        .unwrap()
            < 1e-5
    }

    /// Points 1 mm inside and 1 mm outside each of `shape`'s surfaces, by the drivers' own
    /// geometry: across a capsule's middle in two directions and past both of its ends, and past
    /// each face of a box.
    fn straddling(shape: &PartShape) -> Vec<(Vector3<f64>, bool)> {
        let mm = 1e-3;
        match shape {
            PartShape::Capsule(c) => {
                let axis = (c.b - c.a).normalize();
                let side = axis
                    .cross(&Vector3::x())
                    .try_normalize(1e-6)
                    .unwrap_or_else(|| axis.cross(&Vector3::y()).normalize());
                let other = axis.cross(&side);
                let mid = (c.a + c.b) * 0.5;
                let mut out = Vec::new();
                for (from, dir) in [(mid, side), (mid, other), (c.b, axis), (c.a, -axis)] {
                    out.push((from + dir * (c.radius - mm), true));
                    out.push((from + dir * (c.radius + mm), false));
                }
                out
            }
            PartShape::Cuboid(b) => {
                let mut out = Vec::new();
                for k in 0..3 {
                    for sign in [-1.0, 1.0] {
                        let mut local = Vector3::zeros();
                        local[k] = sign * (b.half_extents[k] - mm);
                        out.push(((b.pose * nalgebra::Point3::from(local)).coords, true));
                        local[k] = sign * (b.half_extents[k] + mm);
                        out.push(((b.pose * nalgebra::Point3::from(local)).coords, false));
                    }
                }
                out
            }
        }
    }

    /// The controller keeps clear of `rosie_drivers::body::RobotBody`; the simulator collides
    /// these pieces. They must be the same shapes: a point a millimetre inside a surface of one is
    /// inside the other, a millimetre outside is outside, for every part, at a bent arm with the
    /// hand open and closed, and after `pose_fingers` re-poses the fingers alone.
    #[test]
    fn the_pieces_are_the_drivers_body_shapes() {
        let model = RobotModel::default();
        let q = JointVector::from_column_slice(&[0.3, -0.6, 0.4, 1.2, -0.3, -0.9, 0.5]);
        let mut refingered = RobotGeometry::new(&model, &q, &HandJoints::pinch_open());
        refingered.pose_fingers(&model, &HandJoints::pinch_closed());
        for (geometry, hand) in [
            (
                RobotGeometry::new(&model, &q, &HandJoints::pinch_open()),
                HandJoints::pinch_open(),
            ),
            (
                RobotGeometry::new(&model, &q, &HandJoints::pinch_closed()),
                HandJoints::pinch_closed(),
            ),
            (refingered, HandJoints::pinch_closed()),
        ] {
            let body = RobotBody::of_robot(&model, &q, &hand);
            assert_eq!(geometry.pieces.len(), body.shapes.len());
            for (piece, (part, shape)) in geometry.pieces.iter().zip(body.parts()) {
                for (p, inside) in straddling(shape) {
                    assert_eq!(in_piece(piece, &p), inside, "{part:?} at {p}");
                }
            }
        }
    }
}
