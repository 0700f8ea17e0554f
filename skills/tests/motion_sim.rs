//! The arm's motion controller in the simulator, noise models on (torque noise, calibration
//! error of the mounts), on the virtual clock through `Simulation::run_arm_cycle`: the same
//! `MotionDriver` the real-time thread runs on the robot.
//!
//! Accuracy is measured on the *true* hand pose of the simulated world, limits on every command
//! the controller sent (against the hardware limits, not the controller's own fractions), and
//! avoidance on the world's contacts.

use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use rosie_drivers::arm_loop::{ArmLoop, CycleFlow, Pacing};
use rosie_drivers::frames::RobotModel;
use rosie_drivers::ik::TaskWeights;
use rosie_drivers::{
    Arm, ArmLimits, ArmState, DriverError, HandState, JointCommand, JointVector, Lwr4,
};
use rosie_sim::{Scene, Simulation, Touched};
use rosie_skills::motion::{
    Attractor, JointGoal, MotionConfig, MotionHandle, MotionPhase, MotionPreview, MotionProgress,
    MotionStatus, PlaneRepeller, Preview, SphereRepeller, VectorField, motion_loop,
};
use rosie_time::Clock;

const TABLE: f64 = 0.75;

/// Everything the controller sent and every fault it met.
#[derive(Default)]
struct Log {
    commands: Vec<JointVector>,
    errors: Vec<String>,
}

/// The arm as the controller sees it, recording the commands on their way.
struct Recording<'a> {
    arm: &'a mut dyn Arm,
    log: &'a Mutex<Log>,
}

impl Arm for Recording<'_> {
    fn pacing(&self) -> Pacing {
        self.arm.pacing()
    }
    fn model(&self) -> &Lwr4 {
        self.arm.model()
    }
    fn read(&mut self) -> Result<ArmState, DriverError> {
        self.arm.read()
    }
    fn write(&mut self, command: &JointCommand) -> Result<(), DriverError> {
        self.log.lock().unwrap().commands.push(command.q);
        self.arm.write(command)
    }
    fn recover(&mut self) -> Result<(), DriverError> {
        self.arm.recover()
    }
    fn stop(&mut self) -> Result<(), DriverError> {
        self.arm.stop()
    }
}

struct Rig {
    sim: Simulation,
    handle: MotionHandle,
    log: Arc<Mutex<Log>>,
    /// The controller's cycle, stepped by the simulation while this lives.
    _arm_loop: ArmLoop,
}

impl Rig {
    fn new(yaml: &str, seed: u64) -> Self {
        let scene = Scene::from_yaml(yaml, "inline").unwrap();
        let sim = Simulation::new(&scene, seed);
        let robot: RobotModel = sim.world().believed.clone();
        let (handle, mut driver) =
            motion_loop(robot.arm.clone(), MotionConfig::for_robot(&robot)).unwrap();
        let log = Arc::new(Mutex::new(Log::default()));
        let l = log.clone();
        let arm_loop = sim.run_arm_cycle(move |arm: &mut dyn Arm, _: Option<&HandState>| {
            let mut rec = Recording { arm, log: &l };
            if let Err(e) = driver.run_once(&mut rec) {
                l.lock().unwrap().errors.push(e.to_string());
            }
            CycleFlow::Continue
        });
        Self {
            sim,
            handle,
            log,
            _arm_loop: arm_loop,
        }
    }

    fn true_hand(&self) -> Isometry3<f64> {
        self.sim.world().geometry.palm_in_world
    }

    /// Moves the hand to `goal` (table repeller only) and runs until it arrives (then 0.3 s more
    /// to settle) or `limit` passes.
    fn arrive(&mut self, goal: Isometry3<f64>, limit: Duration) -> MotionProgress {
        let id = self
            .handle
            .move_to(field(goal), TaskWeights::default())
            .unwrap();
        self.run_until_arrived(id, limit, Duration::from_millis(300), |_, _| {})
    }

    /// Run until the goal `id` is reported arrived (then `settle` more), or `limit` passes.
    /// `each` sees the world after every 10 ms.
    fn run_until_arrived(
        &mut self,
        id: u64,
        limit: Duration,
        settle: Duration,
        mut each: impl FnMut(&Simulation, &MotionProgress),
    ) -> MotionProgress {
        let end = self.sim.clock().now() + limit;
        loop {
            self.sim.run_for(Duration::from_millis(10));
            let p = self.handle.progress();
            each(&self.sim, &p);
            if p.target == id && p.status == MotionStatus::Arrived {
                self.sim.run_for(settle);
                return self.handle.progress();
            }
            if self.sim.clock().now() >= end {
                return p;
            }
        }
    }

    /// Every command within the hardware's position, velocity and acceleration limits, and no
    /// fault.
    fn assert_within_limits(&self) {
        let log = self.log.lock().unwrap();
        assert!(log.errors.is_empty(), "faults: {:?}", log.errors);
        assert!(self.sim.world().arm.fault.is_none());
        let lim = ArmLimits::lwr4();
        let dt = 0.002;
        let mut prev_v = JointVector::zeros();
        for (k, w) in log.commands.windows(2).enumerate() {
            let v = (w[1] - w[0]) / dt;
            let a = (v - prev_v) / dt;
            for i in 0..7 {
                assert!(
                    w[1][i].abs() <= lim.position[i],
                    "cycle {k} joint {i} position"
                );
                assert!(
                    v[i].abs() <= lim.velocity[i],
                    "cycle {k} joint {i} velocity {}",
                    v[i]
                );
                assert!(
                    a[i].abs() <= lim.acceleration[i],
                    "cycle {k} joint {i} accel {}",
                    a[i]
                );
            }
            prev_v = v;
        }
    }
}

/// Hand pose: position, and approach from the top (palm z down) or the side (palm z along +x),
/// with the palm's y axis to the left as in the ready posture, turned by `yaw` about the world's
/// vertical.
fn goal(x: f64, y: f64, z: f64, top: bool, yaw: f64) -> Isometry3<f64> {
    let tilt = if top { PI } else { FRAC_PI_2 };
    let approach = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), tilt);
    let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw);
    Isometry3::from_parts(Translation3::new(x, y, z), turn * approach)
}

fn field(goal: Isometry3<f64>) -> VectorField {
    VectorField {
        attractor: Some(Attractor::new(goal)),
        planes: vec![PlaneRepeller::table(TABLE)],
        spheres: vec![],
    }
}

fn errors(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    (
        (a.translation.vector - b.translation.vector).norm(),
        (a.rotation.inverse() * b.rotation).angle(),
    )
}

/// The scene's default start: the arm folded beside the table, elbow bent the other way (joint 4
/// negative), as real missions start.
const FOLDED: &str = "objects: []\n";

/// The arm starts in its ready posture facing the table.
const EMPTY: &str = "objects: []\nrobot: { arm_q: [0.0, -0.4, 0.0, 1.5, 0.0, -1.0, 0.0] }\n";

#[test]
fn reaches_goals_across_the_workspace() {
    let mut rig = Rig::new(EMPTY, 11);
    let goals = [
        goal(0.50, -0.10, 1.00, true, 0.0),
        goal(0.70, -0.35, 0.95, true, 0.6),
        goal(0.45, 0.10, 1.05, true, -0.5),
        goal(0.75, -0.30, 1.00, false, 0.0),
        goal(0.70, -0.50, 0.92, false, -0.4),
        goal(0.80, 0.00, 1.15, false, 0.3),
        goal(0.45, -0.15, 1.20, true, 0.5),
    ];
    for g in goals {
        let p = rig.arrive(g, Duration::from_secs(10));
        let (dp, da) = errors(&rig.true_hand(), &g);
        println!(
            "goal ({:.2}, {:.2}, {:.2}): {:.2} mm, {:.3} deg at {:?}",
            g.translation.x,
            g.translation.y,
            g.translation.z,
            dp * 1e3,
            da.to_degrees(),
            p.stamp
        );
        assert!(
            dp < 0.005 && da < 2f64.to_radians(),
            "goal {}: {:.1} mm, {:.2} deg off (report {p:?}) q {}",
            g.translation.vector.transpose(),
            dp * 1e3,
            da.to_degrees(),
            rig.sim.world().arm.q.transpose()
        );
    }
    rig.assert_within_limits();
}

/// From the folded start, goals across the workspace: the first goal takes the arm to the ready
/// posture in joint space (the field alone cannot flip the elbow), then the field finishes; the
/// arm never touches the table on the way and every command is inside the limits.
#[test]
fn reaches_goals_across_the_workspace_from_the_folded_start() {
    let mut rig = Rig::new(FOLDED, 21);
    assert!(
        rig.sim.world().arm.q[3] < -1.0,
        "the scene starts folded on the other elbow branch"
    );
    let goals = [
        goal(0.70, -0.35, 0.95, true, 0.6),
        goal(0.45, 0.10, 1.05, true, -0.5),
        goal(0.75, -0.30, 1.00, false, 0.0),
        goal(0.50, -0.10, 1.00, true, 0.0),
    ];
    let mut table_contacts = 0;
    let mut went_via_ready = false;
    for (k, g) in goals.into_iter().enumerate() {
        let id = rig
            .handle
            .move_to(field(g), TaskWeights::default())
            .unwrap();
        let p = rig.run_until_arrived(
            id,
            Duration::from_secs(15),
            Duration::from_millis(300),
            |sim, p| {
                table_contacts += sim
                    .world()
                    .contacts
                    .iter()
                    .filter(|c| c.touched == Touched::Table)
                    .count();
                went_via_ready |= k == 0 && p.phase == MotionPhase::ToReady;
            },
        );
        let (dp, da) = errors(&rig.true_hand(), &g);
        assert!(
            dp < 0.005 && da < 2f64.to_radians(),
            "goal {k} {}: {:.1} mm, {:.2} deg off (report {p:?}) q {}",
            g.translation.vector.transpose(),
            dp * 1e3,
            da.to_degrees(),
            rig.sim.world().arm.q.transpose()
        );
    }
    assert!(went_via_ready, "the first goal went by the ready posture");
    assert_eq!(table_contacts, 0, "the arm touched the table");
    rig.assert_within_limits();
}

/// The joint move on its own: from the folded start to the ready posture, reporting its joint
/// error as it goes; pushed aside mid-way it reports the contact and resumes; held, it stops.
#[test]
fn joint_move_to_ready_is_compliant_haltable_and_reports_progress() {
    let mut rig = Rig::new(FOLDED, 4);
    let ready = MotionConfig::for_robot(&rig.sim.world().believed).ready;
    let id = rig.handle.move_to_ready();
    rig.sim.run_for(Duration::from_millis(300));
    let first = rig.handle.progress();
    assert_eq!((first.target, first.phase), (id, MotionPhase::Joint));
    assert_eq!(first.status, MotionStatus::Moving);
    rig.sim.run_for(Duration::from_millis(500));
    let later = rig.handle.progress();
    assert!(
        later.joint_error < first.joint_error - 0.1,
        "the joint error falls ({} -> {})",
        first.joint_error,
        later.joint_error
    );
    // Push the hand: contact reported, then the move resumes from where the arm was pushed to.
    rig.sim.world().push = Some(Vector3::new(0.0, 60.0, 0.0));
    let mut blocked = false;
    for _ in 0..60 {
        rig.sim.run_for(Duration::from_millis(10));
        blocked |= rig.handle.progress().status == MotionStatus::BlockedByContact;
    }
    rig.sim.world().push = None;
    assert!(blocked, "the push was reported as a contact");
    let p = rig.run_until_arrived(id, Duration::from_secs(10), Duration::ZERO, |_, _| {});
    assert_eq!(p.status, MotionStatus::Arrived, "{p:?}");
    assert!(
        (rig.sim.world().arm.q - ready.q).amax() < 0.02,
        "at ready: {}",
        rig.sim.world().arm.q.transpose()
    );
    // Halt mid-way back to the folded posture: the arm brakes to a stop and stays.
    let folded = JointVector::from_column_slice(&[-0.9, 0.35, 0.0, -1.75, 0.0, 0.9, 0.0]);
    rig.handle.move_joints(JointGoal::new(folded)).unwrap();
    rig.sim.run_for(Duration::from_millis(700));
    rig.handle.hold();
    rig.sim.run_for(Duration::from_millis(500));
    let stopped = rig.sim.world().arm.q;
    rig.sim.run_for(Duration::from_millis(500));
    assert!(
        (rig.sim.world().arm.q - stopped).amax() < 2e-3,
        "held still after the halt"
    );
    assert!(
        (stopped - ready.q).amax() > 0.1,
        "it had moved off before the halt"
    );
    // A joint goal outside the limits is refused.
    let mut bad = ready.q;
    bad[1] = 2.5;
    assert!(rig.handle.move_joints(JointGoal::new(bad)).is_err());
    rig.assert_within_limits();
}

/// A ball floats between the start and the goal; the hand goes around it without touching, and
/// arrives.
#[test]
fn goes_around_a_sphere_without_touching() {
    let start = goal(0.45, -0.40, 1.00, true, 0.0);
    let end = goal(0.45, 0.15, 1.00, true, 0.0);
    let centre = Vector3::new(0.45, -0.125, 1.00);
    let radius = 0.05;
    let yaml = format!(
        "robot: {{ arm_q: [0.0, -0.4, 0.0, 1.5, 0.0, -1.0, 0.0] }}\nobjects:\n  - name: ball\n    shape: {{ sphere: {{ radius: {radius} }} }}\n    mass: 0.1\n    friction: 0.5\n    reflectivity: 0.6\n    position: [{}, {}, {}]\n",
        centre.x, centre.y, centre.z
    );
    let mut rig = Rig::new(&yaml, 5);
    // First to the start, with the ball known.
    let mut f = field(start);
    f.spheres.push(SphereRepeller::new(centre, radius + 0.01));
    let id = rig
        .handle
        .move_to(f.clone(), TaskWeights::default())
        .unwrap();
    rig.run_until_arrived(id, Duration::from_secs(10), Duration::ZERO, |_, _| {});
    let ball = rig
        .sim
        .world()
        .bodies
        .iter()
        .position(|b| b.name == "ball")
        .unwrap();
    f.attractor = Some(Attractor::new(end));
    let id = rig.handle.move_to(f, TaskWeights::default()).unwrap();
    let mut touches = 0;
    let mut closest = f64::INFINITY;
    let mut detour: f64 = 0.0;
    let p = rig.run_until_arrived(
        id,
        Duration::from_secs(12),
        Duration::from_millis(300),
        |sim, p| {
            let w = sim.world();
            touches += w
                .contacts
                .iter()
                .filter(|c| c.touched == Touched::Body(ball))
                .count();
            closest = closest.min(p.clearance);
            let h = w.geometry.palm_in_world.translation.vector;
            detour = detour.max((h - centre).xz().norm());
        },
    );
    assert_eq!(touches, 0, "the arm touched the ball");
    assert!(closest > 0.0, "clearance to the ball {closest}");
    assert!(detour > 0.05, "went around it ({detour} m off the line)");
    let (dp, da) = errors(&rig.true_hand(), &end);
    assert!(
        dp < 0.005 && da < 2f64.to_radians(),
        "{dp} m {da} rad ({p:?})"
    );
    assert!(rig.sim.world().body("ball").unwrap().toppled == 0);
    rig.assert_within_limits();
}

/// Stretched arm: goals beyond reach, along the arm and off to the side, keep the arm at (and
/// then swinging round with) the stretched singularity. Everything stays bounded (no fault,
/// commands in limits, the hand's speed within the attractor's) and the hand keeps moving the
/// way it still can, toward the goal; a goal back inside is then reached.
#[test]
fn stays_bounded_and_moving_near_the_stretched_singularity() {
    let yaml = "objects: []\nrobot: { arm_q: [-0.3, 1.2, 0.0, 0.01, 0.0, 0.3, 0.0] }\n";
    let mut rig = Rig::new(yaml, 3);
    let start = rig.true_hand();
    let shoulder = Vector3::new(0.05, -0.25, 1.11);
    let out = (start.translation.vector - shoulder).normalize();
    // Straight out along the arm, then 40 degrees round to the side and a little up: the hand
    // must swing round while stretched.
    let side = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.7) * out
        + Vector3::new(0.0, 0.0, 0.1);
    for (k, dir) in [out, side.normalize()].into_iter().enumerate() {
        let far = Isometry3::from_parts(Translation3::from(shoulder + dir * 1.3), start.rotation);
        let id = rig
            .handle
            .move_to(field(far), TaskWeights::default())
            .unwrap();
        let d0 = errors(&rig.true_hand(), &far).0;
        let mut sigma: f64 = f64::INFINITY;
        let mut near_singular = 0;
        let mut travelled_near_singular = 0.0;
        let mut fastest: f64 = 0.0;
        let mut last = rig.true_hand().translation.vector;
        let p = rig.run_until_arrived(id, Duration::from_secs(3), Duration::ZERO, |sim, p| {
            sigma = sigma.min(p.sigma_min);
            let h = sim.world().geometry.palm_in_world.translation.vector;
            let moved = (h - last).norm();
            fastest = fastest.max(moved / 0.01);
            if p.sigma_min < 0.08 {
                near_singular += 1;
                travelled_near_singular += moved;
            }
            last = h;
        });
        let d1 = errors(&rig.true_hand(), &far).0;
        println!(
            "far goal {k}: sigma_min {sigma:.4}, {near_singular} x 10 ms near the singularity, \
             moved {:.3} m there, fastest {fastest:.3} m/s, distance {d0:.3} -> {d1:.3} m",
            travelled_near_singular
        );
        assert!(
            sigma < 0.08,
            "goal {k}: went near the singularity ({sigma})"
        );
        assert!(
            near_singular >= 20,
            "goal {k}: stayed near it ({near_singular})"
        );
        // Straight out it cannot get closer (it is as far out as it goes): it must not back off.
        assert!(
            p.distance.is_finite() && d1 < d0 + 0.005,
            "goal {k}: did not back off ({d0} -> {d1})"
        );
        assert!(
            fastest < 0.35,
            "goal {k}: hand speed bounded ({fastest} m/s)"
        );
        if k == 1 {
            assert!(
                travelled_near_singular > 0.1,
                "goal {k}: kept moving while stretched ({travelled_near_singular} m)"
            );
            assert!(
                d0 - d1 > 0.2,
                "goal {k}: swung round toward it ({d0} -> {d1})"
            );
        }
    }
    rig.assert_within_limits();
    let inside = goal(0.55, -0.25, 1.0, true, 0.0);
    let before = errors(&rig.true_hand(), &inside).0;
    let p = rig.arrive(inside, Duration::from_secs(10));
    let (dp, da) = errors(&rig.true_hand(), &inside);
    assert!(before > 0.1, "the inside goal is a real move ({before} m)");
    assert!(
        dp < 0.005 && da < 2f64.to_radians(),
        "{dp} m {da} rad ({p:?})"
    );
    rig.assert_within_limits();
}

/// Distance of `p` from the segment `a`-`b`.
fn off_line(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
    (p - (a + ab * t)).norm()
}

/// A person pushes the hand off its path mid-way, up and then sideways: the controller is
/// deflected (centimetres off the straight line), reports the contact, does not wind up (the
/// command's lead over the arm stays on its leash), and once released heads back toward the goal
/// at once and reaches it.
#[test]
fn resumes_toward_the_goal_after_a_push() {
    let mut rig = Rig::new(EMPTY, 9);
    let max_lead = MotionConfig::for_robot(&rig.sim.world().believed).max_lead;
    for (k, (from, to, force)) in [
        (
            goal(0.45, -0.35, 1.0, true, 0.0),
            goal(0.65, 0.05, 1.0, true, 0.0),
            Vector3::new(0.0, 0.0, 60.0),
        ),
        (
            goal(0.65, 0.05, 1.0, true, 0.0),
            goal(0.45, -0.35, 1.0, true, 0.0),
            // Horizontal, square to the path.
            Vector3::new(54.0, -27.0, 0.0),
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let id = rig
            .handle
            .move_to(field(from), TaskWeights::default())
            .unwrap();
        rig.run_until_arrived(id, Duration::from_secs(10), Duration::ZERO, |_, _| {});
        let (a, b) = (from.translation.vector, to.translation.vector);
        let id = rig
            .handle
            .move_to(field(to), TaskWeights::default())
            .unwrap();
        rig.sim.run_for(Duration::from_millis(600));
        rig.sim.world().push = Some(force);
        let mut blocked = false;
        let mut lead: f64 = 0.0;
        for _ in 0..80 {
            rig.sim.run_for(Duration::from_millis(10));
            let p = rig.handle.progress();
            blocked |= p.status == MotionStatus::BlockedByContact;
            lead = lead.max(p.lead);
        }
        let pushed = rig.true_hand().translation.vector;
        let off = off_line(&pushed, &a, &b);
        let d_release = (b - pushed).norm();
        rig.sim.world().push = None;
        assert!(blocked, "push {k}: reported as a contact");
        println!("push {k}: {off:.3} m off the path, lead {lead:.3} rad, {d_release:.3} m to go");
        assert!(
            off > 0.012,
            "push {k}: the hand was pushed off its path ({off} m)"
        );
        assert!(
            lead <= max_lead + 0.05,
            "push {k}: no wind-up (lead {lead} rad)"
        );
        // Released: heading back toward the goal at once. (The first few centimetres are the
        // joint spring giving back the push's deflection: bounded by the lead checked above.)
        rig.sim.run_for(Duration::from_millis(400));
        let d_after = (b - rig.true_hand().translation.vector).norm();
        assert!(
            d_after < d_release - 0.05,
            "push {k}: heading back ({d_release} -> {d_after} m in 0.4 s)"
        );
        let p = rig.run_until_arrived(
            id,
            Duration::from_secs(10),
            Duration::from_millis(300),
            |_, _| {},
        );
        let (dp, da) = errors(&rig.true_hand(), &to);
        assert!(
            dp < 0.005 && da < 2f64.to_radians(),
            "push {k}: {dp} m {da} rad ({p:?})"
        );
    }
    rig.assert_within_limits();
}

#[test]
fn a_nan_goal_is_refused_and_the_arm_holds() {
    let mut rig = Rig::new(EMPTY, 1);
    let bad = Isometry3::translation(f64::NAN, 0.0, 1.0);
    assert!(
        rig.handle
            .move_to(field(bad), TaskWeights::default())
            .is_err()
    );
    let q0 = rig.sim.world().arm.q;
    rig.sim.run_for(Duration::from_millis(500));
    assert!((rig.sim.world().arm.q - q0).amax() < 1e-3);
    rig.assert_within_limits();
}

/// One step of the property test's random missions.
#[derive(Debug, Clone)]
enum Step {
    /// A Cartesian goal (x, y, z, from the top, yaw) at a speed, some out of reach or below the
    /// table.
    Hand(f64, f64, f64, bool, f64, f64),
    /// A joint move to fractions (-1..1) of each joint's range, at a speed.
    Joints([f64; 7], f64),
    /// Halt mid-way.
    Hold,
}

fn step() -> impl Strategy<Value = Step> {
    prop_oneof![
        6 => (-0.4f64..1.2, -1.0f64..0.8, 0.6f64..1.9, any::<bool>(), -PI..PI, 0.2f64..1.0)
            .prop_map(|(x, y, z, t, w, v)| Step::Hand(x, y, z, t, w, v)),
        2 => (prop::array::uniform7(-0.95f64..0.95), 0.3f64..3.0)
            .prop_map(|(q, v)| Step::Joints(q, v)),
        1 => Just(Step::Hold),
    ]
}

proptest! {
    // 48 random missions of 4 steps (about 190 goals), each step given 1.2 s: a second of CPU.
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Random missions from the folded or the ready start: Cartesian goals (some out of reach or
    /// below the table, at up to 1 m/s), joint moves anywhere in the range (at up to 3 rad/s,
    /// beyond the joints' limits), halts, and pushes: whatever is asked, no command leaves the
    /// joint position, velocity or acceleration limits, and the arm never faults.
    #[test]
    fn no_command_ever_exceeds_a_joint_limit(
        folded in any::<bool>(),
        steps in prop::collection::vec((step(), prop::option::weighted(0.3, -60.0f64..60.0)), 4),
        seed in 0u64..1000,
    ) {
        let mut rig = Rig::new(if folded { FOLDED } else { EMPTY }, seed);
        let lim = ArmLimits::lwr4();
        for (step, push) in steps {
            let id = match step {
                Step::Hand(x, y, z, top, yaw, speed) => {
                    let mut f = field(goal(x, y, z, top, yaw));
                    if let Some(a) = f.attractor.as_mut() {
                        a.max_speed = speed;
                        a.max_angular_speed = 3.0 * speed;
                        a.deceleration = 2.0;
                    }
                    rig.handle.move_to(f, TaskWeights::default()).unwrap()
                }
                Step::Joints(fr, speed) => {
                    let q = JointVector::from_fn(|i, _| fr[i] * (lim.position[i] - lim.position_margin));
                    let mut g = JointGoal::new(q);
                    g.max_speed = speed;
                    g.deceleration = 20.0;
                    rig.handle.move_joints(g).unwrap()
                }
                Step::Hold => rig.handle.hold(),
            };
            if let Some(f) = push {
                rig.sim.world().push = Some(Vector3::new(f, -f, 0.5 * f));
            }
            rig.run_until_arrived(id, Duration::from_millis(1200), Duration::ZERO, |_, _| {});
            rig.sim.world().push = None;
        }
        let n = rig.log.lock().unwrap().commands.len();
        prop_assert!(n > 2000, "the missions ran ({n} commands)");
        rig.assert_within_limits();
    }
}

/// The smallest clearance of the simulator's true body (its own shapes on the true arm) from
/// `sphere` while `id` runs to arrival, for at most `limit`.
fn closest_to(
    rig: &mut Rig,
    id: u64,
    sphere: &SphereRepeller,
    limit: Duration,
) -> (f64, MotionProgress) {
    let mut closest = f64::INFINITY;
    let p = rig.run_until_arrived(id, limit, Duration::ZERO, |sim, _| {
        let w = sim.world();
        let body = rosie_drivers::body::RobotBody::of_robot(&w.truth, &w.arm.q, &w.hand.joints);
        for (_, shape) in body.parts() {
            let wit = rosie_skills::motion::witness_to_point(shape, &sphere.centre);
            closest = closest.min((sphere.centre - wit.centre).norm() - wit.radius - sphere.radius);
        }
    });
    (closest, p)
}

/// The ready move keeps clear of an obstacle it is told of: from the ready posture swung 1 rad
/// about joint 1, the straight joint-space way back sweeps the hand through a ball placed on it;
/// `move_to_ready` (told nothing) goes through, `move_to_ready_avoiding` never enters it.
/// (It does not get round it: the joint attractor pulls straight through the ball and the
/// clearance only removes the part of the velocity toward it, so the arm stops in front of it,
/// 0.35 rad short, and reports that it is not there.) The way round is the preview's:
/// `MotionPreview::preview_joints` finds the hand lifted over the ball as a way-point, and that
/// target arrives without entering the ball.
#[test]
fn the_ready_move_goes_around_a_known_obstacle() {
    let ready = MotionConfig::for_robot(&RobotModel::default()).ready.q;
    let mut swung = ready;
    swung[0] += 1.0;
    let scene = format!(
        "objects: []\nrobot: {{ arm_q: [{}] }}\n",
        swung
            .iter()
            .map(|v| format!("{v:.4}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    // The ball where the hand is half way.
    let robot = RobotModel::default();
    let mut mid = ready;
    mid[0] += 0.5;
    let mount = rosie_drivers::ik::HandMount::from_robot(&robot);
    let hand_mid = mount.hand(&robot.arm.chain(&mid)).translation.vector;
    let ball = SphereRepeller::new(hand_mid, 0.05);
    let field = VectorField {
        attractor: None,
        planes: vec![PlaneRepeller::table(TABLE)],
        spheres: vec![ball],
    };

    let mut told_nothing = Rig::new(&scene, 3);
    let id = told_nothing.handle.move_to_ready();
    let (through, _) = closest_to(&mut told_nothing, id, &ball, Duration::from_secs(8));
    assert!(
        through < 0.0,
        "the bare ready move missed the ball ({through} m): a test that cannot fail"
    );

    let mut told = Rig::new(&scene, 3);
    let id = told.handle.move_to_ready_avoiding(field.clone()).unwrap();
    let (around, p) = closest_to(&mut told, id, &ball, Duration::from_secs(12));
    assert!(around > 0.0, "went {:.1} mm into the ball", -around * 1e3);
    assert!(
        p.status != MotionStatus::Arrived || p.joint_error <= JointGoal::new(ready).tolerance,
        "{p:?}"
    );
    told.assert_within_limits();

    // Previewed, the move goes round: by the hand lifted over the ball, then to ready.
    let mut round = Rig::new(&scene, 3);
    let preview = MotionPreview::new(robot.arm.clone(), MotionConfig::for_robot(&robot)).unwrap();
    let (q, hand) = {
        let w = round.sim.world();
        (w.arm.q, w.hand.joints)
    };
    let Preview::Arrives { target, .. } = preview
        .preview_joints(&q, &hand, JointGoal::new(ready), &field)
        .unwrap()
    else {
        panic!("no way round the ball")
    };
    assert!(
        target.via.is_some(),
        "the straight move was previewed to arrive"
    );
    let id = round.handle.follow(*target).unwrap();
    let (clear, p) = closest_to(&mut round, id, &ball, Duration::from_secs(16));
    assert!(clear > 0.0, "went {:.1} mm into the ball", -clear * 1e3);
    assert_eq!(p.status, MotionStatus::Arrived, "{p:?}");
    assert!((round.sim.world().arm.q - ready).amax() < 0.02);
    round.assert_within_limits();
}
