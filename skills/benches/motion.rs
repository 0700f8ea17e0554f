//! One cycle of the arm's motion controller: the vector field with 20 spherical repellers and
//! the table plane, evaluated on the robot's 16 body parts (link capsules, palm box, finger
//! capsules), and the weighted DLS IK (the 240 Hz step); the full 2 ms cycle (IK when due,
//! limits, integration), target under 20 us; the preview a skill asks before it moves (the
//! controller rolled out to arrival); and the IK reach query, reachable and not.

#[path = "../examples/support/motion_scene.rs"]
mod motion_scene;

use motion_scene::target;
use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rosie_drivers::frames::RobotModel;
use rosie_drivers::ik::{HandMount, ReachQuery, TaskWeights};
use rosie_drivers::{ArmState, JointVector};
use rosie_skills::motion::{MotionConfig, MotionController, MotionPreview};

fn bench(c: &mut Criterion) {
    let robot = RobotModel::default();
    let mut controller =
        MotionController::new(robot.arm.clone(), MotionConfig::for_robot(&robot)).unwrap();
    let target = target();
    let q = JointVector::from_column_slice(&[-0.6, 0.6, 0.1, -1.4, 0.1, 0.8, 0.0]);
    c.bench_function(
        "motion: field (20 spheres + table) + weighted DLS IK",
        |b| {
            b.iter(|| {
                controller
                    .ik_step(black_box(&q), black_box(&target))
                    .unwrap()
            })
        },
    );

    let mut state = ArmState {
        stamp: Duration::ZERO,
        q,
        q_commanded: q,
        torque_measured: JointVector::zeros(),
        torque_external: JointVector::zeros(),
        commanding: true,
    };
    c.bench_function(
        "motion: one 2 ms cycle (IK at 240 Hz, limits, integration)",
        |b| {
            b.iter(|| {
                state.stamp += Duration::from_millis(2);
                let cmd = controller.cycle(black_box(&state), &target).unwrap();
                state.q = cmd.q;
                state.q_commanded = cmd.q;
                cmd
            })
        },
    );

    // The preview a skill asks before it moves the arm: the controller rolled out from the
    // ready posture to a palm-down goal over the table, beside one of the obstacles.
    let preview = MotionPreview::new(robot.arm.clone(), MotionConfig::for_robot(&robot)).unwrap();
    let ready = MotionConfig::for_robot(&robot).ready.q;
    let hand = rosie_drivers::HandJoints::pinch_open();
    // A goal beside the spheres (the bench goal itself has every configuration inside one:
    // the preview says so after one rollout).
    let mut field = target.field.clone();
    if let Some(a) = &mut field.attractor {
        a.goal.translation.vector = Vector3::new(0.6, 0.1, 1.0);
    }
    let p = preview
        .preview(&ready, &hand, &field, &TaskWeights::default())
        .unwrap();
    assert!(p.arrives(), "{p:?}");
    c.bench_function(
        "motion: preview, palm-down goal from ready (20 spheres + table)",
        |b| {
            b.iter(|| {
                preview
                    .preview(black_box(&ready), &hand, &field, &TaskWeights::default())
                    .unwrap()
            })
        },
    );

    // The reach query the grasp planner asks: a palm-down pose over the table the arm can take
    // (the answer comes from the first seed), and one 3 m away (every seed runs all its
    // iterations).
    let query = ReachQuery::new(robot.arm.clone(), HandMount::from_robot(&robot)).unwrap();
    let reachable = Isometry3::from_parts(
        Translation3::new(0.6, -0.1, 0.9),
        UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0),
    );
    assert!(query.reach(&reachable, None).unwrap().is_reachable());
    let far = Isometry3::translation(3.0, 0.0, 1.0);
    c.bench_function("motion: reach query, reachable palm pose", |b| {
        b.iter(|| query.reach(black_box(&reachable), None).unwrap())
    });
    c.bench_function("motion: reach query, unreachable (3 m away)", |b| {
        b.iter(|| query.reach(black_box(&far), None).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
