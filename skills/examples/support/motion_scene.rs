//! The controller bench's scene, shared by `benches/motion.rs` and
//! `examples/motion_cycle_times.rs`: a palm-down goal over the table among 20 spheres scattered
//! near the arm, so that many repellers act at once.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rosie_drivers::ik::TaskWeights;
use rosie_skills::motion::{Attractor, MotionTarget, PlaneRepeller, SphereRepeller, VectorField};

/// The bench's target. Every configuration for its goal puts a finger in a sphere (the
/// preview calls it unreachable), so the arm driven at it ends pressed against the spheres: the
/// controller's most crowded state.
pub fn target() -> MotionTarget {
    let goal = Isometry3::from_parts(
        Translation3::new(0.55, -0.1, 0.95),
        UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.3),
    );
    // 20 obstacles scattered over the table, several close to the arm so rows are active.
    let spheres = (0..20)
        .map(|i| {
            let a = i as f64 * 0.7;
            SphereRepeller::new(
                Vector3::new(
                    0.45 + 0.2 * a.cos(),
                    -0.25 + 0.3 * a.sin(),
                    0.82 + 0.01 * i as f64,
                ),
                0.04,
            )
        })
        .collect();
    MotionTarget {
        id: 1,
        field: VectorField {
            attractor: Some(Attractor::new(goal)),
            planes: vec![PlaneRepeller::table(0.75)],
            spheres,
        },
        task: TaskWeights::default(),
        joints: None,
        via: None,
        guard: None,
    }
}
