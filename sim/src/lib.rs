//! The simulated robot: a world of a table and objects, the SR4000 camera on the pan-tilt, the
//! compliant LWR-4 arm and the DLR-HIT hand, behind the same driver traits as the real robot.
//!
//! Every mission test and success rate runs here first, so the simulator reproduces what made
//! the real task hard: a noisy, partial, occluded time-of-flight view from a camera whose mount
//! is slightly off; an arm that yields to contacts; fingers that bump into objects and feel it;
//! objects that slip out of a weak grasp or get knocked over. Noise is on by default and seeded.
//!
//! Entry point: [`Simulation`] (a world stepped at 2 ms on a [`VirtualClock`]) and its device
//! handles [`SimArm`], [`SimHand`], [`SimPanTilt`], [`SimCamera`], which implement the traits of
//! `rosie-drivers`. Scenes are YAML ([`Scene`]); the Table-I objects are in [`library`]; the arm's
//! 500 Hz cycle is stepped by the physics through [`Simulation::run_arm_cycle`]; faults are injected through
//! [`World::faults`] and a person's push through [`World::push`].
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
pub use devices::{SimArm, SimCamera, SimHand, SimPanTilt};
pub use error::SimError;
pub use scene::{CalibrationError, Scene, SceneFile};
pub use simulation::Simulation;
pub use world::{BodyState, Faults, World};
