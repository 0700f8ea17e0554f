//! Rigid-body dynamics on rapier: the table, the floor, the objects, the arm's links, the palm
//! and the jointed fingers in one rapier world, stepped once per robot cycle.
//!
//! # Why rapier3d (f32)
//!
//! `rapier3d` 0.31 is built on the same nalgebra 0.34 and parry3d 0.25 this crate already
//! collides and ray-casts with, so an object's parry shapes go into rapier as they are and the
//! build holds one geometry stack. `rapier3d-f64` would bring `parry3d-f64`, a second copy of
//! parry, and move every shape of the camera and the scene tools to it for precision the table
//! does not need: f32 resolves 0.1 µm a metre from the origin, and the solver's own tolerance
//! (below) is a millimetre. Poses cross into rapier with a `cast::<f32>()` and back with
//! `cast::<f64>()`; kinematics, the arm's dynamics and the sensors stay in f64.
//! `enhanced-determinism` (portable `libm` math, no SIMD) makes one seed one run, bit for bit,
//! in any process on any machine.
//!
//! # What is in the rapier world
//!
//! - Objects: dynamic bodies, one collider per part of their shape, each part's share of the
//!   object's mass by volume, so rapier's mass properties give the inertia of the shape scaled
//!   to the object's mass. They touch the table, the floor, each other and the robot.
//! - The table and the floor: fixed.
//! - The arm's upper arm, forearm and wrist and the palm: kinematic bodies moved to where the
//!   arm's joint-space model (`ArmSim`, compliant, with its own controller) puts them; the forces
//!   of their contacts go back into that model as external joint torques.
//! - The fingers: dynamic bodies on motor-driven joints (see [`fingers`]).
//!
//! # Step
//!
//! One rapier step of [`STEP`](crate::STEP) = 2 ms, the arm's FRI cycle, split into
//! [`SUBSTEPS`] solver substeps. Friction uses rapier's Coulomb model (one friction constraint
//! per contact point, so the force through every point can be read back) with each pair's
//! static and sliding coefficients set by [`friction::PairFriction`].

pub mod fingers;
pub mod friction;
pub mod robot_contacts;
pub mod tag;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;
use rosie_drivers::frames::RobotModel;
use rosie_drivers::{HandJoints, HandLimits};

use crate::contact::Contact;
use crate::material::Material;
use crate::physics::fingers::FingerBodies;
use crate::physics::friction::PairFriction;
use crate::physics::tag::{ColliderTag, RobotPart};
use crate::robot_geometry::RobotGeometry;
use crate::shape::Part;
use crate::world::GRAVITY;

/// Solver substeps per 2 ms step: 6 (1/3 ms each). Chosen by the Table-I pinch
/// (`sim/tests/table1_pinch.rs`; `rosie sim pinch` on each object), measured at 4, 6 and 8: with 4
/// the 10 N pinch held 12 of the 15 objects at their nominal properties and the light ones
/// (the coffee-filter pack, the 4 g paper cup) chattered out of the fingers; with 6 and 8 it held
/// 14 (all but the iced-tea carton, which its friction cannot carry), 6 with fewer
/// held-to-released changes on the cups than 8. Every substep solves the fingers' 16 joints, the
/// bulk of a step's cost (`rapier_checks finger-joints 4 N`: 52, 55 and 75 us a step at 4, 6 and
/// 8); the 10-object 60 s mission (`mission_timing 60`) took 2.0 s with 4 and about 3 s with 6
/// (BENCHMARKS.md).
pub const SUBSTEPS: usize = 6;

/// Penetration (m) the solver leaves uncorrected between resting bodies: 0.5 mm, half of
/// rapier's default, so that an object resting on the table sits well inside the 2 mm the
/// simulator promises (`objects_left_alone_rest_on_the_table_without_sinking_or_rolling`).
pub const ALLOWED_PENETRATION: f64 = 0.0005;

/// Collision groups: the table and the floor, the objects, the robot. The robot's pieces do not
/// collide with each other (self-collision is the motion controller's concern).
const ENVIRONMENT: Group = Group::GROUP_1;
const OBJECTS: Group = Group::GROUP_2;
const ROBOT: Group = Group::GROUP_3;

fn groups(member: Group) -> InteractionGroups {
    let filter = match member {
        m if m == ENVIRONMENT => OBJECTS | ROBOT,
        m if m == OBJECTS => ENVIRONMENT | OBJECTS | ROBOT,
        _ => ENVIRONMENT | OBJECTS,
    };
    InteractionGroups::new(member, filter, InteractionTestMode::And)
}

/// Facets of the sleeve that gives a cylinder's side its contacts: 32.
///
/// parry's exact cylinder lying on its side on a box gains speed from nothing (left alone, a
/// paper-towel-sized roll rolls 0.54 m at up to 0.2 m/s within 5 s), while a faceted polyhedron
/// standing on its end rocks (peaks of 4 cm/s, never asleep); the two together rest in both
/// poses (`cargo run --release -p rosie-sim --example rapier_checks -- rolling`, rapier 0.31). So each cylinder is two
/// colliders on one body: the exact cylinder, which carries the mass and gives the ends their
/// contacts, and a massless faceted sleeve whose flats stand [`SLEEVE_CLEARANCE`] proud of the
/// side and whose ends sit as far inside the caps, which gives the side its contacts. Standing,
/// the body rests on its exact cap; lying, on a flat, and rolls only when pushed. The flats'
/// corners lie `r (1/cos(pi/32) - 1)` = 0.17 mm (at 3.5 cm radius) outside the true circle,
/// under the solver's allowed penetration. The camera still sees the exact cylinder
/// (`objects_left_alone_rest_on_the_table_without_sinking_or_rolling` keeps the check).
pub const CYLINDER_FACETS: u32 = 32;

/// How far (m) a cylinder's faceted sleeve stands outside its side and inside its caps: 0.3 mm,
/// enough that exactly one of the two shapes touches a flat surface in either pose.
pub const SLEEVE_CLEARANCE: f64 = 0.0003;

/// The colliders' shapes for `shape` and each one's share of the part's mass: the shape itself,
/// or for a cylinder the cylinder and its faceted sleeve.
fn solver_shapes(shape: &SharedShape) -> Vec<(SharedShape, f64)> {
    let Some(c) = shape.as_cylinder() else {
        return vec![(shape.clone(), 1.0)];
    };
    let n = CYLINDER_FACETS;
    let corner = (c.radius + SLEEVE_CLEARANCE as f32) / (std::f32::consts::PI / n as f32).cos();
    let half = c.half_height - SLEEVE_CLEARANCE as f32;
    let ring: Vec<Point<f32>> = (0..n)
        .flat_map(|k| {
            let a = k as f32 / n as f32 * std::f32::consts::TAU;
            [-half, half].map(|y| Point::new(corner * a.cos(), y, corner * a.sin()))
        })
        .collect();
    let mut out = vec![(shape.clone(), 1.0)];
    if let Some(sleeve) = SharedShape::convex_hull(&ring) {
        out.push((sleeve, 0.0));
    }
    out
}

/// What rapier needs to know about one object.
pub struct ObjectSpec<'a> {
    /// Collision parts in the object frame.
    pub parts: &'a [Part],
    /// Mass (kg).
    pub mass: f64,
    /// Surface.
    pub material: &'a Material,
    /// Pose of the object frame in the world.
    pub pose: Isometry3<f64>,
}

/// Where the robot's kinematic pieces go this step.
pub struct RobotPose<'a> {
    /// The posed geometry (arm links and palm) the pieces follow.
    pub geometry: &'a RobotGeometry,
    /// The thumb's palm joint angle (rad).
    pub thumb_base: f64,
}

/// The rapier world and the handles of everything in it.
pub struct Dynamics {
    pipeline: PhysicsPipeline,
    params: IntegrationParameters,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    ccd: CCDSolver,
    friction: PairFriction,
    /// One body per object, in the world's order.
    objects: Vec<RigidBodyHandle>,
    /// The upper arm, forearm and wrist, then the palm.
    links: [RigidBodyHandle; 4],
    fingers: FingerBodies,
    /// Every robot collider, in piece order (contacts are read in this order).
    robot_colliders: Vec<ColliderHandle>,
    dt: f64,
    /// Every dynamic body's linear velocity at the start of the last step, by handle.
    start_velocities: Vec<(RigidBodyHandle, Vector3<f32>)>,
}

/// The pose of a capsule body whose axis (local z) runs from `a` to `b`.
fn capsule_pose(a: &Vector3<f64>, b: &Vector3<f64>) -> Isometry3<f64> {
    let rotation = UnitQuaternion::rotation_between(&Vector3::z(), &(b - a)).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
    });
    Isometry3::from_parts(Translation3::from((a + b) * 0.5), rotation)
}

/// Where each kinematic robot body goes: the three arm capsules, then the palm body (the palm
/// frame itself; its box collider sits behind the palm surface).
fn link_poses(geometry: &RobotGeometry) -> [Isometry3<f64>; 4] {
    let capsule = |i: usize| {
        geometry.pieces[i]
            .shape
            .as_capsule()
            .map(|c| {
                capsule_pose(
                    &c.segment.a.coords.cast::<f64>(),
                    &c.segment.b.coords.cast::<f64>(),
                )
            })
            .unwrap_or_else(Isometry3::identity)
    };
    [capsule(0), capsule(1), capsule(2), geometry.palm_in_world]
}

impl Dynamics {
    /// A rapier world of the table (`table_centre`, `table_half_extents`), the floor at z = 0,
    /// `objects`, and the robot of `model` posed as `geometry` with its hand at `hand`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        table_centre: &Vector3<f64>,
        table_half_extents: &Vector3<f64>,
        objects: &[ObjectSpec<'_>],
        model: &RobotModel,
        geometry: &RobotGeometry,
        hand: &HandJoints,
        limits: &HandLimits,
        dt: f64,
    ) -> Self {
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut impulse_joints = ImpulseJointSet::new();
        let hooks = ActiveHooks::MODIFY_SOLVER_CONTACTS;

        colliders.insert(
            ColliderBuilder::cuboid(
                table_half_extents.x as f32,
                table_half_extents.y as f32,
                table_half_extents.z as f32,
            )
            .translation(table_centre.cast::<f32>())
            .collision_groups(groups(ENVIRONMENT))
            .user_data(ColliderTag::Table.encode())
            .build(),
        );
        colliders.insert(
            ColliderBuilder::halfspace(Vector::z_axis())
                .collision_groups(groups(ENVIRONMENT))
                .user_data(ColliderTag::Floor.encode())
                .build(),
        );

        let mut object_handles = Vec::with_capacity(objects.len());
        for (i, o) in objects.iter().enumerate() {
            let h = bodies.insert(RigidBodyBuilder::dynamic().pose(o.pose.cast()).build());
            let volumes: Vec<f64> = o
                .parts
                .iter()
                .map(|p| f64::from(p.shape.mass_properties(1.0).mass()))
                .collect();
            let total: f64 = volumes.iter().sum::<f64>().max(1e-12);
            for (part, volume) in o.parts.iter().zip(&volumes) {
                for (shape, share) in solver_shapes(&part.shape) {
                    colliders.insert_with_parent(
                        ColliderBuilder::new(shape)
                            .position(part.local.cast())
                            .mass((o.mass * volume / total * share) as f32)
                            .collision_groups(groups(OBJECTS))
                            .active_hooks(hooks)
                            .user_data(ColliderTag::Object(i).encode())
                            .build(),
                        h,
                        &mut bodies,
                    );
                }
            }
            object_handles.push(h);
        }

        let poses = link_poses(geometry);
        let mut robot_colliders = Vec::new();
        let mut links = [RigidBodyHandle::invalid(); 4];
        for (i, pose) in poses.iter().enumerate() {
            let h = bodies.insert(
                RigidBodyBuilder::kinematic_position_based()
                    .pose(pose.cast())
                    .build(),
            );
            let collider = if i < 3 {
                let capsule = geometry.pieces[i].shape.as_capsule();
                let (half, radius) = capsule.map_or((0.0, 0.01), |c| {
                    ((c.segment.b - c.segment.a).norm() / 2.0, c.radius)
                });
                ColliderBuilder::capsule_z(half, radius)
                    .user_data(ColliderTag::Robot(RobotPart::Link(i)).encode())
            } else {
                let he = model.hand.palm_half_extents;
                ColliderBuilder::cuboid(he.x as f32, he.y as f32, he.z as f32)
                    .translation(Vector::new(0.0, 0.0, -he.z as f32))
                    .user_data(ColliderTag::Robot(RobotPart::Palm).encode())
            };
            robot_colliders.push(
                colliders.insert_with_parent(
                    collider
                        .collision_groups(groups(ROBOT))
                        .active_collision_types(
                            ActiveCollisionTypes::default() | ActiveCollisionTypes::KINEMATIC_FIXED,
                        )
                        .active_hooks(hooks)
                        .build(),
                    h,
                    &mut bodies,
                ),
            );
            links[i] = h;
        }
        let fingers = FingerBodies::build(
            &mut bodies,
            &mut colliders,
            &mut impulse_joints,
            links[3],
            &geometry.palm_in_world,
            &model.hand,
            hand,
            limits,
            groups(ROBOT),
        );
        for finger in &fingers.links {
            for &link in &finger[1..] {
                if let Some(b) = bodies.get(link) {
                    robot_colliders.extend(b.colliders().iter().copied());
                }
            }
        }

        let params = IntegrationParameters {
            dt: dt as f32,
            num_solver_iterations: SUBSTEPS,
            friction_model: FrictionModel::Coulomb,
            normalized_allowed_linear_error: ALLOWED_PENETRATION as f32,
            ..Default::default()
        };
        Self {
            pipeline: PhysicsPipeline::new(),
            params,
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders,
            impulse_joints,
            multibody_joints: MultibodyJointSet::new(),
            ccd: CCDSolver::new(),
            friction: PairFriction {
                materials: objects.iter().map(|o| o.material.clone()).collect(),
            },
            objects: object_handles,
            links,
            fingers,
            robot_colliders,
            dt,
            start_velocities: Vec::new(),
        }
    }

    /// Advance one step: the kinematic pieces move to `robot`, the fingers' motors track
    /// `reference` (the distal joints follow `measured`'s middle joints) with at most
    /// `fingertip_limits` (N) at the fingertips, then the solver runs.
    pub fn step(
        &mut self,
        robot: &RobotPose<'_>,
        kin: &rosie_drivers::HandKinematics,
        reference: &HandJoints,
        measured: &HandJoints,
        fingertip_limits: &[f64; 4],
    ) {
        let poses = link_poses(robot.geometry);
        for (h, pose) in self.links.iter().zip(&poses) {
            if let Some(b) = self.bodies.get_mut(*h) {
                b.set_next_kinematic_position(pose.cast());
            }
        }
        let thumb =
            fingers::thumb_base_in_world(&robot.geometry.palm_in_world, kin, robot.thumb_base);
        if let Some(b) = self.bodies.get_mut(self.fingers.thumb_base) {
            b.set_next_kinematic_position(thumb.cast());
        }
        self.fingers.drive(
            &mut self.impulse_joints,
            kin,
            reference,
            measured,
            fingertip_limits,
        );
        self.start_velocities.clear();
        self.start_velocities.extend(
            self.bodies
                .iter()
                .filter(|(_, b)| b.is_dynamic())
                .map(|(h, b)| (h, *b.linvel())),
        );
        self.pipeline.step(
            &Vector::new(0.0, 0.0, -GRAVITY as f32),
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.ccd,
            &self.friction,
            &(),
        );
    }

    /// The fingers' joint angles, with the thumb's palm joint at `thumb_base`.
    pub fn hand_joints(&self, thumb_base: f64) -> HandJoints {
        self.fingers
            .measure(&self.bodies, &self.impulse_joints, thumb_base)
    }

    /// What each finger actuator spent in the last step (Nm; see
    /// [`FingerBodies::actuator_torques`]).
    pub fn actuator_torques(&self) -> [[f64; 3]; 4] {
        self.fingers
            .actuator_torques(&self.impulse_joints, self.dt / SUBSTEPS as f64)
    }

    /// The pose of object `i` in the world.
    pub fn object_pose(&self, i: usize) -> Option<Isometry3<f64>> {
        let b = self.bodies.get(*self.objects.get(i)?)?;
        Some(b.position().cast::<f64>())
    }

    /// The linear velocity (m/s) of object `i`'s centre of mass.
    pub fn object_velocity(&self, i: usize) -> Option<Vector3<f64>> {
        let b = self.bodies.get(*self.objects.get(i)?)?;
        Some(b.linvel().cast::<f64>())
    }

    /// Object `i`'s centre of mass in the world.
    pub fn object_centre_of_mass(&self, i: usize) -> Option<Vector3<f64>> {
        let b = self.bodies.get(*self.objects.get(i)?)?;
        Some(b.center_of_mass().coords.cast::<f64>())
    }

    /// Move object `i` to `pose` at rest (a person putting it somewhere).
    pub fn place_object(&mut self, i: usize, pose: &Isometry3<f64>) {
        if let Some(b) = self.objects.get(i).and_then(|h| self.bodies.get_mut(*h)) {
            b.set_position(pose.cast(), true);
            b.set_linvel(Vector::zeros(), true);
            b.set_angvel(Vector::zeros(), true);
        }
    }

    /// The robot's contacts in the last step, into `out`.
    pub fn robot_contacts(&self, out: &mut Vec<Contact>) {
        let start = |h: RigidBodyHandle| {
            self.start_velocities
                .binary_search_by(|(k, _)| k.into_raw_parts().cmp(&h.into_raw_parts()))
                .ok()
                .map(|i| self.start_velocities[i].1)
        };
        robot_contacts::read(
            &self.narrow_phase,
            &self.bodies,
            &self.colliders,
            &self.robot_colliders,
            &start,
            self.dt,
            out,
        );
    }

    /// For every object, in one pass over the solved contact pairs: whether it rests on the
    /// table or the floor (`supported`), whether anything but the robot touches it, the
    /// table, the floor or another object (`touching`), and whether another object does
    /// (`by_object`).
    pub fn object_contacts(
        &self,
        supported: &mut Vec<bool>,
        touching: &mut Vec<bool>,
        by_object: &mut Vec<bool>,
    ) {
        let n = self.objects.len();
        for out in [&mut *supported, &mut *touching, &mut *by_object] {
            out.clear();
            out.resize(n, false);
        }
        let tag = |h| {
            self.colliders
                .get(h)
                .map_or(ColliderTag::Unknown, |c: &Collider| {
                    ColliderTag::decode(c.user_data)
                })
        };
        for pair in self.narrow_phase.contact_pairs() {
            if !pair.has_any_active_contact {
                continue;
            }
            match (tag(pair.collider1), tag(pair.collider2)) {
                (ColliderTag::Object(a), ColliderTag::Object(b)) if a != b => {
                    for i in [a, b] {
                        for out in [&mut *touching, &mut *by_object] {
                            if let Some(t) = out.get_mut(i) {
                                *t = true;
                            }
                        }
                    }
                }
                (ColliderTag::Object(i), ColliderTag::Table | ColliderTag::Floor)
                | (ColliderTag::Table | ColliderTag::Floor, ColliderTag::Object(i)) => {
                    for out in [&mut *supported, &mut *touching] {
                        if let Some(t) = out.get_mut(i) {
                            *t = true;
                        }
                    }
                }
                _ => {}
            }
        }
    }
}
