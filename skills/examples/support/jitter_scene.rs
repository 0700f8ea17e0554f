//! The scene of the `arm_loop_jitter` example, shared with its test (`tests/motion_jitter_scene.rs`,
//! which runs it on the virtual clock): 20 spherical obstacles on the table in a ring, the table
//! plane, and two hand goals above the ring the loop alternates between.
//!
//! The goals are chosen clear of the obstacles' influence (the hand's lowest body sphere stays
//! more than the repellers' 12 cm range away at the goal): an earlier goal at (0.70, -0.40,
//! 0.95) put the fingers 1.5 cm from two obstacles, inside their 2 cm safety distance, so the
//! field rightly held the hand 36 mm short of it and that goal was never reached.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rosie_drivers::JointVector;
use rosie_skills::motion::{Attractor, PlaneRepeller, SphereRepeller, VectorField};

/// Height of the table top (m).
pub const TABLE: f64 = 0.75;

/// The arm's start: the ready posture facing the table.
pub fn start() -> JointVector {
    JointVector::from_column_slice(&[0.0, -0.4, 0.0, 1.5, 0.0, -1.0, 0.0])
}

/// The 20 obstacles: 3 cm balls 5 cm above the table on an ellipse around (0.55, -0.25).
pub fn obstacles() -> Vec<SphereRepeller> {
    (0..20)
        .map(|i| {
            let a = i as f64 * 0.7;
            SphereRepeller::new(
                Vector3::new(0.55 + 0.25 * a.cos(), -0.25 + 0.35 * a.sin(), 0.80),
                0.03,
            )
        })
        .collect()
}

/// The two goals, approached from the top.
pub fn goals() -> [Isometry3<f64>; 2] {
    let top = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI);
    [
        Isometry3::from_parts(Translation3::new(0.50, -0.10, 1.00), top),
        Isometry3::from_parts(Translation3::new(0.62, -0.35, 1.05), top),
    ]
}

/// The field toward `goal` with every obstacle and the table.
pub fn field(goal: Isometry3<f64>) -> VectorField {
    VectorField {
        attractor: Some(Attractor::new(goal)),
        planes: vec![PlaneRepeller::table(TABLE)],
        spheres: obstacles(),
    }
}
