//! Where the arm is in the world, and the spheres that stand for its body.

use nalgebra::{Point3, Vector3};
use rosie_drivers::ik::HandMount;
use rosie_drivers::{ChainFrames, JOINTS};
use serde::{Deserialize, Serialize};

use super::error::{MotionError, finite, positive};

/// Where a body sphere sits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum SphereAnchor {
    /// On the segment from joint `from`'s origin to joint `to`'s origin, at `fraction` of the way
    /// (the link between them is moved by the first `to` joints).
    Link {
        /// Index (0-based, as in [`ChainFrames::joints`]) of the joint whose origin starts the
        /// segment.
        from: usize,
        /// Index of the joint whose origin ends it: greater than `from`, below 7.
        to: usize,
        /// Where on the segment, 0 at `from`'s origin to 1 at `to`'s.
        fraction: f64,
    },
    /// Fixed in the hand: the centre's position in the palm frame (m), moved by all 7 joints.
    Hand(Vector3<f64>),
}

/// One sphere of the arm's body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BodySphere {
    /// Where its centre is on the arm.
    pub anchor: SphereAnchor,
    /// Radius (m): the link's or the hand's extent around the centre, so a repeller's clearance
    /// is measured from the arm's surface.
    pub radius: f64,
}

/// A body sphere posed at one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlacedSphere {
    /// Centre in the world (m).
    pub centre: Vector3<f64>,
    /// Centre in the arm-base frame (m), for the Jacobian.
    pub centre_in_arm_base: Vector3<f64>,
    /// The sphere's radius (m), as in its [`BodySphere`].
    pub radius: f64,
    /// How many joints move it (the first `moving`): the `moving` argument of
    /// [`Lwr4::jacobian_of_point`](rosie_drivers::Lwr4::jacobian_of_point).
    pub moving: usize,
    /// True for the hand's spheres (handled by modulating the hand's velocity).
    pub on_hand: bool,
}

/// The spheres covering the arm and hand.
///
/// The repellers act on the whole arm, not only on the tool: the LWR-4's upper arm, forearm and
/// wrist are covered by spheres on the links (on the segments between joint origins, with the
/// radii of the link capsules), and the hand by two (palm, and fingers around the grasp centre).
/// Each sphere knows how many joints move it, so its velocity is `J_point · qd` through the
/// drivers' `jacobian_of_point`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmBody {
    /// The spheres, at most [`MAX_BODY_SPHERES`].
    pub spheres: Vec<BodySphere>,
}

/// At most this many body spheres (the IK's extra rows are held in a fixed array).
pub const MAX_BODY_SPHERES: usize = 16;

impl Default for ArmBody {
    /// Upper arm (joint 2 to joint 4, radius 6.5 cm), forearm (joint 4 to joint 6, 6 cm), the
    /// wrist, and the hand: the palm and the open fingers.
    fn default() -> Self {
        let link = |from, to, fraction, radius| BodySphere {
            anchor: SphereAnchor::Link { from, to, fraction },
            radius,
        };
        Self {
            spheres: vec![
                link(1, 3, 0.5, 0.065),
                link(1, 3, 1.0, 0.07),
                link(3, 5, 0.5, 0.06),
                link(3, 5, 1.0, 0.06),
                BodySphere {
                    anchor: SphereAnchor::Hand(Vector3::new(0.0, 0.0, -0.1)),
                    radius: 0.05,
                },
                BodySphere {
                    anchor: SphereAnchor::Hand(Vector3::new(0.0, 0.0, -0.015)),
                    radius: 0.075,
                },
                BodySphere {
                    anchor: SphereAnchor::Hand(Vector3::new(0.0, 0.0, 0.07)),
                    radius: 0.07,
                },
            ],
        }
    }
}

impl ArmBody {
    /// A [`MotionError`] for more than [`MAX_BODY_SPHERES`] spheres, a radius that is not finite
    /// and positive, a link anchor with `from >= to`, `to >= 7` or a fraction outside [0, 1], or
    /// a hand offset that is not finite.
    pub fn validate(&self) -> Result<(), MotionError> {
        if self.spheres.len() > MAX_BODY_SPHERES {
            return Err(MotionError::InvalidParameter {
                what: "arm body",
                reason: format!("{} spheres, at most {MAX_BODY_SPHERES}", self.spheres.len()),
            });
        }
        for s in &self.spheres {
            positive("body sphere radius", s.radius)?;
            match s.anchor {
                SphereAnchor::Link { from, to, fraction } => {
                    if from >= to || to >= JOINTS || !(0.0..=1.0).contains(&fraction) {
                        return Err(MotionError::InvalidParameter {
                            what: "body sphere anchor",
                            reason: format!("link {from}->{to} at {fraction}"),
                        });
                    }
                }
                SphereAnchor::Hand(p) => finite("body sphere offset", p.iter())?,
            }
        }
        Ok(())
    }

    /// Pose sphere `i` at the chain frames `chain` (arm-base frame), the arm and hand mounted as
    /// `mount`. Panics if `i` is out of range.
    pub fn place(&self, i: usize, chain: &ChainFrames, mount: &HandMount) -> PlacedSphere {
        let s = &self.spheres[i];
        let (in_base, moving, on_hand) = match s.anchor {
            SphereAnchor::Link { from, to, fraction } => {
                let a = chain.joints[from].translation.vector;
                let b = chain.joints[to].translation.vector;
                (a + (b - a) * fraction, to, false)
            }
            SphereAnchor::Hand(p) => (
                (chain.flange * mount.palm_in_flange * Point3::from(p)).coords,
                JOINTS,
                true,
            ),
        };
        PlacedSphere {
            centre: (mount.arm_base_in_world * Point3::from(in_base)).coords,
            centre_in_arm_base: in_base,
            radius: s.radius,
            moving,
            on_hand,
        }
    }
}
