//! What the robot's arm and hand occupy: the one description of its body that the simulator's
//! contacts and the motion controller's clearances both read.
//!
//! Why one description: when the controller kept its own spheres, the simulator's capsules and
//! boxes stuck out of them (fingers, wrist and flange touched obstacles while the controller's
//! clearance stayed positive), and nothing in either crate could notice. Now the controller
//! measures its clearance from the very shapes the simulator collides, posed from the same
//! [`RobotModel`], so "clear" in the controller means clear in the world, up to the robot's
//! calibration error.
//!
//! The LWR-4's upper arm, forearm and wrist are capsules on the segments between joint origins
//! (the wrist's from joint 6 to the back of the palm, so it covers the flange), the palm is a box
//! and every finger segment is a capsule. Radii: [`LinkRadii`] for the links, the hand's
//! [`HandKinematics`] for the palm and fingers.

use nalgebra::{Isometry3, Point3, Translation3, Vector3};
use serde::{Deserialize, Serialize};

use crate::frames::RobotModel;
use crate::hand::{Finger, HandJoints};
use crate::hand_kinematics::{FingerChain, HandKinematics};
use crate::lwr4::ChainFrames;

/// Radii of the arm's link capsules (m).
///
/// Estimates: hardware.md gives no link dimensions, and these are the simulator's since its
/// contacts were built (about 13, 12 and 10 cm across, the size of the LWR-4's drives); a
/// measurement is a change here, and the simulator and the controller follow it together.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct LinkRadii {
    /// Joint 2 to joint 4 (the upper arm, moved by the first 3 joints).
    pub upper_arm: f64,
    /// Joint 4 to joint 6 (the forearm, moved by the first 5).
    pub forearm: f64,
    /// Joint 6 to the back of the palm: the wrist and flange (moved by all 7).
    pub wrist: f64,
}

impl Default for LinkRadii {
    fn default() -> Self {
        Self {
            upper_arm: 0.065,
            forearm: 0.06,
            wrist: 0.05,
        }
    }
}

/// Which part of the robot a piece of its body is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum BodyPart {
    /// Joint 2 to joint 4.
    UpperArm,
    /// Joint 4 to joint 6.
    Forearm,
    /// Joint 6 to the back of the palm (wrist and flange).
    Wrist,
    /// The palm box.
    Palm,
    /// A finger segment: 0 proximal, 1 middle, 2 distal.
    Finger {
        /// Which finger.
        finger: Finger,
        /// The segment, 0 (proximal) to 2 (distal).
        segment: usize,
    },
}

impl BodyPart {
    /// The 16 parts in their fixed order: the three links, the palm, then each finger's
    /// proximal, middle and distal segment, thumb first ([`Finger::ALL`]'s order).
    pub const ALL: [BodyPart; BODY_PARTS] = {
        let mut all = [BodyPart::Palm; BODY_PARTS];
        all[0] = BodyPart::UpperArm;
        all[1] = BodyPart::Forearm;
        all[2] = BodyPart::Wrist;
        let mut k = 4;
        while k < BODY_PARTS {
            all[k] = BodyPart::Finger {
                finger: Finger::ALL[(k - 4) / 3],
                segment: (k - 4) % 3,
            };
            k += 1;
        }
        all
    };

    /// How many of the arm's joints, counted from the base, move this part.
    pub fn moving_joints(self) -> usize {
        match self {
            BodyPart::UpperArm => 3,
            BodyPart::Forearm => 5,
            _ => 7,
        }
    }

    /// True for the palm and the fingers: the parts that move with the hand.
    pub fn on_hand(self) -> bool {
        matches!(self, BodyPart::Palm | BodyPart::Finger { .. })
    }
}

/// The number of body parts: three links, the palm, twelve finger segments.
pub const BODY_PARTS: usize = 16;

/// The palm's index in [`BodyPart::ALL`] and [`RobotBody::shapes`].
const PALM: usize = 3;

/// The index of the first finger segment there: after the three links and the palm.
pub const FINGERS: usize = 4;

/// A capsule: every point within `radius` of the segment `a`-`b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    /// One end of the axis.
    pub a: Vector3<f64>,
    /// The other end.
    pub b: Vector3<f64>,
    /// Radius (m).
    pub radius: f64,
}

impl Capsule {
    /// The point of the axis nearest to `p`.
    pub fn axis_point_nearest(&self, p: &Vector3<f64>) -> Vector3<f64> {
        let ab = self.b - self.a;
        let len2 = ab.norm_squared();
        let t = if len2 > 0.0 {
            ((p - self.a).dot(&ab) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        self.a + ab * t
    }
}

/// A box: `half_extents` either side of its centre along its own axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cuboid {
    /// The box's centre and axes (`cuboid_in_frame`).
    pub pose: Isometry3<f64>,
    /// Half its size along its x, y and z (m).
    pub half_extents: Vector3<f64>,
}

impl Cuboid {
    /// The point of the box (surface or inside) nearest to `p`.
    pub fn point_nearest(&self, p: &Vector3<f64>) -> Vector3<f64> {
        let local = self.pose.inverse_transform_point(&Point3::from(*p));
        let h = self.half_extents;
        let clamped = Point3::new(
            local.x.clamp(-h.x, h.x),
            local.y.clamp(-h.y, h.y),
            local.z.clamp(-h.z, h.z),
        );
        (self.pose * clamped).coords
    }

    /// Its eight corners.
    pub fn corners(&self) -> [Vector3<f64>; 8] {
        let h = self.half_extents;
        std::array::from_fn(|k| {
            let s = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
            (self.pose * Point3::new(s(1) * h.x, s(2) * h.y, s(4) * h.z)).coords
        })
    }
}

/// A body part's shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PartShape {
    /// The links and the finger segments.
    Capsule(Capsule),
    /// The palm.
    Cuboid(Cuboid),
}

/// The fingers' capsules in the palm frame at one hand configuration: worked out when the hand
/// moves (twelve segments through the finger kinematics), posed with the arm every cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandShape {
    /// Each finger's three segments in the palm frame, [`Finger::ALL`]'s order.
    pub segments: [[(Vector3<f64>, Vector3<f64>); 3]; 4],
    /// Radius of a finger capsule (m).
    pub finger_radius: f64,
    /// The palm box's half-extents (m); the box lies behind the palm surface (palm z from
    /// `-2 half_extents.z` to 0).
    pub palm_half_extents: Vector3<f64>,
}

impl HandShape {
    /// The hand `kinematics` at `joints`.
    pub fn new(kinematics: &HandKinematics, joints: &HandJoints) -> Self {
        Self::of_fingers(kinematics, &kinematics.fingers(joints))
    }

    /// The hand `kinematics` with its fingers posed as `chains` (from
    /// [`HandKinematics::fingers`], for a caller that has them already).
    pub fn of_fingers(kinematics: &HandKinematics, chains: &[FingerChain; 4]) -> Self {
        Self {
            segments: chains.map(|c| c.segments),
            finger_radius: kinematics.finger_radius,
            palm_half_extents: kinematics.palm_half_extents,
        }
    }
}

impl HandShape {
    /// The finger capsules with the palm at `palm_in_frame`, in [`BodyPart::ALL`]'s order (each
    /// finger's proximal, middle and distal segment, thumb first).
    pub fn finger_capsules(&self, palm_in_frame: &Isometry3<f64>) -> impl Iterator<Item = Capsule> {
        let (palm, radius) = (*palm_in_frame, self.finger_radius);
        self.segments
            .into_iter()
            .flatten()
            .map(move |(a, b)| Capsule {
                a: (palm * Point3::from(a)).coords,
                b: (palm * Point3::from(b)).coords,
                radius,
            })
    }
}

/// The robot's body posed at one configuration, in one frame (the world for the simulator and
/// the controller).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotBody {
    /// The shapes, in [`BodyPart::ALL`]'s order.
    pub shapes: [PartShape; BODY_PARTS],
}

impl RobotBody {
    /// Pose the body: `chain` the arm's frames in the arm base, placed by `arm_base_in_frame`,
    /// the palm at `palm_in_flange`, the fingers as `hand` gives them.
    pub fn pose(
        arm_base_in_frame: &Isometry3<f64>,
        chain: &ChainFrames,
        palm_in_flange: &Isometry3<f64>,
        links: &LinkRadii,
        hand: &HandShape,
    ) -> Self {
        let joint = |i: usize| (arm_base_in_frame * chain.joints[i]).translation.vector;
        let palm_in_frame = arm_base_in_frame * chain.flange * palm_in_flange;
        let he = hand.palm_half_extents;
        let palm_back = (palm_in_frame * Point3::new(0.0, 0.0, -2.0 * he.z)).coords;
        let capsule = |a, b, radius| PartShape::Capsule(Capsule { a, b, radius });
        let mut shapes = [capsule(Vector3::zeros(), Vector3::zeros(), 0.0); BODY_PARTS];
        shapes[0] = capsule(joint(1), joint(3), links.upper_arm);
        shapes[1] = capsule(joint(3), joint(5), links.forearm);
        shapes[2] = capsule(joint(5), palm_back, links.wrist);
        shapes[PALM] = PartShape::Cuboid(Cuboid {
            pose: palm_in_frame * Translation3::new(0.0, 0.0, -he.z),
            half_extents: he,
        });
        for (k, c) in hand.finger_capsules(&palm_in_frame).enumerate() {
            shapes[FINGERS + k] = PartShape::Capsule(c);
        }
        Self { shapes }
    }

    /// The body of `model` at arm joints `q` and hand joints `hand`, in the world.
    pub fn of_robot(model: &RobotModel, q: &crate::JointVector, hand: &HandJoints) -> Self {
        Self::pose(
            &model.arm_base_in_world(),
            &model.arm.chain(q),
            &model.palm_in_flange,
            &model.links,
            &HandShape::new(&model.hand, hand),
        )
    }

    /// The centre of the palm's shape ([`BodyPart::Palm`]: the box's centre).
    pub fn palm_centre(&self) -> Vector3<f64> {
        match self.shapes[PALM] {
            PartShape::Cuboid(b) => b.pose.translation.vector,
            PartShape::Capsule(c) => (c.a + c.b) * 0.5,
        }
    }

    /// Each part of [`BodyPart::ALL`] with its shape.
    pub fn parts(&self) -> impl Iterator<Item = (BodyPart, &PartShape)> {
        BodyPart::ALL.into_iter().zip(&self.shapes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::JointVector;

    #[test]
    fn parts_are_in_order_and_move_with_the_right_joints() {
        assert_eq!(BodyPart::ALL[0], BodyPart::UpperArm);
        assert_eq!(BodyPart::ALL[3], BodyPart::Palm);
        assert_eq!(
            BodyPart::ALL[4],
            BodyPart::Finger {
                finger: Finger::Thumb,
                segment: 0
            }
        );
        assert_eq!(
            BodyPart::ALL[15],
            BodyPart::Finger {
                finger: Finger::Ring,
                segment: 2
            }
        );
        assert_eq!(BodyPart::UpperArm.moving_joints(), 3);
        assert_eq!(BodyPart::Forearm.moving_joints(), 5);
        assert!(BodyPart::Palm.on_hand() && !BodyPart::Wrist.on_hand());
    }

    #[test]
    fn the_wrist_reaches_the_palm_and_the_fingers_leave_it() {
        let model = RobotModel::default();
        let q = JointVector::from_column_slice(&[0.0, -0.4, 0.0, 1.5, 0.0, -1.0, 0.0]);
        let body = RobotBody::of_robot(&model, &q, &HandJoints::pinch_open());
        let PartShape::Cuboid(palm) = body.shapes[3] else {
            panic!("palm is a box")
        };
        let PartShape::Capsule(wrist) = body.shapes[2] else {
            panic!("wrist is a capsule")
        };
        // The wrist's end is the centre of the palm box's back face.
        let back = (palm.pose * Point3::new(0.0, 0.0, -palm.half_extents.z)).coords;
        assert!((wrist.b - back).norm() < 1e-12);
        // Every finger starts at the palm surface (z = 0 in the palm frame).
        for k in 4..BODY_PARTS {
            if k % 3 == 1 {
                let PartShape::Capsule(c) = body.shapes[k] else {
                    panic!()
                };
                let local = palm.pose.inverse_transform_point(&Point3::from(c.a));
                assert!((local.z - palm.half_extents.z).abs() < 1e-9, "{k}: {local}");
            }
        }
    }

    #[test]
    fn nearest_points_of_a_capsule_and_a_box() {
        let c = Capsule {
            a: Vector3::zeros(),
            b: Vector3::new(1.0, 0.0, 0.0),
            radius: 0.1,
        };
        assert_eq!(
            c.axis_point_nearest(&Vector3::new(0.5, 2.0, 0.0)),
            Vector3::new(0.5, 0.0, 0.0)
        );
        assert_eq!(c.axis_point_nearest(&Vector3::new(-3.0, 0.0, 0.0)), c.a);
        let b = Cuboid {
            pose: Isometry3::translation(0.0, 0.0, 1.0),
            half_extents: Vector3::new(0.1, 0.2, 0.3),
        };
        assert_eq!(
            b.point_nearest(&Vector3::new(5.0, 0.0, 1.0)),
            Vector3::new(0.1, 0.0, 1.0)
        );
        assert_eq!(
            b.point_nearest(&Vector3::new(0.0, 0.0, 1.1)),
            Vector3::new(0.0, 0.0, 1.1)
        );
        let lowest = b
            .corners()
            .iter()
            .map(|p| p.z)
            .fold(f64::INFINITY, f64::min);
        assert!((lowest - 0.7).abs() < 1e-12);
    }
}
