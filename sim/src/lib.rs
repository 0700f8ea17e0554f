//! The simulated robot: a world of a table and objects, the SR4000 camera on the pan-tilt, the
//! compliant LWR-4 arm and the DLR-HIT hand, behind the same driver traits as the real robot.
//!
//! Every mission test and success rate runs here first, so the simulator reproduces what made
//! the real task hard: a noisy, partial, occluded time-of-flight view from a camera whose mount
//! is slightly off; an arm that yields to contacts; fingers that bump into objects and feel it;
//! objects that slip out of a weak grasp or get knocked over. Noise is on by default and seeded.
//! So is the trial's variation: a scene is nominal, and each seed runs one trial of it, with its
//! own object frictions, masses and poses and its own robot errors ([`Trial`], [`Variation`]),
//! so a success rate over seeds is a rate over trials, not over noise on one exact scene. The
//! robot's timing can be made the robot's too: missed arm cycles ([`MissedCycles`], off by
//! default) and compute time charged to simulated time ([`Simulation::compute`]).
//!
//! Entry point: [`Simulation`] (a world stepped at 2 ms on a
//! [`VirtualClock`](rosie_time::VirtualClock)) and its device handles [`SimArm`], [`SimHand`],
//! [`SimPanTilt`], [`SimCamera`], which implement the traits of `rosie-drivers`. Scenes are YAML
//! ([`Scene`]); the Table-I objects are in [`library`]; the arm's 500 Hz cycle is stepped by the
//! physics through [`Simulation::run_arm_cycle`]; faults are injected through [`World::faults`]
//! and a person's push through [`World::push`].
//!
//! ```
//! use std::time::Duration;
//! use rosie_drivers::{Hand, HandCommand, HandJoints, RangeCamera};
//! use rosie_sim::{Scene, Simulation};
//!
//! let scene = Scene::from_yaml("objects:\n  - { from: soup_box, position: [0.62, -0.05] }\n", "inline")?;
//! let sim = Simulation::new(&scene, 7);
//! let rt = tokio::runtime::Builder::new_current_thread().build()?;
//! // A skill awaits the devices; `drive` steps the world in virtual time meanwhile.
//! let frame = rt.block_on(sim.drive(sim.camera().capture(), Duration::from_secs(1))).unwrap()?;
//! assert_eq!((frame.width, frame.height), (176, 144));
//! let close = HandCommand { target: HandJoints::pinch_closed(), force_limit: 10.0 };
//! let hand = sim.hand();
//! let state = rt.block_on(sim.drive(hand.move_to(close, Duration::from_secs(2)), Duration::from_secs(3)));
//! assert!(state.unwrap()?.settled);
//! assert!(sim.world().body("soup_box").is_some_and(|b| !b.is_held()));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Layout
//!
//! Every public item has one path. The simulation, its device handles, the world and every type
//! a [`World`] or a [`Scene`] holds are at the root, so anything a test reads off the world can
//! be named. Four areas are modules, each taken as a unit and used by fewer programs:
//!
//! - [`script`]: scripted motions (minimum-jerk joint moves, the top pinch, palm paths) for
//!   tests, benches and the tools; scaffolding that knows the true object poses, not a skill.
//! - [`tools`]: what `rosie sim ...` does (save a frame, render a picture, run a pinch), with the
//!   types its arguments need ([`tools::CloudFormat`], [`tools::Viewpoint`]).
//! - [`library`]: the Table-I objects scenes name with `from:`.
//! - [`geometry`]: ray casts and body extents in the world frame, for checks against the ground
//!   truth.
//!
//! Everything else (the seeded random numbers, scene placement, exporting, picture rendering,
//! the per-step physics) is internal.
//!
//! # rapier, parry3d and nalgebra
//!
//! The objects, the table, the arm's links, the palm and the jointed fingers are bodies of one
//! rapier world (`physics`, internal), stepped once per 2 ms cycle; its module docs say why
//! rapier3d and not rapier3d-f64, what is dynamic and what kinematic, and how the forces the
//! solver found get back to the arm's and the hand's sensors.
//!
//! We pin **parry3d 0.25**, the last release built on nalgebra, because the workspace's math is
//! nalgebra 0.34 (the type parry 0.25 uses): poses pass between the kinematics in `rosie-drivers`
//! and the collision code with a `cast::<f32>()`, no conversion layer, and the build holds one
//! linear-algebra stack (parry 0.26+ brings glam/glamx next to nalgebra). Collision and ray
//! casting run in f32 (parry3d's precision), which is ample at table scale (well below a
//! micrometre); dynamics and kinematics stay in f64. Moving to a glam parry later touches only
//! `shape.rs`, `contact.rs`, `camera.rs`, `view.rs` and `robot_geometry.rs`.

#![warn(missing_docs)]

mod arm;
mod camera;
mod compute;
mod contact;
mod devices;
mod error;
mod export;
mod finger_bias;
mod hand;
mod hold;
pub mod library;
mod material;
mod missed_cycles;
mod pan_tilt;
mod physics;
mod picture;
mod pinch_sweep;
mod placement;
mod rng;
mod robot_geometry;
mod scene;
pub mod script;
mod shape;
mod simulation;
pub mod tools;
mod trial;
mod variation;
mod view;
mod world;

pub use arm::{ArmSim, DEFAULT_MISSED_CYCLE_LIMIT, MassModel};
pub use camera::{CameraModel, InvalidSetting};
pub use compute::{ChargeMode, ComputeCharge, ComputeKind};
pub use contact::{Contact, Touched};
pub use devices::{ArmPort, SimArm, SimCamera, SimHand, SimPanTilt, WorldGuard};
pub use error::SimError;
pub use finger_bias::FingerTorqueBias;
pub use hand::HandSim;
pub use material::{Friction, Material};
pub use missed_cycles::{BURST_EXPONENT, MissedCycles};
pub use pan_tilt::PanTiltSim;
pub use robot_geometry::{Piece, PieceKind, RobotGeometry};
pub use scene::{
    BodySpec, CalibrationError, GenerateSpec, ObjectEntry, RobotSetup, Scene, SceneFile, Table,
};
pub use shape::{Part, PartSpec, ShapeSpec};
pub use simulation::Simulation;
pub use trial::{KeptPose, MAX_ATTEMPTS, MIN_CLEARANCE, ObjectTrial, Trial};
pub use variation::{DEFAULT_FINGER_TORQUE_DRIFT, DEFAULT_FINGER_TORQUE_OFFSET, Variation};
pub use world::{ArmTorqueNoise, Body, Faults, STEP, TableGeometry, World};

pub mod geometry {
    //! Geometry queries on the simulated world, for tests and tools that check what the robot
    //! sees or touches against the ground truth: ray casts among the world's
    //! [`targets`](crate::World::targets) (what the camera and the pictures compute with), and the
    //! extents and gaps of bodies at their poses (what scene generation and resting poses use).
    //! Lengths are in metres; poses and points are in the world frame unless an item says
    //! otherwise. The ids [`FLOOR`], [`TABLE`] and [`ROBOT`] mark a [`Target`] that is not an
    //! object (an object's id is its index in [`World::bodies`](crate::World::bodies)); a [`Hit`]
    //! names the target it struck by its index in the slice cast against.

    pub use crate::camera::{Hit, Target, cast, cast_among};
    pub use crate::placement::gap;
    pub use crate::scene::{footprint, height_range, resting_pose};
    pub use crate::shape::{bounding_sphere, parts_aabb};
    pub use crate::view::{FLOOR, ROBOT, TABLE};
}
