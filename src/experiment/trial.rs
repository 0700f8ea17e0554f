//! One trial of an experiment: a scene drawn from the trial's seed, the mission tree run on the
//! simulated robot with every noise and error model on, and the outcome judged by the
//! simulator's truth — here, in the harness, and nowhere a skill can see it.

use std::time::Duration;

use rosie_executive::yaml::Document;
use rosie_executive::{BuildOptions, Notice, Observer, RunOptions, RunOutcome, Status, build};
use rosie_sim::{Scene, Simulation};
use rosie_time::Clock;
use serde::{Deserialize, Serialize};

use crate::backend::simulated;
use crate::commands::registry;
use crate::mission_log::{MissionLog, RunSettings};

use super::protocol::{HOLD_S, REGION, TRIAL_LIMIT_S};

/// Which experiment a trial belongs to, and what it is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrialKind {
    /// Table I: this library object alone on the table, lifted and held for 10 s.
    Table1(&'static str),
    /// Clearing a table of 8-12 objects in clutter: how many leave the table.
    Clutter,
    /// Carrying an object past obstacles: placed, and without a collision.
    Transport,
}

/// What a trial is: which experiment, which seed.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialSpec {
    /// Position in the whole protocol (stable across shards).
    pub index: u64,
    /// The experiment and its object.
    pub kind: TrialKind,
    /// The trial's seed: its scene, the scene's variation and every noise stream.
    pub seed: u64,
    /// Attempts the mission may make (its `attempts` input), when not the tree's own.
    pub attempts: Option<u32>,
    /// The first pinch's force (its `force` input), when not the tree's own.
    pub force: Option<f64>,
    /// Keys of the mission tree set for the trial (`--set`).
    pub inputs: Vec<(String, serde_json::Value)>,
    /// Where the trial's mission log goes, and the tree file to attach (`None`: `--no-log`).
    pub log: Option<(std::path::PathBuf, std::path::PathBuf)>,
}

/// One line of the results file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialRecord {
    /// Position in the whole protocol.
    pub index: u64,
    /// The trial's seed.
    pub seed: u64,
    /// The library object.
    pub object: String,
    /// Lifted and held for the protocol's 10 s, by the simulator's truth.
    pub success: bool,
    /// `success`, `failure` (the mission gave up), `timeout` or `error` (it could not run).
    pub outcome: String,
    /// The mission's last failure message, for a failed trial.
    pub reason: Option<String>,
    /// The longest the object was held, lifted clear of the table, without a break (s).
    pub held_s: f64,
    /// Where the object was placed: x, y (world, m) and yaw (degrees).
    pub placement: [f64; 3],
    /// Robot time the mission took (s).
    pub sim_s: f64,
    /// CPU time the trial took on its thread (s).
    pub cpu_s: f64,
    /// Every lift check's verdict beside the simulator's truth at that moment.
    #[serde(default)]
    pub lift_checks: Vec<LiftCheckTruth>,
    /// Clutter: objects on the table at the start, and how many left it.
    #[serde(default)]
    pub present: u32,
    /// Clutter: objects no longer on the table at the end.
    #[serde(default)]
    pub removed: u32,
    /// Transport: samples (every 10 ms) in which the arm, the hand or the carried object touched
    /// anything but the target and the table.
    #[serde(default)]
    pub collisions: u32,
    /// The trial's mission log, when one was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub log: Option<String>,
}

/// One lift check's verdict and what the simulator knew then.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct LiftCheckTruth {
    /// The check said the object is in the hand.
    pub said_held: bool,
    /// The simulator's truth: the object moves with the hand, clear of the table.
    pub held: bool,
}

/// A deterministic draw of the placement from the seed (splitmix64, a stream of its own so it
/// does not move with the simulator's noise streams).
fn placement(seed: u64) -> [f64; 3] {
    let mut state = seed ^ 0x7ab1_e1e5_9e37_79b9;
    let mut next = move || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let [x0, y0, x1, y1] = REGION;
    [
        x0 + (x1 - x0) * next(),
        y0 + (y1 - y0) * next(),
        360.0 * next(),
    ]
}

/// The mission's failure messages, newest last, and each lift check's verdict beside the
/// simulator's truth at the moment it was given.
#[derive(Clone)]
struct Judge {
    sim: Simulation,
    object: &'static str,
    reasons: std::sync::Arc<std::sync::Mutex<Vec<String>>>,
    lift_checks: std::sync::Arc<std::sync::Mutex<Vec<LiftCheckTruth>>>,
}

impl Observer for Judge {
    fn on_notice(&mut self, n: &Notice<'_>) {
        if let Notice::NodeError { node, message, .. } = n {
            let mut v = self.reasons.lock().unwrap_or_else(|e| e.into_inner());
            v.push(format!("{}: {message}", node.kind));
        }
    }

    /// A lift check's verdict is its `held` output (the tree must connect it); a lift check that
    /// failed for another reason (the lift out of reach) gave none.
    fn on_write(&mut self, w: &rosie_executive::Write<'_>) {
        let from_lift_check = w.node.is_some_and(|n| n.kind == "LiftCheck");
        let Some(&said_held) = w.value.as_any().downcast_ref::<bool>() else {
            return;
        };
        if from_lift_check {
            let held = self
                .sim
                .world()
                .body(self.object)
                .is_some_and(|b| b.is_held());
            self.lift_checks
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .push(LiftCheckTruth { said_held, held });
        }
    }
}

/// CPU time of the calling thread.
#[cfg(unix)]
fn thread_cpu() -> Duration {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; the call only writes it.
    let ok = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) } == 0;
    if !ok {
        return Duration::ZERO;
    }
    Duration::new(
        u64::try_from(ts.tv_sec).unwrap_or(0),
        u32::try_from(ts.tv_nsec).unwrap_or(0),
    )
}

/// CPU time of the calling thread: not measured here.
#[cfg(not(unix))]
fn thread_cpu() -> Duration {
    Duration::ZERO
}

/// The scene of a trial, the object it is about (if one), the tree's extra inputs, and where the
/// object was placed.
type Setup = (
    Scene,
    Option<&'static str>,
    Vec<(String, serde_json::Value)>,
    [f64; 3],
);

/// The objects a transport trial carries: the boxes and the can, which a pinch holds.
const CARRIED: [&str; 4] = ["soup_box", "can_of_peas", "peppermint_tea_box", "cookies"];
/// What stands in the way: the tall ones.
const IN_THE_WAY: [&str; 3] = ["assam_tea_box", "coffee_filters_big", "iced_tea"];

/// The scene a trial's seed makes.
fn setup(spec: &TrialSpec) -> Result<Setup, String> {
    let place = placement(spec.seed);
    let yaml = match spec.kind {
        TrialKind::Table1(object) => format!(
            "objects:\n  - {{ from: {object}, position: [{:.4}, {:.4}], yaw_deg: {:.1} }}\n",
            place[0], place[1], place[2]
        ),
        TrialKind::Clutter => {
            // 8-12 objects, the count drawn from the seed.
            let count = 8 + (spec.seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 61) % 5;
            format!(
                "generate: {{ count: {count}, seed: {}, clutter: true }}\n",
                spec.seed
            )
        }
        TrialKind::Transport => {
            let pick = |list: &[&'static str], salt: u64| -> &'static str {
                list[((spec.seed ^ salt).wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 40) as usize
                    % list.len()]
            };
            let (carried, a, b) = (
                pick(&CARRIED, 1),
                pick(&IN_THE_WAY, 2),
                pick(&IN_THE_WAY, 3),
            );
            // The target near the robot on its right, two tall objects between it and the place
            // on the left (the second a little further out), the place beyond them.
            format!(
                "objects:\n  - {{ name: target, from: {carried}, position: [0.55, -0.16], yaw_deg: {:.1} }}\n  - {{ name: first_obstacle, from: {a}, position: [0.58, 0.02] }}\n  - {{ name: second_obstacle, from: {b}, position: [0.70, 0.06] }}\n",
                place[2]
            )
        }
    };
    let scene = Scene::from_yaml(&yaml, "experiment trial").map_err(|e| e.to_string())?;
    Ok(match spec.kind {
        TrialKind::Table1(object) => (scene, Some(object), Vec::new(), place),
        TrialKind::Clutter => (scene, None, Vec::new(), [0.0; 3]),
        TrialKind::Transport => (
            scene,
            Some("target"),
            vec![
                ("hint".into(), serde_json::json!([0.55, -0.16, 0.80])),
                ("place".into(), serde_json::json!(TRANSPORT_PLACE)),
            ],
            [0.55, -0.16, place[2]],
        ),
    })
}

/// Where a transport trial's object is let go (robot base, m), and how near it must end (m).
const TRANSPORT_PLACE: [f64; 3] = [0.62, 0.24, 1.00];
const PLACED_WITHIN: f64 = 0.12;

/// Runs one trial of `tree` and judges it.
pub fn run_trial(tree: &Document, spec: &TrialSpec) -> TrialRecord {
    let cpu0 = thread_cpu();
    let mut record = TrialRecord {
        index: spec.index,
        seed: spec.seed,
        object: match spec.kind {
            TrialKind::Table1(o) => o.to_string(),
            TrialKind::Clutter => "clutter".into(),
            TrialKind::Transport => "transport".into(),
        },
        success: false,
        outcome: "error".into(),
        reason: None,
        held_s: 0.0,
        placement: [0.0; 3],
        sim_s: 0.0,
        cpu_s: 0.0,
        lift_checks: Vec::new(),
        present: 0,
        removed: 0,
        collisions: 0,
        log: None,
    };
    match setup(spec).and_then(|setup| mission(tree, spec, setup)) {
        Ok(m) => {
            record.placement = m.placement;
            record.lift_checks = m.checks;
            record.held_s = m.held;
            record.sim_s = m.sim_s;
            record.present = m.present;
            record.removed = m.removed;
            record.collisions = m.collisions;
            record.log = m.log;
            record.outcome = m.outcome.into();
            let why = match spec.kind {
                TrialKind::Table1(_) => {
                    record.success = m.held >= HOLD_S;
                    format!("held {:.1} s, under the protocol's {HOLD_S:.0} s", m.held)
                }
                TrialKind::Clutter => {
                    record.success = m.removed == m.present;
                    format!("{} of {} objects left the table", m.removed, m.present)
                }
                TrialKind::Transport => {
                    record.success = m.placed && m.collisions == 0;
                    if m.placed {
                        format!("placed, with {} colliding samples", m.collisions)
                    } else {
                        "not placed".to_string()
                    }
                }
            };
            if !record.success {
                record.reason = m.reason.or(Some(why));
            }
        }
        Err(e) => record.reason = Some(e),
    }
    record.cpu_s = (thread_cpu().saturating_sub(cpu0)).as_secs_f64();
    record
}

/// What a mission came to, by the simulator's truth.
struct MissionEnd {
    log: Option<String>,
    outcome: &'static str,
    held: f64,
    sim_s: f64,
    reason: Option<String>,
    checks: Vec<LiftCheckTruth>,
    placement: [f64; 3],
    present: u32,
    removed: u32,
    collisions: u32,
    placed: bool,
}

/// The mission itself, on the setup's scene, judged as it runs and at its end.
fn mission(tree: &Document, spec: &TrialSpec, setup: Setup) -> Result<MissionEnd, String> {
    let (scene, object, extra, placement) = setup;
    let log = match &spec.log {
        Some((dir, tree_file)) => {
            let name = match spec.kind {
                TrialKind::Table1(o) => format!("table1-{:04}-{o}-seed{}", spec.index, spec.seed),
                TrialKind::Clutter => format!("clutter-{:04}-seed{}", spec.index, spec.seed),
                TrialKind::Transport => format!("transport-{:04}-seed{}", spec.index, spec.seed),
            };
            let settings = RunSettings {
                command: "experiment",
                tree_file,
                scene_file: None,
                backend: "sim",
                seed: Some(spec.seed),
            };
            Some(
                MissionLog::start_named(dir, Some(&name), &settings)
                    .map_err(|e| format!("mission log: {e}"))?,
            )
        }
        None => None,
    };
    let simulated = simulated(&scene, spec.seed, log.as_ref().map(MissionLog::recorder))
        .map_err(|e| e.to_string())?;
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(|e| e.to_string())?;
    let reg = registry();
    let judge = Judge {
        sim: simulated.sim.clone(),
        object: object.unwrap_or(""),
        reasons: Default::default(),
        lift_checks: Default::default(),
    };
    let (present, on_table_at_start) = {
        let w = simulated.sim.world();
        let on: Vec<bool> = w.bodies.iter().map(|b| on_table(&w, b)).collect();
        (
            u32::try_from(on.iter().filter(|&&b| b).count()).unwrap_or(u32::MAX),
            on,
        )
    };
    let watch = Watch::new(&simulated.sim, object);
    let result = runtime.block_on(async {
        let clock: std::sync::Arc<dyn Clock> = simulated.robot.clock.clone();
        // This trial's log lines into its own log (dropped, and disconnected, with the run).
        let _lines = match &log {
            Some(log) => Some(
                log.take_thread_lines(clock.clone())
                    .map_err(|e| format!("mission log: {e}"))?,
            ),
            None => None,
        };
        let mut opts = BuildOptions::new(clock);
        let json = |v: serde_json::Value| rosie_executive::yaml::YamlValue::from_json(&v);
        // Only Table I's protocol holds for 10 s; the others hold as their trees say.
        if matches!(spec.kind, TrialKind::Table1(_)) {
            opts.inputs
                .push(("hold_s".into(), json(serde_json::json!(HOLD_S))));
        }
        if let Some(a) = spec.attempts {
            opts.inputs
                .push(("attempts".into(), json(serde_json::json!(a))));
        }
        opts.inputs
            .extend(extra.into_iter().map(|(k, v)| (k, json(v))));
        if let Some(f) = spec.force {
            opts.inputs
                .push(("force".into(), json(serde_json::json!(f))));
        }
        for (k, v) in &spec.inputs {
            opts.inputs.push((k.clone(), json(v.clone())));
        }
        opts.resource(simulated.robot.clone());
        let mut tree = build(&reg, tree, opts).map_err(|d| d.to_string())?;
        tree.observe(Box::new(judge.clone()));
        if let Some(log) = &log {
            tree.observe(Box::new(
                log.tree_observer()
                    .map_err(|e| format!("mission log: {e}"))?,
            ));
        }
        let run_opts = RunOptions {
            max_tick_period: Duration::from_millis(100),
            max_ticks: None,
        };
        if let Some(robot_log) = simulated.robot.log.clone() {
            tokio::spawn(robot_log.watch(simulated.robot.clone()));
        }
        let run = rosie_executive::run(&mut tree, &run_opts, std::future::pending::<()>());
        let limit = Duration::from_secs_f64(match spec.kind {
            TrialKind::Clutter => 4.0 * TRIAL_LIMIT_S,
            _ => TRIAL_LIMIT_S,
        });
        let both = async {
            tokio::pin!(run);
            let watching = watch.watch();
            tokio::pin!(watching);
            tokio::select! {
                biased;
                out = &mut run => out,
                never = &mut watching => match never {},
            }
        };
        let outcome = simulated.sim.drive(both, limit).await;
        // Let what was let go come to rest before it is counted.
        simulated.sim.run_for(Duration::from_secs(2));
        let sim_s = simulated.robot.clock.now().as_secs_f64();
        Ok::<_, String>((outcome, sim_s))
    });
    let _ = simulated.arm_loop.stop();
    let (outcome, sim_s) = result?;
    let word = match outcome {
        Some(RunOutcome::Finished(Status::Success)) => "success",
        Some(RunOutcome::Finished(_)) => "failure",
        Some(RunOutcome::Stopped | RunOutcome::TickLimit) | None => "timeout",
    };
    let (removed, placed) = {
        let w = simulated.sim.world();
        let removed = w
            .bodies
            .iter()
            .zip(&on_table_at_start)
            .filter(|(b, was)| **was && !on_table(&w, b))
            .count();
        let placed = object.and_then(|o| w.body(o)).is_some_and(|b| {
            let (dx, dy) = (
                b.centre_of_mass.x - TRANSPORT_PLACE[0],
                b.centre_of_mass.y - TRANSPORT_PLACE[1],
            );
            dx.hypot(dy) < PLACED_WITHIN
        });
        (u32::try_from(removed).unwrap_or(u32::MAX), placed)
    };
    let reason = judge
        .reasons
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .pop();
    let checks = judge
        .lift_checks
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .clone();
    let log = match log {
        Some(log) => {
            let mut o = std::collections::BTreeMap::new();
            o.insert("status".to_string(), word.to_string());
            o.insert(
                "held_s (truth)".to_string(),
                format!("{:.2}", watch.longest()),
            );
            if let Some(r) = &reason {
                o.insert("reason".to_string(), r.clone());
            }
            let done = log.finish(o).map_err(|e| format!("mission log: {e}"))?;
            Some(done.path.display().to_string())
        }
        None => None,
    };
    Ok(MissionEnd {
        log,
        outcome: word,
        held: watch.longest(),
        sim_s,
        reason,
        checks,
        placement,
        present,
        removed,
        collisions: watch.collisions(),
        placed,
    })
}

/// Whether a body stands on the table: its centre of mass above the top and within its outline.
fn on_table(w: &rosie_sim::World, b: &rosie_sim::Body) -> bool {
    let t = &w.table;
    let c = b.centre_of_mass;
    c.z > t.height
        && (c.x - t.center[0]).abs() < 0.5 * t.size[0]
        && (c.y - t.center[1]).abs() < 0.5 * t.size[1]
}

/// Watches the simulator's truth every 10 ms of robot time: how long the object has been held,
/// lifted clear of the table, without a break; and in how many samples the robot, or the object
/// while held, touched anything but the object and the table (a transport's collisions).
struct Watch<'a> {
    sim: &'a Simulation,
    /// The object's index among the world's bodies.
    object: Option<usize>,
    state: std::cell::Cell<(Option<Duration>, Duration, u32)>,
}

impl<'a> Watch<'a> {
    fn new(sim: &'a Simulation, object: Option<&'static str>) -> Self {
        let object = object.and_then(|o| sim.world().bodies.iter().position(|b| b.name == o));
        Self {
            sim,
            object,
            state: std::cell::Cell::new((None, Duration::ZERO, 0)),
        }
    }

    /// Samples for ever.
    async fn watch(&self) -> std::convert::Infallible {
        let clock = self.sim.clock();
        loop {
            let now = clock.now();
            let (held, collided) = {
                let w = self.sim.world();
                let k = self.object;
                let held = k.is_some_and(|k| w.bodies[k].is_held());
                let robot_hit = w.contacts.iter().any(|c| match c.touched {
                    rosie_sim::Touched::Body(i) => Some(i) != k,
                    rosie_sim::Touched::Floor => true,
                    rosie_sim::Touched::Table => false,
                });
                let carried_hit = held && k.is_some_and(|k| w.touches_another_object(k));
                (held, robot_hit || carried_hit)
            };
            let (since, longest, hits) = self.state.get();
            let hits = hits + u32::from(collided);
            self.state.set(match (held, since) {
                (true, None) => (Some(now), longest, hits),
                (true, Some(s)) => (Some(s), longest.max(now.saturating_sub(s)), hits),
                (false, _) => (None, longest, hits),
            });
            clock.sleep_until(now + Duration::from_millis(10)).await;
        }
    }

    fn longest(&self) -> f64 {
        self.state.get().1.as_secs_f64()
    }

    fn collisions(&self) -> u32 {
        self.state.get().2
    }
}
