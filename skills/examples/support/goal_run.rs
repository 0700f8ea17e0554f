//! The goal benchmark's run (issue 13), shared by `examples/reach_benchmark.rs`, which prints
//! it, and `tests/reach_goals.rs`, which holds it to the figures. What it measures is
//! on the example.

#![allow(dead_code)] // the test reads fewer of the figures than the example prints

use std::f64::consts::{FRAC_PI_2, PI};
use std::time::{Duration, Instant};

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rosie_drivers::body::{BodyPart, PartShape, RobotBody};
use rosie_drivers::ik::{HandMount, TaskWeights};
use rosie_sim::{Scene, Simulation};
use rosie_skills::motion::{
    Attractor, MotionConfig, MotionStatus, PlaneRepeller, Preview, Pursuit, PursuitState,
    SphereRepeller, VectorField,
};
use rosie_time::Clock;

use super::draw::Draw;

/// The arm time a goal may take.
pub const LIMIT: Duration = Duration::from_secs(12);
/// Arrived within this distance (m) ...
pub const ARRIVAL_DISTANCE: f64 = 0.005;
/// ... and this angle (rad): 2 degrees.
pub const ARRIVAL_ANGLE: f64 = 2.0 * PI / 180.0;

/// One goal of the draw.
pub struct Goal {
    /// The hand's goal pose (world).
    pub palm: Isometry3<f64>,
    /// Palm-down (else sideways).
    pub top: bool,
    /// The known obstacle beside it, if any.
    pub obstacle: Option<SphereRepeller>,
}

/// The `n` goals of `seed`'s draw over a table whose top is at `table` (m): what the example's
/// doc lists.
pub fn goals(n: usize, seed: u64, table: f64) -> Vec<Goal> {
    let mut d = Draw(seed);
    (0..n)
        .map(|k| {
            let top = k % 2 == 0;
            let (x, y, h) = (
                d.range(0.45, 0.85),
                d.range(-0.35, 0.35),
                d.range(0.05, 0.35),
            );
            let rotation = if top {
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), d.range(-FRAC_PI_2, FRAC_PI_2))
                    * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), PI)
            } else {
                let yaw = d.range(-35.0, 35.0).to_radians();
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
                    * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), FRAC_PI_2)
            };
            let palm = Isometry3::from_parts(Translation3::new(x, y, table + h), rotation);
            // 28 in 100 beside an obstacle.
            let obstacle = (d.next() < 0.28).then(|| {
                let r = d.range(0.05, 0.10);
                let gap = d.range(0.04, 0.10);
                let a = d.range(-PI, PI);
                let c = palm.translation.vector + Vector3::new(a.cos(), a.sin(), 0.0) * (r + gap);
                SphereRepeller::new(Vector3::new(c.x, c.y, c.z.max(table + r)), r)
            });
            Goal {
                palm,
                top,
                obstacle,
            }
        })
        .collect()
}

/// Whether the hand alone (palm box and fingers, as the controller's body model has them) at
/// the goal pose cuts the table or the obstacle: a goal no arm could take.
pub fn hand_collides(
    model: &rosie_drivers::frames::RobotModel,
    hand: &rosie_drivers::HandJoints,
    palm: &Isometry3<f64>,
    sphere: Option<&SphereRepeller>,
    table: f64,
) -> bool {
    // Any chain: only the hand's parts are looked at, placed by the palm pose.
    let chain = model.arm.chain(&rosie_drivers::JointVector::zeros());
    let flange_in_world = palm * model.palm_in_flange.inverse();
    let arm_base_in_frame = flange_in_world * chain.flange.inverse();
    let body = RobotBody::pose(
        &arm_base_in_frame,
        &chain,
        &model.palm_in_flange,
        &model.links,
        &rosie_drivers::body::HandShape::new(&model.hand, hand),
    );
    penetration(&body, sphere, table, BodyPart::on_hand).0 > 0.0
}

/// How deep (m, positive inside) any of the `parts` of `body` is inside the sphere or below the
/// plane `z = table`, and which part and which of the two.
pub fn penetration(
    body: &RobotBody,
    sphere: Option<&SphereRepeller>,
    table: f64,
    parts: impl Fn(BodyPart) -> bool,
) -> (f64, BodyPart, bool) {
    let mut deepest = (f64::NEG_INFINITY, BodyPart::Palm, false);
    for (part, shape) in body.parts().filter(|(part, _)| parts(*part)) {
        let (low, radius) = match shape {
            PartShape::Capsule(c) => (c.a.z.min(c.b.z), c.radius),
            PartShape::Cuboid(b) => (
                b.corners().iter().map(|p| p.z).fold(f64::MAX, f64::min),
                0.0,
            ),
        };
        let into_table = table - (low - radius);
        if into_table > deepest.0 {
            deepest = (into_table, part, false);
        }
        if let Some(s) = sphere {
            let w = rosie_skills::motion::witness_to_point(shape, &s.centre);
            let into = s.radius + w.radius - (s.centre - w.centre).norm();
            if into > deepest.0 {
                deepest = (into, part, true);
            }
        }
    }
    deepest
}

/// The `p` quantile (0-1) of `v`, by rank (`v` sorted in place); NaN for none.
pub fn percentile(v: &mut [f64], p: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

/// What a run is asked to do.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Goals, one after another.
    pub goals: usize,
    /// Seed of the draw and of the simulation.
    pub seed: u64,
    /// Start from the ready posture rather than folded beside the table.
    pub ready: bool,
    /// Print every goal, and where a part enters something.
    pub verbose: bool,
    /// Also run the plain field on the goals the preview calls unreachable.
    pub try_unreachable: bool,
    /// Print the progress of this goal every 100 ms.
    pub trace: Option<usize>,
    /// The controller's braking delay and deceleration (m/s²) instead of its defaults
    /// (`MotionConfig::braking_delay`, `braking_deceleration`).
    pub braking: Option<(Duration, f64)>,
}

/// The figures of a run.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    /// Goals beside an obstacle.
    pub near: usize,
    /// Goals the preview called reachable.
    pub reachable: usize,
    /// Of those, arrived within 5 mm and 2 degrees.
    pub arrived: usize,
    /// Unreachable goals by the preview's reason.
    pub shortfalls: std::collections::BTreeMap<String, usize>,
    /// Unreachable goals whose hand alone at the goal cuts the table or the obstacle.
    pub hand_infeasible: usize,
    /// With `try_unreachable`: unreachable goals tried, and arrived at anyway.
    pub unreachable_tried: usize,
    /// See `unreachable_tried`.
    pub unreachable_arrived: usize,
    /// Arm time to arrive (s), per arrival.
    pub times: Vec<f64>,
    /// Hand error at arrival as the robot measures it (mm).
    pub errors: Vec<f64>,
    /// The true hand's error at arrival (mm).
    pub true_errors: Vec<f64>,
    /// Wall time of each preview (ms).
    pub preview_ms: Vec<f64>,
    /// Deepest any part of the true body went into the obstacle or the table (m; negative:
    /// the smallest clearance).
    pub deepest: f64,
    /// Goals called reachable and not arrived at.
    pub missed: Vec<usize>,
    /// Re-previews after a stall.
    pub replans: usize,
}

/// Run the goals of `o`.
pub fn run(o: &RunOptions) -> Result<Summary, Box<dyn std::error::Error>> {
    let trace_every: u128 = std::env::var("TRACE_MS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(100);
    let (n, seed, ready, verbose, try_unreachable, trace) = (
        o.goals,
        o.seed,
        o.ready,
        o.verbose,
        o.try_unreachable,
        o.trace,
    );
    let yaml = if ready {
        "objects: []\nrobot: { arm_q: [0.0, -0.4, 0.0, 1.5, 0.0, -1.0, 0.0] }\n"
    } else {
        "objects: []\n"
    };
    let scene = Scene::from_yaml(yaml, "reach_benchmark")?;
    let sim = Simulation::new(&scene, seed);
    let (believed, table) = {
        let w = sim.world();
        (w.believed.clone(), w.table.height)
    };
    let mut config = MotionConfig::for_robot(&believed);
    if let Some((delay, deceleration)) = o.braking {
        config.braking_delay = delay;
        config.braking_deceleration = deceleration;
    }
    let (preview, mut handle, _arm_loop) = super::arm_rig::drive(&sim, &believed, config)?;
    let mount = HandMount::from_robot(&believed);

    let (mut reachable, mut arrived, mut near) = (0, 0, 0);
    let mut shortfalls = std::collections::BTreeMap::<String, usize>::new();
    let (mut times, mut errors, mut true_errors) = (Vec::new(), Vec::new(), Vec::new());
    let mut preview_ms = Vec::new();
    let mut deepest = f64::NEG_INFINITY;
    let mut missed = Vec::new();
    let mut replans = 0;
    let (mut hand_infeasible, mut unreachable_arrived, mut unreachable_tried) = (0, 0, 0);
    for (k, g) in goals(n, seed, table).iter().enumerate() {
        near += usize::from(g.obstacle.is_some());
        let field = VectorField {
            attractor: Some(Attractor::new(g.palm)),
            planes: vec![PlaneRepeller::table(table)],
            spheres: g.obstacle.iter().copied().collect(),
        };
        // What the robot measures (the arm's and the hand's readings), as a skill would.
        let (q, hand) = {
            let w = sim.world();
            (w.arm_state().q, w.hand_state().joints)
        };
        let started = Instant::now();
        let p = preview.preview(&q, &hand, &field, &TaskWeights::default())?;
        preview_ms.push(started.elapsed().as_secs_f64() * 1e3);
        let infeasible = hand_collides(&believed, &hand, &g.palm, g.obstacle.as_ref(), table);
        let Preview::Arrives {
            time: previewed, ..
        } = p
        else {
            hand_infeasible += usize::from(infeasible);
            if try_unreachable && !infeasible {
                // Would the plain field have got there anyway? (Not counted in the figures
                // above: it may enter the obstacle, which is why the preview refused it.)
                unreachable_tried += 1;
                let id = handle.move_to(field.clone(), TaskWeights::default())?;
                let t0 = sim.clock().now();
                while sim.clock().now() - t0 < LIMIT {
                    sim.run_for(Duration::from_millis(10));
                    let pr = handle.progress();
                    if pr.target == id && pr.status == MotionStatus::Arrived {
                        unreachable_arrived += 1;
                        if verbose {
                            println!("goal {k:3}: called unreachable, but the field arrived");
                        }
                        break;
                    }
                }
            }
            if let Preview::Unreachable {
                why,
                closest,
                rollouts,
            } = p
            {
                *shortfalls.entry(format!("{why:?}")).or_default() += 1;
                if verbose {
                    println!(
                        "goal {k:3} {} unreachable: {why:?} after {rollouts} rollouts, closest {:.1} mm {:.1} deg",
                        if g.top { "top " } else { "side" },
                        closest.0 * 1e3,
                        closest.1.to_degrees()
                    );
                }
            }
            continue;
        };
        reachable += 1;
        // As a skill pursues a goal: the same preview again (deterministic, so the same
        // target), followed, and previewed afresh from where the arm stalls, twice at most.
        let mut pursuit = match Pursuit::start(
            &preview,
            &mut handle,
            &q,
            &hand,
            field.clone(),
            TaskWeights::default(),
            2,
        )? {
            Ok(p) => p,
            Err(why) => return Err(format!("goal {k}: previewed twice, {why:?} once").into()),
        };
        let t0 = sim.clock().now();
        let mut status = PursuitState::Moving;
        while sim.clock().now() - t0 < LIMIT {
            sim.run_for(Duration::from_millis(10));
            let w = sim.world();
            let body = RobotBody::of_robot(&w.truth, &w.arm.q, &w.hand.joints);
            let (depth, part, sphere) = penetration(&body, g.obstacle.as_ref(), table, |_| true);
            let q_now = w.arm_state().q;
            drop(w);
            let pr = handle.progress();
            if depth > 0.0 && verbose {
                println!(
                    "  goal {k}: {part:?} {:.1} mm into the {} at {:.2} s ({:?}, the controller's clearance {:.1} mm)",
                    depth * 1e3,
                    if sphere { "obstacle" } else { "table" },
                    (sim.clock().now() - t0).as_secs_f64(),
                    pr.phase,
                    pr.clearance * 1e3
                );
            }
            deepest = deepest.max(depth);
            if trace == Some(k) && (sim.clock().now() - t0).as_millis() % trace_every < 10 {
                // Where the arm is commanded to against where it is: the table clearance of each.
                let w = sim.world();
                let cmd = RobotBody::of_robot(&w.believed, &w.arm.command.q, &w.hand.joints);
                let table_only = VectorField {
                    attractor: None,
                    planes: vec![PlaneRepeller::table(table)],
                    spheres: vec![],
                };
                println!(
                    "  commanded body's table clearance {:.1} mm, true depth {:.1} mm",
                    table_only.clearance(&cmd) * 1e3,
                    depth * 1e3
                );
                drop(w);
                println!(
                    "  {:.2} s {:?} {:?} {:.1} mm {:.2} deg clearance {:.1} mm sigma {:.3} lead {:.3} q {:.2?}",
                    (sim.clock().now() - t0).as_secs_f64(),
                    pr.status,
                    pr.phase,
                    pr.distance * 1e3,
                    pr.angle.to_degrees(),
                    pr.clearance * 1e3,
                    pr.sigma_min,
                    pr.lead,
                    q_now.as_slice()
                );
            }
            status = pursuit.poll(&preview, &mut handle, &q_now)?;
            // Held back with nothing there (the arm lagging its commands on a fast move, which
            // the monitor cannot tell from a push): keep going, as the benchmark has no
            // contacts to back off from.
            if !matches!(status, PursuitState::Moving | PursuitState::Blocked(_)) {
                break;
            }
        }
        replans += pursuit.replans;
        let via = matches!(&p, Preview::Arrives { target, .. } if target.via.is_some());
        let elapsed = sim.clock().now() - t0;
        sim.run_for(Duration::from_millis(300));
        let w = sim.world();
        let believed_hand = mount.hand(&w.believed.arm.chain(&w.arm_state().q));
        let true_hand = w.geometry.palm_in_world;
        drop(w);
        let err = |h: &Isometry3<f64>| {
            (
                (h.translation.vector - g.palm.translation.vector).norm(),
                (h.rotation.inverse() * g.palm.rotation).angle(),
            )
        };
        let (e, a) = err(&believed_hand);
        let (te, ta) = err(&true_hand);
        let ok = e <= ARRIVAL_DISTANCE && a <= ARRIVAL_ANGLE;
        if ok {
            arrived += 1;
            times.push(elapsed.as_secs_f64());
            errors.push(e * 1e3);
            true_errors.push(te * 1e3);
        } else {
            missed.push(k);
        }
        if verbose || !ok {
            println!(
                "goal {k:3} {} at {:.0} mm {}{} {:?} in {:.2} s (previewed {:.2} s): {:.1} mm {:.2} deg (true {:.1} mm {:.2} deg)",
                if g.top { "top " } else { "side" },
                (g.palm.translation.z - table) * 1e3,
                if g.obstacle.is_some() {
                    "obstacle "
                } else {
                    ""
                },
                if via { "via" } else { "field" },
                match status {
                    PursuitState::Arrived(_) => "arrived".to_string(),
                    other => format!("{other:?}"),
                },
                elapsed.as_secs_f64(),
                previewed.as_secs_f64(),
                e * 1e3,
                a.to_degrees(),
                te * 1e3,
                ta.to_degrees()
            );
        }
    }
    Ok(Summary {
        near,
        reachable,
        arrived,
        shortfalls,
        hand_infeasible,
        unreachable_tried,
        unreachable_arrived,
        times,
        errors,
        true_errors,
        preview_ms,
        deepest,
        missed,
        replans,
    })
}
