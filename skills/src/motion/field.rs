//! The vector field: at every instant, which way the hand should move.

use nalgebra::{Isometry3, Matrix3, Unit, Vector3, Vector6};
use serde::{Deserialize, Serialize};

use rosie_drivers::body::{BodyPart, PartShape, RobotBody};

use super::body::{Witness, witness_to_plane, witness_to_point};
use super::error::{MotionError, finite, positive};

/// At most this many repellers of each kind (the controller's per-cycle work is bounded).
pub const MAX_REPELLERS: usize = 64;

/// At most this many spheres cover one perceived object ([`SphereRepeller::cover_gaussian`]).
pub const MAX_COVER_SPHERES: usize = 8;

/// The point attractor to the goal pose of the hand.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Attractor {
    /// Goal pose of the hand in the world.
    pub goal: Isometry3<f64>,
    /// Linear speed limit (m/s).
    pub max_speed: f64,
    /// Angular speed limit (rad/s).
    pub max_angular_speed: f64,
    /// Speed per metre of distance near the goal (1/s).
    pub gain: f64,
    /// Angular speed per radian near the goal (1/s).
    pub angular_gain: f64,
    /// Deceleration planned for the arrival (m/s²).
    pub deceleration: f64,
    /// Angular deceleration planned for the arrival (rad/s²).
    pub angular_deceleration: f64,
}

impl Attractor {
    /// An attractor to `goal` with the default speeds (a calm 0.25 m/s approach).
    pub fn new(goal: Isometry3<f64>) -> Self {
        Self {
            goal,
            max_speed: 0.25,
            max_angular_speed: 0.8,
            gain: 3.0,
            angular_gain: 3.0,
            deceleration: 0.4,
            angular_deceleration: 1.5,
        }
    }

    /// A [`MotionError`] unless the goal is finite with a unit quaternion and every speed, gain
    /// and deceleration is finite and positive.
    pub fn validate(&self) -> Result<(), MotionError> {
        finite("goal position", self.goal.translation.vector.iter())?;
        finite("goal orientation", self.goal.rotation.coords.iter())?;
        if (self.goal.rotation.coords.norm() - 1.0).abs() > 1e-6 {
            return Err(MotionError::InvalidParameter {
                what: "goal orientation",
                reason: "quaternion is not unit".into(),
            });
        }
        positive("max speed", self.max_speed)?;
        positive("max angular speed", self.max_angular_speed)?;
        positive("attractor gain", self.gain)?;
        positive("angular gain", self.angular_gain)?;
        positive("deceleration", self.deceleration)?;
        positive("angular deceleration", self.angular_deceleration)
    }

    /// The hand twist (linear, then angular; world frame) toward the goal from `hand`.
    pub fn twist(&self, hand: &Isometry3<f64>) -> Vector6<f64> {
        let dp = self.goal.translation.vector - hand.translation.vector;
        let dr = (self.goal.rotation * hand.rotation.inverse()).scaled_axis();
        let v = along(
            &dp,
            arrival_speed(dp.norm(), self.gain, self.max_speed, self.deceleration),
        );
        let w = along(
            &dr,
            arrival_speed(
                dr.norm(),
                self.angular_gain,
                self.max_angular_speed,
                self.angular_deceleration,
            ),
        );
        Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
    }

    /// Distance (m) and angle (rad) from `hand` to the goal.
    pub fn error(&self, hand: &Isometry3<f64>) -> (f64, f64) {
        let dp = self.goal.translation.vector - hand.translation.vector;
        let dr = (self.goal.rotation * hand.rotation.inverse()).angle();
        (dp.norm(), dr)
    }
}

/// The arrival profile: linear near the goal, constant deceleration, speed limit.
pub fn arrival_speed(distance: f64, gain: f64, max: f64, deceleration: f64) -> f64 {
    (gain * distance)
        .min(max)
        .min((2.0 * deceleration * distance).sqrt())
}

fn along(v: &Vector3<f64>, speed: f64) -> Vector3<f64> {
    let n = v.norm();
    if n < 1e-12 {
        Vector3::zeros()
    } else {
        v * (speed / n)
    }
}

/// How a repeller's influence ramps up as a body comes closer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Influence {
    /// Clearance (surface to surface, m) at which the repeller starts to act.
    pub range: f64,
    /// Clearance (m) below which the full effect applies and the body is pushed out; in
    /// `0..range`.
    pub safety: f64,
    /// Speed away from the repeller at zero clearance (m/s).
    pub push_speed: f64,
}

impl Influence {
    /// A [`MotionError::InvalidParameter`] unless `range` and `push_speed` are finite and positive
    /// and `safety` is in `0..range`.
    pub fn validate(&self) -> Result<(), MotionError> {
        positive("influence range", self.range)?;
        positive("push speed", self.push_speed)?;
        if !(self.safety.is_finite() && self.safety >= 0.0 && self.safety < self.range) {
            return Err(MotionError::InvalidParameter {
                what: "safety distance",
                reason: format!("{} must be in 0..range ({})", self.safety, self.range),
            });
        }
        Ok(())
    }

    /// This influence for a part that will end, at the goal, `goal_clearance` from the
    /// repeller: felt only from that clearance in, when that is nearer than the range and
    /// beyond the safety distance.
    ///
    /// Why: a goal inside a repeller's range is a local minimum of the field. The hand slows as
    /// it nears the goal and, at a sphere, slides along its surface instead, and stops short: a
    /// top grasp's approach pose, 10 cm over the object, stalled 2 cm short of it in the Table-I
    /// run (`examples/table1_reach.rs`) under the 12 cm range of the object's own repeller. The
    /// part is held back only where it would come nearer than it will be at the goal. A goal
    /// that puts the part inside the safety distance keeps the full influence: it is not a goal
    /// the arm should reach (a fingertip 1 mm over the table, which the compliant arm's swing
    /// took 2.7 mm into it in the goal benchmark), and the preview calls it unreachable.
    pub fn up_to(&self, goal_clearance: f64) -> Influence {
        if goal_clearance.is_nan() || goal_clearance <= self.safety || goal_clearance >= self.range
        {
            return *self;
        }
        Influence {
            range: goal_clearance,
            ..*self
        }
    }

    /// This influence for a part heading toward the repeller at `speed` (m/s; 0 or less when
    /// it is not): range and safety distance both moved out by the distance the part covers in
    /// `delay` (s) at that speed, and the range by its braking distance at `deceleration`
    /// (m/s²) too, so that the part starts to slow where it can still stop.
    ///
    /// Why: the table's 1.5 cm range on the hand is ample for a hand arriving at a grasp, which
    /// decelerates, but not for one swinging down at the field's 0.25 m/s top speed, which
    /// covers it in 60 ms; near the arm's singularities the joints cannot turn the hand that
    /// fast, and a fingertip went 2.7 mm into the table in the goal benchmark
    /// (`examples/reach_benchmark.rs`, seed 7).
    pub fn braking(&self, speed: f64, deceleration: f64, delay: f64) -> Influence {
        if speed.is_nan() || speed <= 0.0 || deceleration <= 0.0 {
            return *self;
        }
        let lead = speed * delay.max(0.0);
        Influence {
            range: self.range + lead + speed * speed / (2.0 * deceleration),
            safety: self.safety + lead,
            push_speed: self.push_speed,
        }
    }

    /// 0 outside the range, rising smoothly to 1 at the safety distance.
    pub fn strength(&self, clearance: f64) -> f64 {
        if clearance >= self.range {
            return 0.0;
        }
        let x = ((self.range - clearance) / (self.range - self.safety)).clamp(0.0, 1.0);
        x * x * (3.0 - 2.0 * x)
    }

    /// Speed away from the repeller: a gentle push across the range (so links start to yield
    /// early), growing to `push_speed` as the clearance falls to zero inside the safety distance.
    pub fn push(&self, clearance: f64) -> f64 {
        let s = self.strength(clearance);
        let inside = if clearance < self.safety {
            ((self.safety - clearance) / self.safety.max(1e-3)).min(1.0)
        } else {
            0.0
        };
        self.push_speed * (0.3 * s + 0.7 * inside)
    }
}

/// How one repeller acts on each kind of body part: the arm's links (upper arm, forearm, wrist),
/// the palm, the fingers. `None`: it does not act on that kind at all.
///
/// Why per kind: the table must keep the links and the palm well clear but let the fingertips
/// come down to the height a grasp of a 4 cm object needs; and the target of a grasp must keep
/// repelling the arm while the palm and fingers close around it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Influences {
    /// On the upper arm, forearm and wrist.
    pub arm: Option<Influence>,
    /// On the palm.
    pub palm: Option<Influence>,
    /// On the finger segments.
    pub fingers: Option<Influence>,
}

impl Influences {
    /// The same influence on every part.
    pub fn all(influence: Influence) -> Self {
        Self {
            arm: Some(influence),
            palm: Some(influence),
            fingers: Some(influence),
        }
    }

    /// The influence on `part`, if any.
    pub fn on(&self, part: BodyPart) -> Option<&Influence> {
        match part {
            BodyPart::Palm => self.palm.as_ref(),
            BodyPart::Finger { .. } => self.fingers.as_ref(),
            BodyPart::UpperArm | BodyPart::Forearm | BodyPart::Wrist => self.arm.as_ref(),
        }
    }

    /// This one with the palm and fingers left free: for the target of a grasp, which the hand
    /// must close around while the arm keeps clear of it.
    pub fn sparing_hand(self) -> Self {
        Self {
            palm: None,
            fingers: None,
            ..self
        }
    }

    /// A [`MotionError`] unless every influence given is valid.
    pub fn validate(&self) -> Result<(), MotionError> {
        [self.arm, self.palm, self.fingers]
            .iter()
            .flatten()
            .try_for_each(Influence::validate)
    }
}

/// The table's influence on the links: felt from 5 cm, kept 1 cm clear, pushed out at up to
/// 0.1 m/s (the values the controller has used since it was built; the links never need to come
/// near the table).
pub const TABLE_ON_ARM: Influence = Influence {
    range: 0.05,
    safety: 0.01,
    push_speed: 0.1,
};

/// The table's influence on the palm and fingers: felt from [`HAND_TABLE_MARGIN`], kept 5 mm
/// clear (about the arm base's calibration error, 0-5 mm), pushed out at up to 0.05 m/s. The
/// grasp planner keeps every planned hand pose at least [`HAND_TABLE_MARGIN`] above the table
/// (`HandModel::table_margin`), so the table never slows a planned grasp.
pub const TABLE_ON_HAND: Influence = Influence {
    range: HAND_TABLE_MARGIN,
    safety: 0.005,
    push_speed: 0.05,
};

/// How far above the table a planned hand keeps its palm and fingertips' surfaces (m): the
/// range of [`TABLE_ON_HAND`]. 1.5 cm: three times the table's safety distance, so the push-out
/// (at 5 mm) has room, and small enough that a top grasp's fingertips reach below the middle of
/// a 5 cm-tall object (the seed grasps objects from 4 cm up; for those the pinch is above the
/// middle).
pub const HAND_TABLE_MARGIN: f64 = 0.015;

/// A plane the robot stays on the positive side of (the table top, a wall).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlaneRepeller {
    /// A point on the plane (world).
    pub point: Vector3<f64>,
    /// Unit normal toward the free side (world).
    pub normal: Unit<Vector3<f64>>,
    /// How its effect ramps up with a part's clearance from the plane, per kind of part.
    pub influence: Influences,
}

impl PlaneRepeller {
    /// The table top at height `z`, free side up: [`TABLE_ON_ARM`] on the links,
    /// [`TABLE_ON_HAND`] on the palm and fingers.
    pub fn table(z: f64) -> Self {
        Self {
            point: Vector3::new(0.0, 0.0, z),
            normal: Vector3::z_axis(),
            influence: Influences {
                arm: Some(TABLE_ON_ARM),
                palm: Some(TABLE_ON_HAND),
                fingers: Some(TABLE_ON_HAND),
            },
        }
    }

    /// Clearance (m, negative when it cuts the plane) of a sphere (`centre` in the world,
    /// `radius` m) from the plane, and the unit direction away (the normal).
    pub fn clearance(&self, centre: &Vector3<f64>, radius: f64) -> (f64, Vector3<f64>) {
        (
            self.normal.dot(&(centre - self.point)) - radius,
            self.normal.into_inner(),
        )
    }

    /// A [`MotionError`] unless the point and normal are finite and the influence is valid.
    pub fn validate(&self) -> Result<(), MotionError> {
        finite("plane point", self.point.iter())?;
        finite("plane normal", self.normal.iter())?;
        self.influence.validate()
    }
}

/// A sphere the robot keeps out of (an obstacle).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SphereRepeller {
    /// Centre of the obstacle (m, world).
    pub centre: Vector3<f64>,
    /// Radius of the obstacle (m); clearances are measured from this surface.
    pub radius: f64,
    /// How its effect ramps up with a part's clearance from the sphere, per kind of part.
    pub influence: Influences,
}

impl SphereRepeller {
    /// A sphere at `centre` (m, world) of `radius` (m), with the default influence for
    /// obstacles: felt from 12 cm, kept 2 cm clear, pushed out at up to 0.15 m/s.
    pub fn new(centre: Vector3<f64>, radius: f64) -> Self {
        Self {
            centre,
            radius,
            influence: Influences::all(Influence {
                range: 0.12,
                safety: 0.02,
                push_speed: 0.15,
            }),
        }
    }

    /// The farthest any of its influences reaches (m).
    pub fn reach(&self) -> f64 {
        let i = &self.influence;
        [i.arm, i.palm, i.fingers]
            .iter()
            .flatten()
            .map(|i| i.range)
            .fold(0.0, f64::max)
    }

    /// This sphere acting on the arm's links only: the target of a grasp, which the palm and
    /// fingers must close around.
    pub fn sparing_hand(self) -> Self {
        Self {
            influence: self.influence.sparing_hand(),
            ..self
        }
    }

    /// The sphere around a perceived object: its mean, and `sigmas` standard deviations along
    /// the covariance's largest axis (2 covers the seen points of a box-like cluster).
    pub fn from_gaussian(
        mean: &Vector3<f64>,
        covariance: &Matrix3<f64>,
        sigmas: f64,
    ) -> Result<Self, MotionError> {
        finite("obstacle mean", mean.iter())?;
        finite("obstacle covariance", covariance.iter())?;
        positive("sigmas", sigmas)?;
        let sym = (covariance + covariance.transpose()) * 0.5;
        let largest = sym.symmetric_eigenvalues().max();
        if largest <= 0.0 {
            return Err(MotionError::InvalidParameter {
                what: "obstacle covariance",
                reason: "not positive".into(),
            });
        }
        Ok(Self::new(*mean, sigmas * largest.sqrt()))
    }

    /// Spheres covering the ellipsoid `sigmas` standard deviations around a perceived object
    /// (its mean and covariance, world frame): at most [`MAX_COVER_SPHERES`], on its longest
    /// axis. One sphere for a round object; for a long one (a lying roll, a bottle) a row of
    /// them, where the one sphere of [`SphereRepeller::from_gaussian`] would reach half the
    /// object's length out on every side and fill the space a grasp needs.
    ///
    /// Why it covers: the capsule of radius `b` (the ellipsoid's middle semi-axis) on the
    /// longest axis from `-(a - b)` to `a - b` contains the ellipsoid (a point at `x` along the
    /// axis lies within `b |x| / a` of it, and `|x| - (a - b) <= b |x| / a` for `|x| <= a`), and
    /// spheres of radius `sqrt(b^2 + (s / 2)^2)` at spacing `s` along that segment, both ends
    /// included, contain the capsule. The spacing is at most `b`, or larger when the count is
    /// capped at [`MAX_COVER_SPHERES`], the radius growing with it.
    pub fn cover_gaussian(
        mean: &Vector3<f64>,
        covariance: &Matrix3<f64>,
        sigmas: f64,
    ) -> Result<Vec<Self>, MotionError> {
        finite("obstacle mean", mean.iter())?;
        finite("obstacle covariance", covariance.iter())?;
        positive("sigmas", sigmas)?;
        let sym = (covariance + covariance.transpose()) * 0.5;
        let eig = sym.symmetric_eigen();
        let mut order = [0, 1, 2];
        order.sort_by(|&i, &j| eig.eigenvalues[j].total_cmp(&eig.eigenvalues[i]));
        let (l1, l2) = (eig.eigenvalues[order[0]], eig.eigenvalues[order[1]]);
        if l1 <= 0.0 {
            return Err(MotionError::InvalidParameter {
                what: "obstacle covariance",
                reason: "not positive".into(),
            });
        }
        let a = sigmas * l1.sqrt();
        let b = sigmas * l2.max(0.0).sqrt();
        let half = a - b;
        if half <= 1e-9 || b <= 1e-9 {
            return Ok(vec![Self::new(*mean, a)]);
        }
        let axis: Vector3<f64> = eig.eigenvectors.column(order[0]).into_owned();
        // Spheres at spacing s <= b along the segment, both ends included.
        let n = ((2.0 * half / b).ceil() as usize + 1).min(MAX_COVER_SPHERES);
        let s = 2.0 * half / (n - 1) as f64;
        let r = (b * b + s * s / 4.0).sqrt();
        Ok((0..n)
            .map(|k| Self::new(mean + axis * (-half + s * k as f64), r))
            .collect())
    }

    /// Clearance (m, surface to surface, negative when they overlap) of a sphere (`centre` in the
    /// world, `radius` m) from this one, and the unit direction away (world z when the centres
    /// coincide).
    pub fn clearance(&self, centre: &Vector3<f64>, radius: f64) -> (f64, Vector3<f64>) {
        let d = centre - self.centre;
        let n = d.norm();
        let dir = if n > 1e-9 { d / n } else { Vector3::z() };
        (n - self.radius - radius, dir)
    }

    /// A [`MotionError`] unless the centre is finite, the radius finite and positive and the
    /// influence valid.
    pub fn validate(&self) -> Result<(), MotionError> {
        finite("sphere centre", self.centre.iter())?;
        positive("sphere radius", self.radius)?;
        self.influence.validate()
    }
}

/// The whole field: an optional goal and the repellers.
///
/// No trajectory is planned: the arm is compliant and may be pushed, so the field is evaluated
/// afresh from wherever the arm is, every control cycle. It is made of
///
/// - a **point attractor** to the goal pose (position and orientation). Its speed is
///   `min(gain·d, max_speed, sqrt(2·deceleration·d))`: a speed limit far away, a constant
///   deceleration on arrival and an exponential finish, so the hand arrives without overshoot;
/// - **planar repellers** (the table top, walls) and **spherical repellers** (obstacles from
///   perception, their Gaussians covered by rows of spheres), each acting on the kinds of body
///   part its [`Influences`] name, at each part's nearest point (its witness). For the palm and
///   fingers they *modulate* the attractor's velocity: near a repeller the component of the
///   witness's velocity toward it is removed and, for a sphere, turned tangentially, so the hand
///   slides around the obstacle instead of stopping in front of it (the local minimum of a plain
///   potential field); never faster in than the part can stop from; inside the safety distance
///   they push out; and only where the part would come nearer than it will be at the goal
///   ([`Influence::up_to`]). For the links, and for a hand part in range, they give one-sided
///   rows the IK follows (see [`rosie_drivers::ik::WeightedDls`]): held from coming nearer,
///   pushed out inside the safety distance.
///
/// The field is plain data: a skill builds a new one and hands it to the running controller,
/// which switches at the start of its next cycle (reconfigurable while running).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct VectorField {
    /// Without a goal the arm brakes and holds still (repellers still push).
    pub attractor: Option<Attractor>,
    /// Planes to stay above (the table top, walls); at most [`MAX_REPELLERS`].
    pub planes: Vec<PlaneRepeller>,
    /// Obstacles to keep clear of; at most [`MAX_REPELLERS`].
    pub spheres: Vec<SphereRepeller>,
}

/// What the repellers do to one part of the body ([`VectorField::repulsion`] for the links,
/// the strongest one on a hand part in the controller's modulation); all in the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Repulsion {
    /// Unit direction away from the strongest active repeller (the nearest, for equal
    /// influences).
    pub normal: Vector3<f64>,
    /// Speed away from it (m/s): the gentle push across the range, growing inside the safety
    /// distance ([`Influence::push`]).
    pub speed: f64,
    /// What the part's speed away from it must at least be (m/s): its push-out inside the
    /// safety distance; outside, 0, or for a hand part minus the fastest it may head in and
    /// still stop at the safety distance.
    pub push_out: f64,
    /// Strength 0..1 of that repeller ([`Influence::strength`]).
    pub strength: f64,
    /// Smallest clearance to any repeller (m).
    pub clearance: f64,
}

impl VectorField {
    /// A field with this goal and no repellers.
    pub fn to(goal: Isometry3<f64>) -> Self {
        Self {
            attractor: Some(Attractor::new(goal)),
            ..Default::default()
        }
    }

    /// Every value finite and in range, and not more repellers than one cycle handles.
    pub fn validate(&self) -> Result<(), MotionError> {
        if let Some(a) = &self.attractor {
            a.validate()?;
        }
        for (what, count) in [
            ("planar", self.planes.len()),
            ("spherical", self.spheres.len()),
        ] {
            if count > MAX_REPELLERS {
                return Err(MotionError::TooManyRepellers {
                    what,
                    count,
                    max: MAX_REPELLERS,
                });
            }
        }
        self.planes.iter().try_for_each(PlaneRepeller::validate)?;
        self.spheres.iter().try_for_each(SphereRepeller::validate)
    }

    /// Every repeller that acts on `part`, met at its witness on `shape`: the clearance (m,
    /// negative inside), the unit direction away from the repeller, the witness's centre, its
    /// influence, and whether it is a sphere (which the hand goes around) or a plane.
    pub fn acting_on<'a>(
        &'a self,
        part: BodyPart,
        shape: &'a PartShape,
    ) -> impl Iterator<Item = Contact<'a>> + 'a {
        let planes = self
            .planes
            .iter()
            .filter_map(move |r| plane_contact(r, part, shape));
        let spheres = self
            .spheres
            .iter()
            .filter_map(move |r| sphere_contact(r, part, shape));
        planes.chain(spheres)
    }

    /// The largest push-out speed of any repeller on any part (m/s; 0 with none).
    pub fn max_push(&self) -> f64 {
        let influences = self
            .planes
            .iter()
            .map(|r| &r.influence)
            .chain(self.spheres.iter().map(|r| &r.influence));
        influences
            .flat_map(|i| [i.arm, i.palm, i.fingers])
            .flatten()
            .map(|i| i.push_speed)
            .fold(0.0, f64::max)
    }

    /// Whether some part of `body` is inside the safety distance of a repeller that acts on it:
    /// a configuration the field would push out of, so not one to move to.
    pub fn intrudes(&self, body: &RobotBody) -> bool {
        body.parts()
            .flat_map(|(part, shape)| self.acting_on(part, shape))
            .any(|c| c.clearance < c.influence.safety)
    }

    /// Smallest clearance of any part of `body` from every repeller that acts on it (infinite
    /// with none).
    pub fn clearance(&self, body: &RobotBody) -> f64 {
        body.parts()
            .flat_map(|(part, shape)| self.acting_on(part, shape))
            .map(|c| c.clearance)
            .fold(f64::INFINITY, f64::min)
    }

    /// Modulate the hand's linear velocity `v` (world), the hand turning at `w` about
    /// `hand_origin`, for one part of the hand: for each repeller that acts on it, remove the
    /// part of its witness's velocity toward the repeller (turning it along a sphere's surface)
    /// and push out inside the safety distance. The witness's velocity includes the turn
    /// (`v + w x r`), so a fingertip swung toward the table by a rotation is held back too.
    /// `at_goal` is the same part with the hand at the goal: each repeller acts only where the
    /// part would come nearer than it will be there ([`Influence::up_to`]).
    pub fn modulate(
        &self,
        part: BodyPart,
        shape: &PartShape,
        at_goal: Option<&PartShape>,
        hand_origin: &Vector3<f64>,
        v: &Vector3<f64>,
        w: &Vector3<f64>,
    ) -> Vector3<f64> {
        let mut nearest = f64::INFINITY;
        self.modulate_part(
            part,
            shape,
            None,
            at_goal,
            hand_origin,
            0.0,
            v,
            w,
            &Braking::default(),
            &mut nearest,
            &mut None,
        )
    }

    /// [`modulate`](Self::modulate) as the controller asks it. With `also` (the same part where
    /// the arm is measured, `shape` being where it is commanded), each repeller acts on whichever
    /// of the two is nearer it. `braking` says how the hand is moving now and how fast it can
    /// slow ([`Influence::braking`]); its default leaves the influences as they are. `nearest` is
    /// lowered to the part's smallest clearance to the repellers that act on it (for a sphere
    /// passed over, a lower bound of it). `strongest` is set to the strongest repeller's
    /// repulsion on the part and its witness, when it is stronger than the one given.
    ///
    /// Two tests pass a repeller over without changing the answer: a sphere whose clearance
    /// from the part's bounding sphere exceeds its range on this kind of part stretched by the
    /// braking distance at an upper bound of any witness's speed (the hand's speed plus its turn
    /// times `lever`, the farthest a part can be from `hand_origin`); and a contact whose
    /// clearance exceeds the range stretched at that witness's own speed. Past either there is no
    /// strength, no push, and the braking bound allows more than the witness's speed.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn modulate_part<'a>(
        &'a self,
        part: BodyPart,
        shape: &PartShape,
        also: Option<&PartShape>,
        at_goal: Option<&PartShape>,
        hand_origin: &Vector3<f64>,
        lever: f64,
        v: &Vector3<f64>,
        w: &Vector3<f64>,
        braking: &Braking,
        nearest: &mut f64,
        strongest: &mut Option<(Repulsion, Vector3<f64>)>,
    ) -> Vector3<f64> {
        let mut out = *v;
        let nearer = |c: Contact<'a>, d: Option<Contact<'a>>| match d {
            Some(d) if d.clearance < c.clearance => d,
            _ => c,
        };
        let bounds = [Some(shape), also].map(|s| s.map(bounding_sphere));
        let mut skipped = f64::INFINITY;
        let n_planes = self.planes.len();
        for k in 0..n_planes + self.spheres.len() {
            // How fast a witness can head in now, at most: the hand's speed (as asked, which
            // earlier repellers may have raised, or as it moves) and its turn at the lever.
            let speed = out.norm().max(braking.linear.norm())
                + w.norm().max(braking.angular.norm()) * lever;
            let contact = if k < n_planes {
                let r = &self.planes[k];
                plane_contact(r, part, shape)
                    .map(|c| nearer(c, also.and_then(|s| plane_contact(r, part, s))))
            } else {
                let r = &self.spheres[k - n_planes];
                let Some(inf) = r.influence.on(part) else {
                    continue;
                };
                let bound = bounds
                    .iter()
                    .flatten()
                    .map(|(centre, radius)| (r.centre - centre).norm() - radius - r.radius)
                    .fold(f64::INFINITY, f64::min);
                if bound > inf.range + braking.stretch(speed) {
                    skipped = skipped.min(bound);
                    continue;
                }
                sphere_contact(r, part, shape)
                    .map(|c| nearer(c, also.and_then(|s| sphere_contact(r, part, s))))
            };
            let Some(c) = contact else {
                continue;
            };
            *nearest = nearest.min(c.clearance);
            let turn = w.cross(&(c.witness - hand_origin));
            let point = out + turn;
            // Heading in as asked, or as the arm is moving now: whichever is faster.
            let moving = braking.linear + braking.angular.cross(&(c.witness - hand_origin));
            let toward = (-point.dot(&c.normal)).max(-moving.dot(&c.normal));
            if c.clearance > c.influence.range + braking.stretch(toward) {
                continue;
            }
            let goal_clearance = at_goal
                .and_then(|s| {
                    if k < n_planes {
                        plane_contact(&self.planes[k], part, s)
                    } else {
                        sphere_contact(&self.spheres[k - n_planes], part, s)
                    }
                })
                .map_or(f64::INFINITY, |g| g.clearance);
            let inf = c.influence.up_to(goal_clearance).braking(
                toward,
                braking.deceleration,
                braking.delay,
            );
            let strength = inf.strength(c.clearance);
            // The fastest the witness may head in and still stop at the safety distance.
            let allowed = braking.allowed(c.clearance - c.influence.safety);
            if strength > 0.0 && strongest.is_none_or(|(r, _)| strength > r.strength) {
                let push = inf.push(c.clearance);
                let push_out = push * push_only(c.clearance, &inf);
                *strongest = Some((
                    Repulsion {
                        normal: c.normal,
                        speed: push,
                        push_out: if push_out > 0.0 { push_out } else { -allowed },
                        strength,
                        clearance: c.clearance,
                    },
                    c.witness,
                ));
            }
            let mut deflected = deflect(&point, &c.normal, strength, c.sphere);
            // And never faster in than it can stop from (a bound, not a ramp: the smooth
            // strength alone let a fingertip swinging down at 0.2 m/s keep most of its speed
            // into the last centimetre).
            let heading_in = -deflected.dot(&c.normal);
            if braking.deceleration > 0.0 && heading_in > allowed {
                deflected += c.normal * (heading_in - allowed);
            }
            out =
                deflected - turn + c.normal * inf.push(c.clearance) * push_only(c.clearance, &inf);
        }
        *nearest = nearest.min(skipped);
        out
    }

    /// The repulsion felt by a part of the arm: direction and speed away from the strongest
    /// active repeller, and the witness it acts at (world). `None` when every repeller is out of
    /// range. `nearest_overall` is lowered to the part's smallest clearance to any repeller.
    pub fn repulsion(
        &self,
        part: BodyPart,
        shape: &PartShape,
        nearest_overall: &mut f64,
    ) -> Option<(Repulsion, Vector3<f64>)> {
        let mut best: Option<(Repulsion, Vector3<f64>)> = None;
        let mut nearest = f64::INFINITY;
        let mut consider = |c: Contact<'_>| {
            nearest = nearest.min(c.clearance);
            let s = c.influence.strength(c.clearance);
            if s > 0.0 && best.is_none_or(|(b, _)| s > b.strength) {
                best = Some((
                    Repulsion {
                        normal: c.normal,
                        speed: c.influence.push(c.clearance),
                        push_out: c.influence.push(c.clearance)
                            * push_only(c.clearance, c.influence),
                        strength: s,
                        clearance: c.clearance,
                    },
                    c.witness,
                ));
            }
        };
        for c in self
            .planes
            .iter()
            .filter_map(|r| plane_contact(r, part, shape))
        {
            consider(c);
        }
        // Spheres beyond their range on this kind of part from the part's bounding sphere are
        // passed over on that bound (no strength, no push), which counts for `nearest_overall`
        // (a lower bound of the clearance); the repulsion's own `clearance` is of the repellers
        // looked at.
        let (centre, radius) = bounding_sphere(shape);
        let mut skipped = f64::INFINITY;
        for r in &self.spheres {
            let Some(inf) = r.influence.on(part) else {
                continue;
            };
            let bound = (r.centre - centre).norm() - radius - r.radius;
            if bound > inf.range {
                skipped = skipped.min(bound);
            } else if let Some(c) = sphere_contact(r, part, shape) {
                consider(c);
            }
        }
        *nearest_overall = nearest_overall.min(skipped).min(nearest);
        best.map(|(mut b, p)| {
            b.clearance = nearest;
            (b, p)
        })
    }
}

/// How the hand is moving and how it slows, for [`Influence::braking`] in
/// [`VectorField::modulate_part`]. The default (all zero) leaves the influences as they are.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Braking {
    /// The hand's linear velocity now (world, m/s): its Jacobian times the commanded joint
    /// velocity.
    pub linear: Vector3<f64>,
    /// Its angular velocity now (world, rad/s).
    pub angular: Vector3<f64>,
    /// How fast it can slow (m/s²).
    pub deceleration: f64,
    /// How long before it starts to (s).
    pub delay: f64,
}

impl Braking {
    /// How far braking stretches a range at a witness speed `speed` toward the repeller (m):
    /// the distance covered in the delay and the stopping distance; 0 without a deceleration.
    pub(crate) fn stretch(&self, speed: f64) -> f64 {
        if self.deceleration <= 0.0 || speed.is_nan() || speed <= 0.0 {
            return 0.0;
        }
        speed * self.delay.max(0.0) + speed * speed / (2.0 * self.deceleration)
    }

    /// The fastest a part `gap` (m) from where it must stop may head in, and still stop there:
    /// the `v` with `v delay + v^2 / (2 deceleration) = gap`; 0 at or inside it, and no bound
    /// (infinite) without a deceleration.
    pub(crate) fn allowed(&self, gap: f64) -> f64 {
        if self.deceleration <= 0.0 {
            return f64::INFINITY;
        }
        if gap.is_nan() || gap <= 0.0 {
            return 0.0;
        }
        let (a, t) = (self.deceleration, self.delay.max(0.0));
        a * ((t * t + 2.0 * gap / a).sqrt() - t)
    }
}

/// A sphere that contains `shape`: its centre and radius (m).
fn bounding_sphere(shape: &PartShape) -> (Vector3<f64>, f64) {
    match shape {
        PartShape::Capsule(c) => ((c.a + c.b) * 0.5, (c.b - c.a).norm() * 0.5 + c.radius),
        PartShape::Cuboid(b) => (b.pose.translation.vector, b.half_extents.norm()),
    }
}

/// The plane `r` met by `part`, if it acts on that kind of part.
fn plane_contact<'a>(
    r: &'a PlaneRepeller,
    part: BodyPart,
    shape: &PartShape,
) -> Option<Contact<'a>> {
    let w = witness_to_plane(shape, &r.normal);
    contact(
        &r.influence,
        part,
        &w,
        r.clearance(&w.centre, w.radius),
        false,
    )
}

/// The sphere `r` met by `part`, if it acts on that kind of part.
fn sphere_contact<'a>(
    r: &'a SphereRepeller,
    part: BodyPart,
    shape: &PartShape,
) -> Option<Contact<'a>> {
    let w = witness_to_point(shape, &r.centre);
    contact(
        &r.influence,
        part,
        &w,
        r.clearance(&w.centre, w.radius),
        true,
    )
}

/// The contact of a repeller with `influence` and a part met at witness `w`, with the
/// clearance and direction away that the repeller gives there.
fn contact<'a>(
    influence: &'a Influences,
    part: BodyPart,
    w: &Witness,
    (clearance, normal): (f64, Vector3<f64>),
    sphere: bool,
) -> Option<Contact<'a>> {
    Some(Contact {
        clearance,
        normal,
        witness: w.centre,
        influence: influence.on(part)?,
        sphere,
    })
}

/// One repeller met by one part ([`VectorField::acting_on`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact<'a> {
    /// Clearance from the repeller's surface to the part's (m; negative when they overlap).
    pub clearance: f64,
    /// Unit direction away from the repeller at the witness (world).
    pub normal: Vector3<f64>,
    /// The witness: the point of the part's core nearest the repeller (world).
    pub witness: Vector3<f64>,
    /// The repeller's influence on this kind of part.
    pub influence: &'a Influence,
    /// A sphere (the hand goes around it) rather than a plane.
    pub sphere: bool,
}

/// 1 inside the safety distance (the push-out applies), else 0.
fn push_only(clearance: f64, inf: &Influence) -> f64 {
    if clearance < inf.safety { 1.0 } else { 0.0 }
}

/// Remove `strength` of the component of `v` along `-n` (toward the repeller); with `turn`,
/// give it back along the tangent so the speed is kept and the body goes around.
fn deflect(v: &Vector3<f64>, n: &Vector3<f64>, strength: f64, turn: bool) -> Vector3<f64> {
    let vn = v.dot(n);
    if vn >= 0.0 || strength <= 0.0 {
        return *v;
    }
    let removed = -vn * strength;
    let mut out = v + n * removed;
    if turn {
        let tangential = v - n * vn;
        let t = if tangential.norm() > 1e-6 * v.norm().max(1e-9) {
            tangential.normalize()
        } else {
            // Heading straight at the centre: go over it (up), or sideways if the normal is
            // vertical.
            let up = Vector3::z() - n * n.z;
            if up.norm() > 1e-3 {
                up.normalize()
            } else {
                n.cross(&Vector3::x()).normalize()
            }
        };
        out += t * removed;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};
    use rosie_drivers::body::Capsule;

    fn pose(x: f64, y: f64, z: f64) -> Isometry3<f64> {
        Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::identity())
    }

    #[test]
    fn attractor_speed_is_limited_and_vanishes_at_the_goal() {
        let a = Attractor::new(pose(1.0, 0.0, 0.0));
        let far = a.twist(&pose(0.0, 0.0, 0.0));
        assert!((far.fixed_rows::<3>(0).norm() - a.max_speed).abs() < 1e-9);
        let near = a.twist(&pose(0.999, 0.0, 0.0));
        assert!(near.norm() < 0.01);
        assert!(a.twist(&pose(1.0, 0.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn arrival_profile_is_monotonic_and_continuous() {
        let mut last = 0.0;
        for i in 0..1000 {
            let d = i as f64 * 1e-3;
            let s = arrival_speed(d, 3.0, 0.25, 0.4);
            assert!(s >= last && s - last < 0.01);
            last = s;
        }
    }

    /// A fresh "nearest so far" for `repulsion`.
    fn nearest() -> f64 {
        f64::INFINITY
    }

    /// A ball of radius `r` at `c`: a capsule whose ends coincide.
    fn ball(c: Vector3<f64>, r: f64) -> PartShape {
        PartShape::Capsule(Capsule {
            a: c,
            b: c,
            radius: r,
        })
    }

    const FINGER: BodyPart = BodyPart::Finger {
        finger: rosie_drivers::Finger::Fore,
        segment: 2,
    };

    #[test]
    fn sphere_turns_the_velocity_around_instead_of_stopping() {
        let f = VectorField {
            attractor: None,
            planes: vec![],
            spheres: vec![SphereRepeller::new(Vector3::new(0.2, 0.0, 0.0), 0.05)],
        };
        let still = Vector3::zeros();
        // Heading straight at it, at the safety distance.
        let p = Vector3::new(0.2 - 0.05 - 0.02 - 0.03, 0.0, 0.0);
        let v = f.modulate(
            BodyPart::Palm,
            &ball(p, 0.03),
            None,
            &p,
            &Vector3::new(0.2, 0.0, 0.0),
            &still,
        );
        assert!(v.x <= 1e-9, "no speed toward the sphere: {v}");
        assert!(v.norm() > 0.15, "speed kept: {v}");
        // Far away: untouched.
        let far = Vector3::new(-1.0, 0.0, 0.0);
        let v = f.modulate(
            BodyPart::Palm,
            &ball(far, 0.03),
            None,
            &far,
            &Vector3::new(0.2, 0.0, 0.0),
            &still,
        );
        assert_eq!(v, Vector3::new(0.2, 0.0, 0.0));
    }

    #[test]
    fn plane_removes_the_downward_part_only() {
        let f = VectorField {
            attractor: None,
            planes: vec![PlaneRepeller::table(0.75)],
            spheres: vec![],
        };
        // A fingertip's surface 8 mm above the table: inside the table's range for the hand,
        // outside its safety distance.
        let tip = Vector3::new(0.5, 0.0, 0.75 + 0.009 + 0.008);
        let v = f.modulate(
            FINGER,
            &ball(tip, 0.009),
            None,
            &tip,
            &Vector3::new(0.1, 0.0, -0.1),
            &Vector3::zeros(),
        );
        assert!(v.z > -0.1 && v.z < 0.0 && (v.x - 0.1).abs() < 1e-12, "{v}");
        // At the hand's safety distance it goes down no more.
        let tip = Vector3::new(0.5, 0.0, 0.75 + 0.009 + TABLE_ON_HAND.safety);
        let v = f.modulate(
            FINGER,
            &ball(tip, 0.009),
            None,
            &tip,
            &Vector3::new(0.1, 0.0, -0.1),
            &Vector3::zeros(),
        );
        assert!(v.z > -1e-9, "{v}");
    }

    #[test]
    fn a_turn_that_swings_a_fingertip_down_is_held_back_too() {
        let f = VectorField {
            attractor: None,
            planes: vec![PlaneRepeller::table(0.75)],
            spheres: vec![],
        };
        // The hand's origin 10 cm to the side of a fingertip at the safety distance, turning
        // about x so that the tip goes down at 0.1 m/s.
        let tip = Vector3::new(0.5, 0.1, 0.75 + 0.009 + TABLE_ON_HAND.safety);
        let origin = Vector3::new(0.5, 0.0, tip.z);
        let w = Vector3::new(-1.0, 0.0, 0.0);
        assert!(w.cross(&(tip - origin)).z < -0.09);
        let v = f.modulate(
            FINGER,
            &ball(tip, 0.009),
            None,
            &origin,
            &Vector3::zeros(),
            &w,
        );
        // The hand moves up so that the tip does not go down.
        assert!((v + w.cross(&(tip - origin))).z > -1e-9, "{v}");
    }

    #[test]
    fn the_table_keeps_the_arm_further_off_than_the_hand() {
        let f = VectorField {
            attractor: None,
            planes: vec![PlaneRepeller::table(0.75)],
            spheres: vec![],
        };
        // 3 cm above the table: the links feel it, the fingers do not.
        let p = Vector3::new(0.5, 0.0, 0.75 + 0.05 + 0.03);
        assert!(
            f.repulsion(BodyPart::Forearm, &ball(p, 0.05), &mut nearest())
                .is_some()
        );
        let p = Vector3::new(0.5, 0.0, 0.75 + 0.009 + 0.03);
        assert!(
            f.repulsion(FINGER, &ball(p, 0.009), &mut nearest())
                .is_none()
        );
    }

    #[test]
    fn a_target_spares_the_hand_but_not_the_arm() {
        let target = SphereRepeller::new(Vector3::zeros(), 0.05).sparing_hand();
        let f = VectorField {
            attractor: None,
            planes: vec![],
            spheres: vec![target],
        };
        let p = Vector3::new(0.0, 0.08, 0.0);
        assert!(
            f.repulsion(BodyPart::Wrist, &ball(p, 0.01), &mut nearest())
                .is_some()
        );
        assert_eq!(f.acting_on(BodyPart::Palm, &ball(p, 0.01)).count(), 0);
        assert_eq!(f.acting_on(FINGER, &ball(p, 0.01)).count(), 0);
    }

    #[test]
    fn link_repulsion_points_away() {
        let f = VectorField {
            attractor: None,
            planes: vec![],
            spheres: vec![SphereRepeller::new(Vector3::zeros(), 0.1)],
        };
        let (r, witness) = f
            .repulsion(
                BodyPart::Forearm,
                &ball(Vector3::new(0.0, 0.15, 0.0), 0.03),
                &mut nearest(),
            )
            .unwrap();
        assert!(r.normal.y > 0.99 && r.speed > 0.0);
        assert_eq!(witness, Vector3::new(0.0, 0.15, 0.0));
        assert!(
            f.repulsion(
                BodyPart::Forearm,
                &ball(Vector3::new(0.0, 1.0, 0.0), 0.03),
                &mut nearest()
            )
            .is_none()
        );
    }

    #[test]
    fn bad_goal_is_refused() {
        let mut f = VectorField::to(pose(f64::NAN, 0.0, 0.0));
        assert!(matches!(f.validate(), Err(MotionError::NotFinite { .. })));
        f.attractor = Some(Attractor::new(pose(0.5, 0.0, 0.5)));
        assert!(f.validate().is_ok());
        f.spheres = vec![SphereRepeller::new(Vector3::zeros(), -1.0)];
        assert!(f.validate().is_err());
    }

    #[test]
    fn a_long_gaussian_is_covered_by_a_row_of_spheres_that_contains_its_ellipsoid() {
        // A lying roll: 24 cm long (sd 6.9 cm along x), 11 cm across.
        let cov = Matrix3::from_diagonal(&Vector3::new(0.0048, 0.0008, 0.0008));
        let mean = Vector3::new(0.6, 0.0, 0.8);
        let cover = SphereRepeller::cover_gaussian(&mean, &cov, 2.0).unwrap();
        assert!(cover.len() > 2 && cover.len() <= MAX_COVER_SPHERES);
        // Every point of the 2-sigma ellipsoid is inside some sphere.
        let axes = [
            0.0048f64.sqrt() * 2.0,
            0.0008f64.sqrt() * 2.0,
            0.0008f64.sqrt() * 2.0,
        ];
        for i in 0..200 {
            let (t, p) = (i as f64 * 0.31, i as f64 * 0.17);
            let unit = Vector3::new(t.cos() * p.sin(), t.sin() * p.sin(), p.cos());
            let q = mean + Vector3::new(unit.x * axes[0], unit.y * axes[1], unit.z * axes[2]);
            assert!(
                cover
                    .iter()
                    .any(|s| (q - s.centre).norm() <= s.radius + 1e-9),
                "{q} outside"
            );
        }
        // Far tighter than the one sphere: it stays within 3 cm of the roll's side.
        assert!(cover.iter().all(|s| s.radius < 0.08));
        // A round object gets one sphere.
        let round = Matrix3::from_diagonal(&Vector3::new(0.001, 0.001, 0.001));
        assert_eq!(
            SphereRepeller::cover_gaussian(&mean, &round, 2.0)
                .unwrap()
                .len(),
            1
        );
    }

    #[test]
    fn a_goal_inside_the_range_narrows_it_and_one_inside_the_safety_distance_does_not() {
        let i = Influence {
            range: 0.12,
            safety: 0.02,
            push_speed: 0.15,
        };
        // A goal 6 cm off: the part is held back only from 6 cm in, not from 12.
        let narrowed = i.up_to(0.06);
        assert_eq!(narrowed.range, 0.06);
        assert_eq!(narrowed.safety, 0.02);
        assert_eq!(narrowed.strength(0.07), 0.0);
        assert!(i.strength(0.07) > 0.0);
        // Beyond the range, or inside the safety distance, or not a number: as it was.
        assert_eq!(i.up_to(0.5), i);
        assert_eq!(i.up_to(0.01), i);
        assert_eq!(i.up_to(f64::NAN), i);
    }

    #[test]
    fn braking_reaches_out_by_the_stopping_distance_and_bounds_the_speed_in() {
        let i = Influence {
            range: 0.015,
            safety: 0.005,
            push_speed: 0.05,
        };
        // At 0.2 m/s, 50 ms delay, 1.5 m/s²: 1 cm in the delay, 1.33 cm to stop.
        let b = i.braking(0.2, 1.5, 0.05);
        assert!((b.range - (0.015 + 0.01 + 0.04 / 3.0)).abs() < 1e-12);
        assert!((b.safety - 0.015).abs() < 1e-12);
        // Moving away, or without a deceleration: unchanged.
        assert_eq!(i.braking(-0.2, 1.5, 0.05), i);
        assert_eq!(i.braking(0.2, 0.0, 0.05), i);
        let br = Braking {
            deceleration: 1.5,
            delay: 0.05,
            ..Braking::default()
        };
        // The speed allowed at a gap is the one that stops in it: v t + v²/2a = gap.
        for gap in [0.001, 0.01, 0.05] {
            let v = br.allowed(gap);
            assert!((v * 0.05 + v * v / 3.0 - gap).abs() < 1e-12, "{gap}");
            assert!((br.stretch(v) - gap).abs() < 1e-12);
        }
        assert_eq!(br.allowed(0.0), 0.0);
        assert_eq!(br.allowed(-1.0), 0.0);
        assert_eq!(Braking::default().allowed(0.01), f64::INFINITY);
        assert_eq!(Braking::default().stretch(0.2), 0.0);
    }

    #[test]
    fn gaussian_sphere_is_sized_by_the_largest_axis() {
        let cov = Matrix3::from_diagonal(&Vector3::new(0.0004, 0.0001, 0.0009));
        let s = SphereRepeller::from_gaussian(&Vector3::zeros(), &cov, 2.0).unwrap();
        assert!((s.radius - 0.06).abs() < 1e-9);
    }
}
