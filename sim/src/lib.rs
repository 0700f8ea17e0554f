//! The simulated robot: a world of a table and objects, the SR4000 camera on the pan-tilt, the
//! compliant LWR-4 arm and the DLR-HIT hand, behind the same driver traits as the real robot.
//!
//! Every mission test and success rate runs here first, so the simulator reproduces what made
//! the real task hard: a noisy, partial, occluded time-of-flight view from a camera whose mount
//! is slightly off; an arm that yields to contacts; fingers that bump into objects and feel it;
//! objects that slip out of a weak grasp or get knocked over. Noise is on by default and seeded.
//!
//! Entry point: [`Simulation`] (a world stepped at 2 ms on a [`VirtualClock`]) and its device
//! handles [`SimArm`], [`SimHand`], [`SimPanTilt`], [`SimCamera`].
//!
//! # parry3d and nalgebra
//!
//! We pin **parry3d 0.25**, the last release built on nalgebra, because the workspace's math is
//! nalgebra 0.34 (the type parry 0.25 uses): poses pass between the kinematics in `rosie-drivers`
//! and the collision code with a `cast::<f32>()`, no conversion layer, and the build holds one
//! linear-algebra stack (parry 0.26+ brings glam/glamx next to nalgebra). Collision and ray
//! casting run in f32 (parry3d's precision), which is ample at table scale (well below a
//! micrometre); dynamics and kinematics stay in f64. Moving to a glam parry later touches only
//! `shape.rs`, `contact.rs`, `camera.rs`, `view.rs` and `robot_geometry.rs`.

pub mod arm;
pub mod camera;
pub mod clock;
pub mod contact;
pub mod devices;
pub mod error;
pub mod export;
pub mod hand;
pub mod library;
pub mod objects;
pub mod pan_tilt;
pub mod picture;
pub mod placement;
pub mod rng;
pub mod robot_geometry;
pub mod scene;
pub mod script;
pub mod shape;
pub mod simulation;
pub mod tools;
pub mod view;
pub mod world;

pub use camera::CameraModel;
pub use clock::VirtualClock;
pub use devices::{SimArm, SimCamera, SimHand, SimPanTilt};
pub use error::SimError;
pub use scene::{CalibrationError, Scene, SceneFile};
pub use simulation::Simulation;
pub use world::{BodyState, Faults, World};
