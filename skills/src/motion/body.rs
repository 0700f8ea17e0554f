//! The arm and hand as the repellers see them: the robot's own collision shapes
//! ([`rosie_drivers::body`]), posed from the measured joints every field step.
//!
//! Why the robot's shapes and not spheres of our own: the spheres this replaced (two on each
//! link, one 7 cm ball for all four fingers) both over- and under-covered the arm. The ball put a
//! floor 10-15 cm above the table under every hand goal, and the flange, the wrist and the finger
//! segments stuck out of their spheres, so they touched obstacles while the controller's
//! clearance stayed positive. The simulator collides these very capsules and this box.
//!
//! Each part meets each repeller at one *witness*: the point of the part nearest to it, as a
//! sphere (the capsule's axis point with the capsule's radius, or the box's own point with radius
//! 0), so the field's sphere and plane clearances apply unchanged and the witness's velocity, a
//! point of a rigid link, is what the repeller acts on.

use nalgebra::Vector3;
use rosie_drivers::body::{HandShape, LinkRadii, PartShape, RobotBody};
use rosie_drivers::frames::RobotModel;
use rosie_drivers::ik::HandMount;
use rosie_drivers::{ChainFrames, HandJoints, HandKinematics};
use serde::{Deserialize, Serialize};

use super::error::{MotionError, positive};

/// The robot's collision shapes as the controller poses them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmBody {
    /// Radii of the link capsules.
    pub links: LinkRadii,
    /// The hand's geometry: palm box and finger capsules.
    pub hand: HandKinematics,
    /// The hand joints assumed until the hand reports its own (`MotionDriver::set_hand`): the
    /// open pinch pre-shape.
    pub initial_hand: HandJoints,
}

impl ArmBody {
    /// The shapes of the robot `model`.
    pub fn for_robot(model: &RobotModel) -> Self {
        Self {
            links: model.links,
            hand: model.hand.clone(),
            initial_hand: HandJoints::pinch_open(),
        }
    }

    /// A [`MotionError`] unless every radius and the palm's half-extents are finite and positive.
    pub fn validate(&self) -> Result<(), MotionError> {
        positive("upper arm radius", self.links.upper_arm)?;
        positive("forearm radius", self.links.forearm)?;
        positive("wrist radius", self.links.wrist)?;
        positive("finger radius", self.hand.finger_radius)?;
        for h in self.hand.palm_half_extents.iter() {
            positive("palm half-extent", *h)?;
        }
        Ok(())
    }

    /// The fingers' shape at `joints`.
    pub fn hand_shape(&self, joints: &HandJoints) -> HandShape {
        HandShape::new(&self.hand, joints)
    }

    /// The body at `chain` (arm-base frame), mounted as `mount`, the fingers as `hand`: in the
    /// world.
    pub fn pose(&self, chain: &ChainFrames, mount: &HandMount, hand: &HandShape) -> RobotBody {
        RobotBody::pose(
            &mount.arm_base_in_world,
            chain,
            &mount.palm_in_flange,
            &self.links,
            hand,
        )
    }
}

/// Where a part meets a repeller: a sphere of `radius` at `centre` (world) standing for the
/// part's nearest point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Witness {
    /// The point of the part's core (capsule axis, box) nearest the repeller (m, world).
    pub centre: Vector3<f64>,
    /// The part's extent around it (m): the capsule's radius, 0 for the box.
    pub radius: f64,
}

/// The witness of `shape` against a sphere repeller centred at `centre`.
pub fn witness_to_point(shape: &PartShape, centre: &Vector3<f64>) -> Witness {
    match shape {
        PartShape::Capsule(c) => Witness {
            centre: c.axis_point_nearest(centre),
            radius: c.radius,
        },
        PartShape::Cuboid(b) => Witness {
            centre: b.point_nearest(centre),
            radius: 0.0,
        },
    }
}

/// The witness of `shape` against a plane with unit normal `normal`: its lowest point along it.
pub fn witness_to_plane(shape: &PartShape, normal: &Vector3<f64>) -> Witness {
    match shape {
        PartShape::Capsule(c) => Witness {
            centre: if normal.dot(&c.a) <= normal.dot(&c.b) {
                c.a
            } else {
                c.b
            },
            radius: c.radius,
        },
        PartShape::Cuboid(b) => {
            let corners = b.corners();
            let lowest = corners
                .iter()
                .min_by(|p, q| normal.dot(p).total_cmp(&normal.dot(q)))
                .copied()
                .unwrap_or(b.pose.translation.vector);
            Witness {
                centre: lowest,
                radius: 0.0,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rosie_drivers::JointVector;

    #[test]
    fn witnesses_are_the_nearest_points() {
        let model = RobotModel::default();
        let body = ArmBody::for_robot(&model);
        let mount = HandMount::from_robot(&model);
        let q = JointVector::from_column_slice(&[0.0, -0.4, 0.0, 1.5, 0.0, -1.0, 0.0]);
        let posed = body.pose(
            &model.arm.chain(&q),
            &mount,
            &body.hand_shape(&body.initial_hand),
        );
        let up = Vector3::z();
        for (part, shape) in posed.parts() {
            let w = witness_to_plane(shape, &up);
            // No point of the part is lower than its witness's lowest point.
            let lowest = match shape {
                PartShape::Capsule(c) => c.a.z.min(c.b.z) - c.radius,
                PartShape::Cuboid(b) => b.corners().iter().map(|p| p.z).fold(f64::MAX, f64::min),
            };
            assert!((w.centre.z - w.radius - lowest).abs() < 1e-12, "{part:?}");
            // Against points around it, the witness is the part's nearest: no point sampled on
            // the part's core (the capsule's axis, the box's surface and inside) is nearer.
            for far in [
                Vector3::new(0.5, 0.0, 3.0),
                Vector3::new(0.9, -0.4, 0.7),
                Vector3::new(0.2, 0.3, 1.1),
            ] {
                let w = witness_to_point(shape, &far);
                let samples: Vec<Vector3<f64>> = match shape {
                    PartShape::Capsule(c) => (0..=100)
                        .map(|k| c.a + (c.b - c.a) * (k as f64 / 100.0))
                        .collect(),
                    PartShape::Cuboid(b) => (0..1000)
                        .map(|k| {
                            let f = |i: usize| ((k / i) % 10) as f64 / 4.5 - 1.0;
                            let h = b.half_extents;
                            (b.pose * nalgebra::Point3::new(f(1) * h.x, f(10) * h.y, f(100) * h.z))
                                .coords
                        })
                        .collect(),
                };
                let best = samples
                    .iter()
                    .map(|p| (far - p).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    (far - w.centre).norm() <= best + 1e-9,
                    "{part:?} from {far}"
                );
            }
        }
    }
}
