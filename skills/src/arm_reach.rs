//! The grasp planner's reachability filter, answered by the arm's own controller run ahead of
//! time ([`MotionPreview`]): a grasp is reachable when the controller, from the arm's joints,
//! gets the hand to the grasp's approach pose avoiding the table, the obstacles and the target,
//! and from there along the approach axis to the grasp pose, the target then sparing the palm
//! and fingers (they must close around it) while still repelling the arm.
//!
//! The planner works in the robot base, where the perceived Gaussians are; the motion code works
//! in the world: this adapter is the one place that joins the two. It is where the paper's
//! "checks if the new desired position is reachable by the hand using a position-inverse-
//! kinematics algorithm" became a question to the controller itself: the IK answer was followed
//! by an arrival only a third to a half of the time (issue 13).

use nalgebra::{Isometry3, Translation3};
use rosie_drivers::frames::RobotModel;
use rosie_drivers::ik::TaskWeights;
use rosie_drivers::{HandJoints, JointVector};
use serde::{Deserialize, Serialize};

use crate::grasp::Reachability;
use crate::motion::{
    Attractor, Influence, MotionConfig, MotionError, MotionPreview, MotionTarget, PlaneRepeller,
    Preview, SphereRepeller, VectorField,
};
use crate::perception::ObjectGaussian;

/// How far back from the grasp pose, along the hand's approach axis, the approach pose is (m):
/// 10 cm, about the open fingers' length past the palm (the hand model's `finger_length`), so
/// the fingers start clear of the object and close in along a straight line.
pub const APPROACH_DISTANCE: f64 = 0.10;

/// Standard deviations of a perceived object's Gaussian that its repeller spheres cover
/// ([`SphereRepeller::cover_gaussian`]): 2, which covers the seen points of a box-like cluster
/// (a uniform box's half-length is 1.73 standard deviations).
pub const OBSTACLE_SIGMAS: f64 = 2.0;

/// The table's repeller for a top at `table_z` in the robot base (horizontal there), in the world.
pub(crate) fn table_repeller(robot_base_in_world: &Isometry3<f64>, table_z: f64) -> PlaneRepeller {
    let table_point = robot_base_in_world * nalgebra::Point3::new(0.0, 0.0, table_z);
    let mut table = PlaneRepeller::table(table_point.z);
    table.point = table_point.coords;
    table.normal = robot_base_in_world.rotation * nalgebra::Vector3::z_axis();
    table
}

/// How a perceived object repels the palm and the fingers: felt from 4 cm, kept 5 mm clear, as
/// the table keeps the hand ([`TABLE_ON_HAND`](crate::motion::TABLE_ON_HAND)'s 5 mm).
///
/// Why not the arm's 2 cm: in clutter of 1-4 cm gaps the fingers must pass within a centimetre
/// or two of a neighbour to close around the target, and a 2 cm safety distance on top of a
/// Gaussian's 2-sigma cover leaves no room for them there: a finger that must pass 1.5 cm from a
/// neighbour's cover is held off by the whole safety distance. What perception got wrong by more
/// than 5 mm, the fingers' torque watch feels. (`rosie experiment clutter` measures the result.)
pub const OBSTACLE_ON_HAND: Influence = Influence {
    range: 0.04,
    safety: 0.005,
    push_speed: 0.15,
};

/// The spheres that stand for a perceived object (robot base) in the world, covering
/// [`OBSTACLE_SIGMAS`] of its Gaussian, acting on the arm as any obstacle does and on the hand
/// as [`OBSTACLE_ON_HAND`] says. A [`MotionError`] for a Gaussian that is not finite or not
/// positive.
pub(crate) fn obstacle_spheres(
    robot_base_in_world: &Isometry3<f64>,
    g: &ObjectGaussian,
) -> Result<Vec<SphereRepeller>, MotionError> {
    let mean = robot_base_in_world * nalgebra::Point3::from(g.mean);
    let r = robot_base_in_world.rotation.to_rotation_matrix();
    let cov = r.matrix() * g.covariance * r.matrix().transpose();
    let mut spheres = SphereRepeller::cover_gaussian(&mean.coords, &cov, OBSTACLE_SIGMAS)?;
    for s in &mut spheres {
        s.influence.palm = Some(OBSTACLE_ON_HAND);
        s.influence.fingers = Some(OBSTACLE_ON_HAND);
    }
    Ok(spheres)
}

/// The approach pose for a grasp whose palm is at `palm` (any frame): `distance` back along the
/// palm's z (the approach direction points along +z, toward the object).
pub fn approach_pose(palm: &Isometry3<f64>, distance: f64) -> Isometry3<f64> {
    let back = palm.rotation * nalgebra::Vector3::z() * -distance;
    Translation3::from(back) * palm
}

/// The two legs of a grasp's approach, as previewed: hand them to the controller in turn
/// ([`MotionHandle::follow`](crate::motion::MotionHandle::follow)).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ApproachPlan {
    /// To the approach pose: the target repels every part.
    pub to_approach: MotionTarget,
    /// The joints the preview arrived there with.
    pub q_approach: JointVector,
    /// From there to the grasp pose: the target spares the palm and fingers.
    pub to_grasp: MotionTarget,
    /// The joints the preview arrived at the grasp with.
    pub q_grasp: JointVector,
    /// Arm time of the two legs in the preview (s).
    pub seconds: f64,
}

/// Reachability of a grasp for the robot's arm, by previewing its approach.
#[derive(Debug, Clone)]
pub struct ArmReachability {
    preview: MotionPreview,
    robot_base_in_world: Isometry3<f64>,
    start: JointVector,
    hand: HandJoints,
    table: Option<PlaneRepeller>,
    obstacles: Vec<SphereRepeller>,
    target: Vec<SphereRepeller>,
    approach_distance: f64,
    task: TaskWeights,
    /// The last approach [`Reachability::reach`] accepted, with the palm pose it was for: the
    /// planner checks candidates through `reach`, and the skill then wants that very approach,
    /// not a second preview of both legs.
    accepted: std::cell::RefCell<Option<(Isometry3<f64>, ApproachPlan)>>,
}

impl ArmReachability {
    /// For the robot as modelled (its nominal calibration), the arm's controller configured as
    /// [`MotionConfig::for_robot`]; the arm assumed at its ready posture with the hand in the
    /// open pinch until [`with_seed`](Self::with_seed) and [`with_hand`](Self::with_hand) say
    /// where they are, and no table, obstacle or target until [`with_scene`](Self::with_scene).
    pub fn new(model: &RobotModel) -> Result<Self, MotionError> {
        let config = MotionConfig::for_robot(model);
        let start = config.ready.q;
        Ok(ArmReachability {
            preview: MotionPreview::new(model.arm.clone(), config)?,
            robot_base_in_world: model.robot_base_in_world,
            start,
            hand: HandJoints::pinch_open(),
            table: None,
            obstacles: Vec::new(),
            target: Vec::new(),
            approach_distance: APPROACH_DISTANCE,
            task: TaskWeights::default(),
            accepted: std::cell::RefCell::new(None),
        })
    }

    /// The arm's current joints: the previews start from them.
    pub fn with_seed(mut self, q: JointVector) -> Self {
        self.start = q;
        self
    }

    /// The hand's pre-shape during the approach (the finger capsules the repellers act on).
    pub fn with_hand(mut self, hand: HandJoints) -> Self {
        self.hand = hand;
        self
    }

    /// The table at `table_z` (robot base; its top, horizontal in the robot base), the obstacles
    /// and the target as perceived (robot base). A [`MotionError`] for a Gaussian that is not
    /// finite or not positive.
    pub fn with_scene(
        mut self,
        table_z: f64,
        target: &ObjectGaussian,
        obstacles: &[ObjectGaussian],
    ) -> Result<Self, MotionError> {
        self.table = Some(table_repeller(&self.robot_base_in_world, table_z));
        self.target = obstacle_spheres(&self.robot_base_in_world, target)?;
        self.obstacles = Vec::new();
        for o in obstacles {
            self.obstacles
                .extend(obstacle_spheres(&self.robot_base_in_world, o)?);
        }
        Ok(self)
    }

    /// The two fields of a grasp's approach, `palm` the grasp pose in the world.
    fn fields(&self, palm: &Isometry3<f64>) -> (VectorField, VectorField) {
        let planes: Vec<PlaneRepeller> = self.table.iter().copied().collect();
        let mut full = self.obstacles.clone();
        full.extend(self.target.iter().copied());
        let mut spared = self.obstacles.clone();
        spared.extend(self.target.iter().map(|s| s.sparing_hand()));
        (
            VectorField {
                attractor: Some(Attractor::new(approach_pose(palm, self.approach_distance))),
                planes: planes.clone(),
                spheres: full,
            },
            VectorField {
                attractor: Some(Attractor::new(*palm)),
                planes,
                spheres: spared,
            },
        )
    }

    /// The previews of a grasp's two legs, for a log or a person asking why a grasp was
    /// refused: the first leg's, and the second's when the first arrives. A [`MotionError`] for
    /// a pose that is not finite.
    pub fn previews(
        &self,
        palm_in_robot_base: &Isometry3<f64>,
    ) -> Result<(Preview, Option<Preview>), MotionError> {
        let palm = self.robot_base_in_world * palm_in_robot_base;
        let (to_approach, to_grasp) = self.fields(&palm);
        let first = self
            .preview
            .preview(&self.start, &self.hand, &to_approach, &self.task)?;
        let second = match &first {
            Preview::Arrives { q, .. } => {
                Some(self.preview.preview(q, &self.hand, &to_grasp, &self.task)?)
            }
            Preview::Unreachable { .. } => None,
        };
        Ok((first, second))
    }

    /// The approach to the grasp with its palm at `palm_in_robot_base`, if the controller gets
    /// there: both legs previewed, the second from where the first arrived. The one a `reach`
    /// check just accepted for the same pose is returned without previewing it again.
    pub fn approach(&self, palm_in_robot_base: &Isometry3<f64>) -> Option<ApproachPlan> {
        if let Some((palm, plan)) = self.accepted.borrow().as_ref()
            && palm == palm_in_robot_base
        {
            return Some(plan.clone());
        }
        self.preview_approach(palm_in_robot_base)
    }

    /// Both legs of the approach previewed afresh.
    fn preview_approach(&self, palm_in_robot_base: &Isometry3<f64>) -> Option<ApproachPlan> {
        let (first, second) = self.previews(palm_in_robot_base).ok()?;
        let Preview::Arrives {
            target: a,
            q: q_approach,
            time: t1,
            ..
        } = first
        else {
            return None;
        };
        let Some(Preview::Arrives {
            target: g,
            q: q_grasp,
            time: t2,
            ..
        }) = second
        else {
            return None;
        };
        Some(ApproachPlan {
            to_approach: *a,
            q_approach,
            to_grasp: *g,
            q_grasp,
            seconds: (t1 + t2).as_secs_f64(),
        })
    }
}

impl Reachability for ArmReachability {
    fn reach(&self, palm: &Isometry3<f64>) -> Option<JointVector> {
        let plan = self.preview_approach(palm)?;
        let q = plan.q_grasp;
        *self.accepted.borrow_mut() = Some((*palm, plan));
        Some(q)
    }
}
