//! The simulated world: table, objects, robot (arm, hand, pan-tilt, camera) and the 2 ms step
//! that advances them together.

use std::time::Duration;

use nalgebra::{Isometry3, Translation3, Vector3};
use parry3d::shape::SharedShape;
use rosie_drivers::frames::{FrameTree, RobotModel};
use rosie_drivers::{HandJoints, JointVector};

use crate::arm::ArmSim;
use crate::camera::CameraModel;
use crate::contact::{Contact, Touched};
use crate::hand::HandSim;
use crate::hold::HoldWatch;
use crate::material::Material;
use crate::pan_tilt::PanTiltSim;
use crate::physics::{Dynamics, ObjectSpec, RobotPose};
use crate::rng::SimRng;
use crate::robot_geometry::{PieceKind, RobotGeometry};
use crate::scene::{Scene, Table};
use crate::shape::{Part, bounding_sphere, parts_aabb};

/// The simulation step: the arm's FRI cycle.
pub const STEP: Duration = Duration::from_millis(2);
/// Gravitational acceleration (m/s²), along the world's -z.
pub const GRAVITY: f64 = 9.81;

/// An object in the world. Its pose comes from the rigid-body solver each step; whether it is
/// held is watched, not decided (see [`Body::is_held`]).
#[derive(Debug, Clone)]
pub struct Body {
    /// Unique name, from the scene.
    pub name: String,
    /// Collision parts in the body (object) frame.
    pub parts: Vec<Part>,
    /// Mass (kg).
    pub mass: f64,
    /// Its surface: friction against the finger pads, the table and other objects.
    pub material: Material,
    /// Near-infrared reflectivity for the camera (0-1).
    pub reflectivity: f64,
    /// Colour for pictures (RGB).
    pub colour: [u8; 3],
    /// The body frame's true pose in the world.
    pub pose: Isometry3<f64>,
    /// Linear velocity of its centre of mass (m/s).
    pub velocity: Vector3<f64>,
    /// Its centre of mass in the world (m): its parts' volume centroid, the object taken as
    /// uniformly dense.
    pub centre_of_mass: Vector3<f64>,
    /// Bounding sphere centre in the body frame (m).
    pub bound_centre: Vector3<f64>,
    /// Bounding sphere radius (m).
    pub bound_radius: f64,
    /// It moves with the hand, lifted clear of the table ([`crate::hold`]'s test), this step.
    pub held: bool,
    /// Times this body was knocked over: its upright axis tipped past 60 degrees while it was
    /// not in the hand.
    pub toppled: u32,
    /// The body-frame axis that pointed up at the start (for `toppled`).
    up_in_body: Vector3<f64>,
    /// Tipped past 60 degrees and not yet back under 30.
    tipped: bool,
    watch: HoldWatch,
}

impl Body {
    /// The bounding sphere's centre in the world (m).
    pub fn bound_centre_world(&self) -> Vector3<f64> {
        (self.pose * nalgebra::Point3::from(self.bound_centre)).coords
    }

    /// True while the body moves with the hand, lifted clear of the table.
    pub fn is_held(&self) -> bool {
        self.held
    }

    /// How far (rad) the body's upright axis is tipped from the vertical.
    pub fn tilt(&self) -> f64 {
        (self.pose.rotation * self.up_in_body).angle(&Vector3::z())
    }
}

/// The table as a collision box.
#[derive(Clone)]
pub struct TableGeometry {
    /// The slab as a parry cuboid of `half_extents`.
    pub shape: SharedShape,
    /// The slab's pose in the world: at `centre`, axis-aligned.
    pub pose: Isometry3<f32>,
    /// Centre of the slab (m, world frame): half a thickness below the top.
    pub centre: Vector3<f64>,
    /// Half the slab's size along x, y and z (m).
    pub half_extents: Vector3<f64>,
}

/// Noise of the arm's torque sensors.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmTorqueNoise {
    /// Noise of the arm's external torque estimate, 1 sigma (Nm).
    pub external_torque_noise: f64,
    /// Noise of the arm's measured torques, 1 sigma (Nm).
    pub measured_torque_noise: f64,
}

impl Default for ArmTorqueNoise {
    fn default() -> Self {
        Self {
            external_torque_noise: 0.3,
            measured_torque_noise: 0.1,
        }
    }
}

/// Device faults to inject, so a skill's error paths can be exercised: each makes the device's
/// methods return the error a real device would give.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Faults {
    /// The camera stops answering: `capture` times out.
    pub camera_silent: bool,
    /// The hand's link is down: every hand method fails.
    pub hand_offline: bool,
    /// The pan-tilt's bus is down.
    pub pan_tilt_offline: bool,
}

/// The whole simulated world.
///
/// One step: the arm's joint-space model moves under the external torques of the last step's
/// contacts, the head turns, the fingers' references advance; the robot's kinematic pieces go
/// where the arm now is and the rigid-body solver ([`crate::physics`]) moves the fingers and the
/// objects; then the joints, the torques and the contacts are read back. The order is fixed,
/// rapier runs with `enhanced-determinism`, and every random draw comes from a seeded stream,
/// so one seed gives one run, step for step.
pub struct World {
    /// Virtual time since the start (a whole number of [`STEP`]s).
    pub time: Duration,
    /// Steps taken since the start.
    pub steps: u64,
    /// The table as the scene describes it.
    pub table: Table,
    /// The table as a collision box.
    pub table_geometry: TableGeometry,
    /// The objects, in the scene's order; contacts and target ids refer to them by index.
    pub bodies: Vec<Body>,
    /// What the robot believes about itself (nominal calibration).
    pub believed: RobotModel,
    /// The robot as it really is (with the calibration error).
    pub truth: RobotModel,
    /// The arm's joints, controller and torque sensors.
    pub arm: ArmSim,
    /// The hand's controller and torque sensors.
    pub hand: HandSim,
    /// The head's pan and tilt.
    pub pan_tilt: PanTiltSim,
    /// This unit's camera model: the scene's, with the unit's own range offset drawn from the
    /// seed and folded into `range_bias`.
    pub camera: CameraModel,
    /// The arm's torque sensor noise.
    pub arm_torque_noise: ArmTorqueNoise,
    /// The robot's contacts found in the last step.
    pub contacts: Vec<Contact>,
    /// The robot's collision geometry posed on the true model at the current joints.
    pub geometry: RobotGeometry,
    /// A person pushing the hand: this force (world, N) acts at the palm while it is set.
    pub push: Option<Vector3<f64>>,
    /// Device faults being injected.
    pub faults: Faults,
    /// The head's ranges (the scene's `robot.pan_range`, `robot.tilt_range`).
    pub pan_tilt_limits: rosie_drivers::PanTiltLimits,
    /// One seeded stream per sensor, so that how often one sensor is read or drawn from never
    /// shifts another's noise: camera frames, the hand's torque sensors, the arm's torques.
    pub(crate) camera_rng: SimRng,
    pub(crate) hand_rng: SimRng,
    pub(crate) arm_rng: SimRng,
    /// Camera frames rendered so far.
    pub frames_taken: u64,
    dynamics: Dynamics,
    /// Scratch: which objects rest on the table or the floor this step.
    supported: Vec<bool>,
    /// Scratch: which objects touch the table, the floor or another object this step.
    touching: Vec<bool>,
    /// Which objects touch another object this step.
    touching_object: Vec<bool>,
}

/// How far (m) above the table (or the floor) a body's lowest point must be to count as lifted
/// clear of it: 1 cm. Just off the table, a pinched object is still taking its weight into the
/// fingers (they give a few millimetres as they take it), which is the lift, not the hold.
pub const LIFTED_CLEAR: f64 = 0.01;

/// Make the robot's contacts on body `i` add up to `acting`, the force (N) that body's momentum
/// says they exerted, by sharing the difference out in proportion to their normal forces.
///
/// The normal impulses rapier reports are its solver's own; the friction impulses come in a
/// tangent basis that [`crate::physics`] rebuilds from the bodies' velocities, and on a round
/// object pressed at many points at once that rebuild can be off by a good part of the weight
/// friction carries (well over the 10 % the arm's weighing needs, on the paper-towel roll). When the
/// robot is all that touches the body, its momentum settles the sum exactly, so the arm's
/// external torque weighs what the hand holds.
fn weigh_robot_contacts(contacts: &mut [Contact], i: usize, acting: Vector3<f64>) {
    let (mut sum, mut pressing) = (Vector3::zeros(), 0.0);
    for c in contacts.iter().filter(|c| c.touched == Touched::Body(i)) {
        sum += c.force;
        pressing += c.normal_force().max(0.0);
    }
    if pressing <= 0.0 {
        return;
    }
    let missing = acting - sum;
    for c in contacts
        .iter_mut()
        .filter(|c| c.touched == Touched::Body(i))
    {
        c.force += missing * (c.normal_force().max(0.0) / pressing);
    }
}

impl World {
    /// The world of `scene`, with every noise stream seeded from `seed`.
    pub fn new(scene: &Scene, seed: u64) -> Self {
        let t = &scene.table;
        let half = Vector3::new(t.size[0] / 2.0, t.size[1] / 2.0, t.thickness / 2.0);
        let centre = Vector3::new(t.center[0], t.center[1], t.height - t.thickness / 2.0);
        let table_geometry = TableGeometry {
            shape: SharedShape::cuboid(half.x as f32, half.y as f32, half.z as f32),
            pose: Isometry3::from_parts(
                Translation3::from(centre.cast::<f32>()),
                Default::default(),
            ),
            centre,
            half_extents: half,
        };
        let bodies: Vec<Body> = scene
            .bodies
            .iter()
            .map(|b| {
                let (bc, br) = bounding_sphere(&b.parts);
                Body {
                    name: b.name.clone(),
                    parts: b.parts.clone(),
                    mass: b.mass,
                    material: b.material.clone(),
                    reflectivity: b.reflectivity,
                    colour: b.colour,
                    pose: b.pose,
                    velocity: Vector3::zeros(),
                    centre_of_mass: b.pose.translation.vector,
                    bound_centre: bc,
                    bound_radius: br,
                    held: false,
                    toppled: 0,
                    up_in_body: b.pose.rotation.inverse() * Vector3::z(),
                    tipped: false,
                    watch: HoldWatch::default(),
                }
            })
            .collect();
        let mut believed = RobotModel::default();
        believed.hand.segment = scene.robot.finger_segments;
        let mut truth = believed.clone();
        truth.calibration = believed
            .calibration
            .perturbed(&scene.robot.calibration_error.as_calibration());
        let q0 = JointVector::from_column_slice(&scene.robot.arm_q);
        let hand = HandSim {
            torque_bias: scene.robot.finger_torque_bias.clone(),
            ..HandSim::new(HandJoints::pinch_open())
        };
        let geometry = RobotGeometry::new(&truth, &q0, &hand.joints);
        let specs: Vec<ObjectSpec<'_>> = bodies
            .iter()
            .map(|b| ObjectSpec {
                parts: &b.parts,
                mass: b.mass,
                material: &b.material,
                pose: b.pose,
            })
            .collect();
        let dynamics = Dynamics::new(
            &centre,
            &half,
            &specs,
            &truth,
            &geometry,
            &hand.joints,
            &hand.limits,
            STEP.as_secs_f64(),
        );
        let mut arm = ArmSim::new(truth.arm.clone(), q0);
        arm.missed_cycle_limit = scene.robot.missed_cycle_limit;
        let n = bodies.len();
        let mut world = Self {
            time: Duration::ZERO,
            steps: 0,
            table: scene.table.clone(),
            table_geometry,
            bodies,
            arm,
            hand,
            pan_tilt: PanTiltSim::new(scene.robot.pan, scene.robot.tilt),
            camera: scene.camera.unit(&mut SimRng::new(seed, 4)),
            arm_torque_noise: ArmTorqueNoise::default(),
            contacts: Vec::new(),
            geometry,
            push: None,
            faults: Faults::default(),
            pan_tilt_limits: scene.robot.pan_tilt_limits(),
            believed,
            truth,
            camera_rng: SimRng::new(seed, 1),
            hand_rng: SimRng::new(seed, 2),
            arm_rng: SimRng::new(seed, 3),
            frames_taken: 0,
            dynamics,
            supported: vec![false; n],
            touching: vec![false; n],
            touching_object: vec![false; n],
        };
        for (i, b) in world.bodies.iter_mut().enumerate() {
            b.centre_of_mass = world
                .dynamics
                .object_centre_of_mass(i)
                .unwrap_or(b.centre_of_mass);
        }
        world.hold_up_arm();
        world.sense_arm();
        world
    }

    /// The gravity compensation's torques at the current pose (needs `geometry` posed).
    fn hold_up_arm(&mut self) {
        self.arm.torque_gravity = self.arm.masses.holding_torque(
            &self.geometry.chain,
            &self.geometry.arm_base_in_world,
            &self.geometry.palm_in_world,
            GRAVITY,
        );
    }

    /// Draw this cycle's arm sensor noise (once per step, so reading the arm is pure).
    fn sense_arm(&mut self) {
        let (nm, ne) = (
            self.arm_torque_noise.measured_torque_noise,
            self.arm_torque_noise.external_torque_noise,
        );
        let rng = &mut self.arm_rng;
        self.arm.noise_measured = JointVector::from_fn(|_, _| nm * rng.gaussian());
        self.arm.noise_external = JointVector::from_fn(|_, _| ne * rng.gaussian());
    }

    /// The frame tree the robot believes in, at the measured joint states.
    pub fn believed_frames(&self) -> FrameTree {
        self.believed.frame_tree(
            &self.arm.q,
            &self.hand.joints,
            self.pan_tilt.pan,
            self.pan_tilt.tilt,
        )
    }

    /// The true camera pose in the world.
    pub fn true_camera_in_world(&self) -> Isometry3<f64> {
        self.truth
            .camera_in_world(self.pan_tilt.pan, self.pan_tilt.tilt)
    }

    /// The body called `name`.
    pub fn body(&self, name: &str) -> Option<&Body> {
        self.bodies.iter().find(|b| b.name == name)
    }

    /// Put the body called `name` at `pose`, at rest (a person placing it). False if there is
    /// no such body.
    pub fn place(&mut self, name: &str, pose: Isometry3<f64>) -> bool {
        let Some(i) = self.bodies.iter().position(|b| b.name == name) else {
            return false;
        };
        self.dynamics.place_object(i, &pose);
        self.bodies[i].pose = pose;
        self.bodies[i].velocity = Vector3::zeros();
        if let Some(com) = self.dynamics.object_centre_of_mass(i) {
            self.bodies[i].centre_of_mass = com;
        }
        true
    }

    /// The joint torques the last step's contacts and the person's push put on the arm.
    fn external_torque(&self) -> JointVector {
        let base_inv = self.geometry.arm_base_in_world.inverse();
        let mut tau = JointVector::zeros();
        for c in &self.contacts {
            let moving = self.geometry.pieces[c.piece].kind.moving_joints();
            tau += self.joint_torque(&base_inv, &c.point, &-c.force, moving);
        }
        if let Some(f) = self.push {
            tau += self.joint_torque(
                &base_inv,
                &self.geometry.palm_in_world.translation.vector,
                &f,
                7,
            );
        }
        tau
    }

    /// Advance the world by one 2 ms step.
    pub fn step(&mut self) {
        let dt = STEP.as_secs_f64();
        let tau = self.external_torque();
        self.arm.step(dt, &tau);
        self.pan_tilt.step(dt);
        self.hand.advance_reference(dt, &self.truth.hand);

        let mut next = RobotGeometry::new(&self.truth, &self.arm.q, &self.hand.joints);
        let thumb_base = self.hand.reference.thumb_base;
        self.dynamics.step(
            &RobotPose {
                geometry: &next,
                thumb_base,
            },
            &self.truth.hand,
            &self.hand.reference,
            &self.hand.joints,
            &self.hand.fingertip_limits,
        );

        let joints = self.dynamics.hand_joints(thumb_base);
        let torques = self.dynamics.actuator_torques();
        self.hand.sense(
            self.time + STEP,
            joints,
            torques,
            &self.truth.hand,
            &mut self.hand_rng,
        );
        next.pose_fingers(&self.truth, &self.hand.joints);
        self.geometry = next;
        self.dynamics.robot_contacts(&mut self.contacts);
        self.update_bodies();
        self.hold_up_arm();
        self.sense_arm();

        self.steps += 1;
        self.time = self.time.saturating_add(STEP);
    }

    /// Read the objects back from the solver and watch which are held and which fell over.
    fn update_bodies(&mut self) {
        self.dynamics.object_contacts(
            &mut self.supported,
            &mut self.touching,
            &mut self.touching_object,
        );
        let palm_inv = self.geometry.palm_in_world.inverse();
        let dt = STEP.as_secs_f64();
        for (i, body) in self.bodies.iter_mut().enumerate() {
            if let Some(pose) = self.dynamics.object_pose(i) {
                body.pose = pose;
            }
            let before = body.velocity;
            body.velocity = self.dynamics.object_velocity(i).unwrap_or_default();
            if !self.touching[i] {
                // Only the robot touches it: what the robot's contacts did to it is exactly its
                // change of momentum against gravity.
                let acting = body.mass * ((body.velocity - before) / dt + GRAVITY * Vector3::z());
                weigh_robot_contacts(&mut self.contacts, i, acting);
            }
            if let Some(com) = self.dynamics.object_centre_of_mass(i) {
                body.centre_of_mass = com;
            }
            let fingered = self.contacts.iter().any(|c| {
                c.touched == Touched::Body(i)
                    && matches!(self.geometry.pieces[c.piece].kind, PieceKind::Finger { .. })
            });
            let in_palm = palm_inv * nalgebra::Point3::from(body.pose.translation.vector);
            let (lo, hi) = parts_aabb(&body.parts, &body.pose);
            let centre = (lo + hi) * 0.5;
            let support = if self.table.covers(centre.x, centre.y) {
                self.table.height
            } else {
                0.0
            };
            let clear = lo.z - support >= LIFTED_CLEAR;
            body.held = body
                .watch
                .update(in_palm.coords, fingered, self.supported[i] || !clear);
            let tilt = body.tilt();
            if !body.tipped && !body.held && tilt > 60f64.to_radians() {
                body.tipped = true;
                body.toppled += 1;
                tracing::debug!(body = %body.name, "knocked over");
            } else if body.tipped && tilt < 30f64.to_radians() {
                body.tipped = false;
            }
        }
    }

    fn joint_torque(
        &self,
        base_inv: &Isometry3<f64>,
        point: &Vector3<f64>,
        force: &Vector3<f64>,
        moving: usize,
    ) -> JointVector {
        let p = base_inv * nalgebra::Point3::from(*point);
        let f = base_inv.rotation * force;
        let j = rosie_drivers::Lwr4::jacobian_of_point(&self.geometry.chain, &p.coords, moving);
        j.fixed_rows::<3>(0).transpose() * f
    }

    /// Whether object `body` touched another object in the last step (a carried object knocking
    /// into one on the table, two objects standing against each other).
    pub fn touches_another_object(&self, body: usize) -> bool {
        self.touching_object.get(body).copied().unwrap_or(false)
    }

    /// Contacts touching `body` in the last step.
    pub fn contacts_on(&self, body: usize) -> impl Iterator<Item = &Contact> {
        self.contacts
            .iter()
            .filter(move |c| c.touched == Touched::Body(body))
    }
}
