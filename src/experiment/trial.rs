//! One trial of an experiment: a scene drawn from the trial's seed, the mission tree run on the
//! simulated robot with every noise and error model on, and the outcome judged by the
//! simulator's truth — here, in the harness, and nowhere a skill can see it.

use std::path::Path;
use std::time::Duration;

use rosie_executive::{BuildOptions, Notice, Observer, RunOptions, RunOutcome, Status, load};
use rosie_sim::{Scene, Simulation};
use rosie_time::Clock;
use serde::{Deserialize, Serialize};

use crate::backend::simulated;
use crate::commands::registry;

use super::protocol::{HOLD_S, REGION, TRIAL_LIMIT_S};

/// What a trial is: which object, which seed, which tree.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TrialSpec {
    /// Position in the whole protocol (stable across shards).
    pub index: u64,
    /// The library object.
    pub object: &'static str,
    /// The trial's seed: its placement, the scene's variation and every noise stream.
    pub seed: u64,
    /// Attempts the mission may make (its `attempts` input).
    pub attempts: u32,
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

    fn on_transition(&mut self, t: &rosie_executive::Transition<'_>) {
        let done = matches!(t.to, Status::Success | Status::Failure);
        if t.node.kind == "LiftCheck" && t.from == Status::Running && done {
            let held = self.sim.world().body(self.object).is_some_and(|b| b.is_held());
            self.lift_checks
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .push(LiftCheckTruth {
                    said_held: t.to == Status::Success,
                    held,
                });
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

/// Runs one trial of `tree` and judges it.
pub fn run_trial(tree: &Path, spec: &TrialSpec) -> TrialRecord {
    let cpu0 = thread_cpu();
    let place = placement(spec.seed);
    let mut record = TrialRecord {
        index: spec.index,
        seed: spec.seed,
        object: spec.object.to_string(),
        success: false,
        outcome: "error".into(),
        reason: None,
        held_s: 0.0,
        placement: place,
        sim_s: 0.0,
        cpu_s: 0.0,
        lift_checks: Vec::new(),
    };
    match mission(tree, spec, place) {
        Ok((outcome, held, sim_s, reason, checks)) => {
            record.lift_checks = checks;
            record.held_s = held;
            record.sim_s = sim_s;
            record.success = held >= HOLD_S;
            record.outcome = outcome.into();
            if !record.success {
                record.reason = reason.or_else(|| {
                    Some(format!(
                        "held {held:.1} s, under the protocol's {HOLD_S:.0} s"
                    ))
                });
            }
        }
        Err(e) => record.reason = Some(e),
    }
    record.cpu_s = (thread_cpu().saturating_sub(cpu0)).as_secs_f64();
    record
}

/// The mission itself: its outcome word, the longest hold (s), its robot time (s) and its last
/// failure message.
fn mission(
    tree: &Path,
    spec: &TrialSpec,
    place: [f64; 3],
) -> Result<(&'static str, f64, f64, Option<String>, Vec<LiftCheckTruth>), String> {
    let scene = Scene::from_yaml(
        &format!(
            "objects:\n  - {{ from: {}, position: [{:.4}, {:.4}], yaw_deg: {:.1} }}\n",
            spec.object, place[0], place[1], place[2]
        ),
        "experiment trial",
    )
    .map_err(|e| e.to_string())?;
    let simulated = simulated(&scene, spec.seed).map_err(|e| e.to_string())?;
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(|e| e.to_string())?;
    let reg = registry();
    let judge = Judge {
        sim: simulated.sim.clone(),
        object: spec.object,
        reasons: Default::default(),
        lift_checks: Default::default(),
    };
    let result = runtime.block_on(async {
        let clock: std::sync::Arc<dyn Clock> = simulated.robot.clock.clone();
        let mut opts = BuildOptions::new(clock);
        let json = |v: serde_json::Value| rosie_executive::yaml::YamlValue::from_json(&v);
        opts.inputs = vec![
            ("hold_s".into(), json(serde_json::json!(HOLD_S))),
            ("attempts".into(), json(serde_json::json!(spec.attempts))),
        ];
        opts.resource(simulated.robot.clone());
        let mut tree = load(&reg, tree, opts).map_err(|d| d.to_string())?;
        tree.observe(Box::new(judge.clone()));
        let run_opts = RunOptions {
            max_tick_period: Duration::from_millis(100),
            max_ticks: None,
        };
        let run = rosie_executive::run(&mut tree, &run_opts, std::future::pending::<()>());
        let held = HoldWatch::new(&simulated.sim, spec.object);
        let limit = Duration::from_secs_f64(TRIAL_LIMIT_S);
        let both = async {
            tokio::pin!(run);
            let watch = held.watch();
            tokio::pin!(watch);
            tokio::select! {
                biased;
                out = &mut run => out,
                never = &mut watch => match never {},
            }
        };
        let outcome = simulated.sim.drive(both, limit).await;
        let sim_s = simulated.robot.clock.now().as_secs_f64();
        Ok::<_, String>((outcome, held.longest(), sim_s))
    });
    let _ = simulated.arm_loop.stop();
    let (outcome, held, sim_s) = result?;
    let word = match outcome {
        Some(RunOutcome::Finished(Status::Success)) => "success",
        Some(RunOutcome::Finished(_)) => "failure",
        Some(RunOutcome::Stopped | RunOutcome::TickLimit) | None => "timeout",
    };
    let reason = judge.reasons.lock().unwrap_or_else(|e| e.into_inner()).pop();
    let checks = judge.lift_checks.lock().unwrap_or_else(|e| e.into_inner()).clone();
    Ok((word, held, sim_s, reason, checks))
}

/// Watches the simulator's truth: how long the object has been held, lifted clear of the table,
/// without a break.
struct HoldWatch<'a> {
    sim: &'a Simulation,
    object: &'static str,
    state: std::cell::Cell<(Option<Duration>, Duration)>,
}

impl<'a> HoldWatch<'a> {
    fn new(sim: &'a Simulation, object: &'static str) -> Self {
        Self {
            sim,
            object,
            state: std::cell::Cell::new((None, Duration::ZERO)),
        }
    }

    /// Samples every 10 ms of robot time, for ever.
    async fn watch(&self) -> std::convert::Infallible {
        let clock = self.sim.clock();
        loop {
            let now = clock.now();
            let held = self
                .sim
                .world()
                .body(self.object)
                .is_some_and(|b| b.is_held());
            let (since, longest) = self.state.get();
            self.state.set(match (held, since) {
                (true, None) => (Some(now), longest),
                (true, Some(s)) => (Some(s), longest.max(now.saturating_sub(s))),
                (false, _) => (None, longest),
            });
            clock.sleep_until(now + Duration::from_millis(10)).await;
        }
    }

    fn longest(&self) -> f64 {
        self.state.get().1.as_secs_f64()
    }
}
