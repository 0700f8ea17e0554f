//! One Table-I trial of issue 13 (perceive, plan, approach), shared by
//! `examples/table1_reach.rs`, which runs 20 placements of each object, and
//! `tests/table1_reach.rs`, which runs a few. What it measures is on the example.

use std::f64::consts::PI;
use std::time::Duration;

use rosie_drivers::frames::FrameId;
use rosie_drivers::ik::HandMount;
use rosie_sim::{Scene, Simulation};
use rosie_skills::grasp::GraspPlanner;
use rosie_skills::motion::{
    MotionConfig, MotionHandle, MotionPreview, MotionStatus, MotionTarget, Pursuit, PursuitState,
    Shortfall,
};
use rosie_skills::perception::{PerceptionConfig, perceive};
use rosie_skills::{ArmReachability, approach_pose};
use rosie_time::Clock;

/// Arm time each leg may take.
pub const LIMIT: Duration = Duration::from_secs(12);
/// Reached within this distance (m) and angle (rad: 2 degrees).
pub const TOLERANCE: (f64, f64) = (0.005, 2.0 * PI / 180.0);

/// What one trial came to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Outcome {
    /// Both legs reached.
    Reached,
    /// The approach pose reached, the grasp pose not.
    GraspMissed,
    /// The approach pose not reached.
    ApproachMissed,
    /// The planner found no grasp the preview could reach.
    NoGrasp,
    /// Perception found no object.
    NotSeen,
}

/// Pursue `target`'s field on the arm until it arrives or `LIMIT` passes; the hand's error to
/// `goal` as the robot measures it (after 0.3 s to settle), how the leg ended, and its time (s).
pub fn run_leg(
    sim: &Simulation,
    handle: &mut MotionHandle,
    preview: &MotionPreview,
    mount: &HandMount,
    target: MotionTarget,
    goal: &nalgebra::Isometry3<f64>,
) -> Result<(f64, f64, MotionStatus, f64), Box<dyn std::error::Error>> {
    // As a skill pursues a leg: previewed from where the arm is (the approach leg's start is
    // the preview's own, so the same target; the grasp leg starts where the arm really
    // arrived), followed, and previewed again where it stalls, twice at most.
    let (q, hand_joints) = {
        let w = sim.world();
        (w.arm_state().q, w.hand_state().joints)
    };
    let t0 = sim.clock().now();
    let mut status = MotionStatus::Moving;
    match Pursuit::start(
        preview,
        handle,
        &q,
        &hand_joints,
        target.field,
        target.task,
        2,
    )? {
        Err(why) => {
            status = if why == Shortfall::Stalled {
                MotionStatus::Stalled
            } else {
                MotionStatus::Idle
            }
        }
        Ok(mut pursuit) => {
            while sim.clock().now() - t0 < LIMIT {
                sim.run_for(Duration::from_millis(10));
                let q = sim.world().arm_state().q;
                if std::env::var("TRACE_LEGS").is_ok()
                    && (sim.clock().now() - t0).as_millis() % 200 < 10
                {
                    let p = handle.progress();
                    println!(
                        "  {:.1} s {:?} {:?} {:.1} mm {:.1} deg clearance {:.1} mm lead {:.3}",
                        (sim.clock().now() - t0).as_secs_f64(),
                        p.status,
                        p.phase,
                        p.distance * 1e3,
                        p.angle.to_degrees(),
                        p.clearance * 1e3,
                        p.lead
                    );
                }
                match pursuit.poll(preview, handle, &q)? {
                    PursuitState::Arrived(_) => {
                        status = MotionStatus::Arrived;
                        break;
                    }
                    PursuitState::Unreachable(_) => {
                        status = MotionStatus::Stalled;
                        break;
                    }
                    PursuitState::Faulted(_) => {
                        status = MotionStatus::Faulted;
                        break;
                    }
                    // Held back: by the object itself (a finger on it, which the mission
                    // backs off from), or by the arm's lag on a fast move; counted as it ends.
                    PursuitState::Blocked(_) => status = MotionStatus::BlockedByContact,
                    // No finger watch is set on these legs.
                    PursuitState::Touched(_) => status = MotionStatus::Touched,
                    PursuitState::Moving => status = MotionStatus::Moving,
                }
            }
        }
    }
    let took = (sim.clock().now() - t0).as_secs_f64();
    sim.run_for(Duration::from_millis(300));
    let w = sim.world();
    let hand = mount.hand(&w.believed.arm.chain(&w.arm_state().q));
    Ok((
        (hand.translation.vector - goal.translation.vector).norm(),
        (hand.rotation.inverse() * goal.rotation).angle(),
        status,
        took,
    ))
}

/// One trial: `object` alone on the table at `seed`'s placement, seen, planned for and
/// approached (the legs on a bare table unless `with_object`); the outcome and whether the grasp
/// was from the top (`None` without one).
pub fn trial(
    object: &str,
    seed: u64,
    verbose: bool,
    with_object: bool,
) -> Result<(Outcome, Option<bool>), Box<dyn std::error::Error>> {
    let mut d = super::draw::Draw(seed ^ 0x7ab1e1);
    let (x, y, yaw) = (
        d.range(0.50, 0.72),
        d.range(-0.25, 0.10),
        d.range(0.0, 360.0),
    );
    let scene = Scene::from_yaml(
        &format!(
            "objects:\n  - {{ from: {object}, position: [{x:.4}, {y:.4}], yaw_deg: {yaw:.1} }}\n"
        ),
        "table1_reach.yaml",
    )?;
    let sim = Simulation::new(&scene, seed);
    let (frame, camera, believed, q, hand) = {
        let mut w = sim.world();
        let frame = w.capture();
        let camera = w
            .believed_frames()
            .frame_in(FrameId::Camera, FrameId::RobotBase)
            .map_err(|e| format!("camera frame: {e:?}"))?;
        (
            frame,
            camera,
            w.believed.clone(),
            w.arm_state().q,
            w.hand_state().joints,
        )
    };
    let seen = perceive(&frame, &camera, &PerceptionConfig::default())?;
    let Some(k) = (0..seen.objects.len()).max_by_key(|&k| seen.objects[k].count) else {
        return Ok((Outcome::NotSeen, None));
    };
    let target = seen.objects[k].clone();
    let others: Vec<_> = (0..seen.objects.len())
        .filter(|&j| j != k)
        .map(|j| seen.objects[j].clone())
        .collect();
    let table_z = seen.plane.plane.z_at(target.mean.x, target.mean.y);
    let reach = ArmReachability::new(&believed)?
        .with_seed(q)
        .with_hand(hand)
        .with_scene(table_z, &target, &others)?;
    let Ok(plan) = GraspPlanner::default().plan(&target, &others, &[], table_z, &reach) else {
        if verbose {
            // Why: the best few grasps as the planner ranks them without the arm, and what
            // the preview said of each leg.
            let any = GraspPlanner::default().plan(
                &target,
                &others,
                &[],
                table_z,
                &rosie_skills::grasp::AnyPose,
            )?;
            println!(
                "{object:22} seed {seed:3}: no grasp reachable; target {:.3?}, sd {:.3?}, top only {}",
                target.mean.as_slice(),
                target.covariance.diagonal().map(f64::sqrt).as_slice(),
                any.top_only
            );
            for c in any.candidates.iter().take(4) {
                let (a, g) = reach.previews(&c.palm_in_robot_base)?;
                let say = |p: &rosie_skills::motion::Preview| match p {
                    rosie_skills::motion::Preview::Arrives { .. } => "arrives".to_string(),
                    rosie_skills::motion::Preview::Unreachable { why, closest, .. } => {
                        format!("{why:?} ({:.0} mm)", closest.0 * 1e3)
                    }
                };
                println!(
                    "    alpha {:.2} beta {:.2} delta {:.3} palm {:.3?}: approach {}, grasp {}",
                    c.params.alpha,
                    c.params.beta,
                    c.params.delta,
                    c.palm_in_robot_base.translation.vector.as_slice(),
                    say(&a),
                    g.as_ref().map_or("-".into(), say)
                );
            }
        }
        return Ok((Outcome::NoGrasp, None));
    };
    let top = plan.chosen.params.is_top();
    let approach = reach
        .approach(&plan.chosen.palm_in_robot_base)
        .ok_or("the chosen grasp's approach previewed once, not twice")?;

    // With `with_object` false the legs run on the same robot with the table bare (the same
    // seed's trial of an empty scene): the controller's reach alone, without the fingers
    // meeting parts of the object its Gaussian does not cover.
    let bare;
    let sim = if with_object {
        &sim
    } else {
        bare = Simulation::new(&Scene::from_yaml("objects: []\n", "bare.yaml")?, seed);
        &bare
    };
    let (preview, mut handle, _arm_loop) =
        super::arm_rig::drive(sim, &believed, MotionConfig::for_robot(&believed))?;
    let mount = HandMount::from_robot(&believed);
    let grasp = believed.robot_base_in_world * plan.chosen.palm_in_robot_base;
    let pre = approach_pose(&grasp, rosie_skills::APPROACH_DISTANCE);
    let (e1, a1, s1, t1) = run_leg(
        sim,
        &mut handle,
        &preview,
        &mount,
        approach.to_approach,
        &pre,
    )?;
    let first = e1 <= TOLERANCE.0 && a1 <= TOLERANCE.1;
    let (e2, a2, s2, t2) = run_leg(
        sim,
        &mut handle,
        &preview,
        &mount,
        approach.to_grasp,
        &grasp,
    )?;
    let second = e2 <= TOLERANCE.0 && a2 <= TOLERANCE.1;
    if verbose || !(first && second) {
        println!(
            "{object:22} seed {seed:3} {}: approach {s1:?} {:.1} mm {:.1} deg in {t1:.1} s (previewed {:.1} s for both), grasp {s2:?} {:.1} mm {:.1} deg in {t2:.1} s",
            if top { "top " } else { "side" },
            e1 * 1e3,
            a1.to_degrees(),
            approach.seconds,
            e2 * 1e3,
            a2.to_degrees()
        );
    }
    let outcome = match (first, second) {
        (true, true) => Outcome::Reached,
        (true, false) => Outcome::GraspMissed,
        _ => Outcome::ApproachMissed,
    };
    Ok((outcome, Some(top)))
}
