//! `rosie replay`: run perception and grasp planning again, with the current code, on what a
//! mission log recorded — every frame perception used (`/camera/points` with
//! `/perception/result`) and every plan's inputs (`/grasp/planning`, with the robot's model
//! attached) — and say where the result differs from the recording. The way to check a fix
//! against the run that failed: replay its log after the change.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use super::Result;
use crate::output::{errln, outln};
use rosie_drivers::frames::RobotModel;
use rosie_record::messages::PointCloud;
use rosie_record::{Decode, read_attachment, read_messages};
use rosie_skills::perception::{ObjectGaussian, PerceptionConfig, perceive};
use rosie_skills::planning::plan;
use rosie_skills::recording::{MODEL_ATTACHMENT, PerceptionRecord, PlanningRecord, frame_from};

/// `rosie replay`'s arguments.
#[derive(clap::Args, Debug)]
pub struct ReplayArgs {
    /// The mission log (MCAP).
    pub file: PathBuf,
    /// Perception settings to replay with (YAML, the fields of `PerceptionConfig`; default:
    /// the shipped ones).
    #[arg(long, value_name = "FILE")]
    pub perception: Option<PathBuf>,
}

/// Differences under these count as the same (m, and cost units): the arithmetic is the same
/// code on the same inputs, so anything larger is a change.
const SAME_M: f64 = 1e-9;
const SAME_COST: f64 = 1e-6;

fn read_config(path: &Path) -> std::result::Result<PerceptionConfig, String> {
    let text = rosie_yaml::read_file(path, 1 << 20).map_err(|e| e.to_string())?;
    rosie_yaml::from_str(&text, &rosie_yaml::Limits::default())
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// How the objects moved: matched by nearest mean, the largest distance (m).
fn compare_objects(then: &[ObjectGaussian], now: &[ObjectGaussian]) -> Option<f64> {
    if then.len() != now.len() {
        return None;
    }
    let mut worst: f64 = 0.0;
    for a in then {
        let nearest = now
            .iter()
            .map(|b| (a.mean - b.mean).norm())
            .fold(f64::INFINITY, f64::min);
        worst = worst.max(nearest);
    }
    Some(worst)
}

pub fn run(args: ReplayArgs) -> Result<ExitCode> {
    let config = match args.perception.as_deref().map(read_config).transpose() {
        Ok(c) => c.unwrap_or_default(),
        Err(e) => {
            errln!("error: --perception: {e}");
            return Ok(ExitCode::from(2));
        }
    };
    let wanted = |t: &str| {
        matches!(
            t,
            "/camera/points" | "/perception/result" | "/grasp/planning"
        )
    };
    let (messages, stopped) = match read_messages(&args.file, &wanted) {
        Ok(m) => m,
        Err(e) => {
            errln!("error: {e}");
            return Ok(ExitCode::FAILURE);
        }
    };
    if let Some(why) = stopped {
        errln!("warning: the log stops early ({why}); replaying what is there");
    }
    let model: Option<RobotModel> = match read_attachment(&args.file, MODEL_ATTACHMENT) {
        Ok(Some(bytes)) => serde_json::from_slice(&bytes).ok(),
        Ok(None) => None,
        Err(e) => {
            errln!("warning: {e}: the plans cannot be replayed without the robot's model");
            None
        }
    };
    // Times on the run's clock: from the log's first message (its clock's zero).
    let start = rosie_record::read_summary(&args.file)
        .ok()
        .and_then(|s| s.span)
        .map(|(first, _)| first)
        .or_else(|| messages.first().map(|m| m.time))
        .unwrap_or(0);
    let secs = |t: u64| t.saturating_sub(start) as f64 * 1e-9;
    let (mut frames, mut frames_differ, mut plans, mut plans_differ) = (0, 0, 0, 0);
    // Each frame beside the record of the same time (the two channels' order in the file is
    // the writer's).
    let mut clouds = std::collections::HashMap::new();
    for m in messages.iter().filter(|m| m.topic == "/camera/points") {
        match PointCloud::decode(&m.data[..]) {
            Ok(c) => {
                clouds.insert(m.time, c);
            }
            Err(e) => outln!("{:>9.3}s  frame: cannot decode ({e})", secs(m.time))?,
        }
    }
    for m in &messages {
        match m.topic.as_str() {
            "/perception/result" => {
                let Ok(record) = serde_json::from_slice::<PerceptionRecord>(&m.data) else {
                    outln!(
                        "{:>9.3}s  perception: a record this version cannot read",
                        secs(m.time)
                    )?;
                    continue;
                };
                let Some(frame) = clouds
                    .get(&m.time)
                    .and_then(|c| frame_from(c, &record, Duration::from_nanos(m.time - start)))
                else {
                    outln!(
                        "{:>9.3}s  perception: its frame is not in the log",
                        secs(m.time)
                    )?;
                    continue;
                };
                frames += 1;
                let line = match perceive(&frame, &record.camera_in_robot_base, &config) {
                    Ok(now) => {
                        let plane = (now.plane.plane.normal - record.plane.normal).norm()
                            + (now.plane.plane.offset - record.plane.offset).abs();
                        match compare_objects(&record.objects, &now.objects) {
                            Some(moved) if moved <= SAME_M && plane <= SAME_M => {
                                format!("same: {} object(s)", now.objects.len())
                            }
                            Some(moved) => {
                                frames_differ += 1;
                                format!(
                                    "DIFFERS: {} object(s) as before, the farthest moved {:.1} mm; the plane by {plane:.2e}",
                                    now.objects.len(),
                                    moved * 1e3
                                )
                            }
                            None => {
                                frames_differ += 1;
                                format!(
                                    "DIFFERS: {} object(s), {} before",
                                    now.objects.len(),
                                    record.objects.len()
                                )
                            }
                        }
                    }
                    Err(e) => {
                        frames_differ += 1;
                        format!("DIFFERS: perception now fails: {e}")
                    }
                };
                outln!("{:>9.3}s  perception: {line}", secs(m.time))?;
            }
            "/grasp/planning" => {
                let Ok(record) = serde_json::from_slice::<PlanningRecord>(&m.data) else {
                    outln!(
                        "{:>9.3}s  plan: a record this version cannot read",
                        secs(m.time)
                    )?;
                    continue;
                };
                let Some(model) = &model else {
                    outln!("{:>9.3}s  plan: no robot model in the log", secs(m.time))?;
                    continue;
                };
                plans += 1;
                let now = plan(model, &record.inputs);
                let line = match (&record.outcome, &now) {
                    (Ok(then), Ok(now)) => {
                        let p = now.plan.chosen.params;
                        let same = (p.alpha - then.params.alpha).abs() <= SAME_M
                            && (p.beta - then.params.beta).abs() <= SAME_M
                            && (p.delta - then.params.delta).abs() <= SAME_M
                            && (now.plan.chosen.terms.total - then.cost).abs()
                                <= SAME_COST * then.cost.abs().max(1.0);
                        if same {
                            format!(
                                "same: alpha {:.2} beta {:+.2} delta {:.3}, cost {:.1}, {} candidates",
                                p.alpha,
                                p.beta,
                                p.delta,
                                then.cost,
                                now.plan.candidates.len()
                            )
                        } else {
                            plans_differ += 1;
                            format!(
                                "DIFFERS: alpha {:.2} beta {:+.2} delta {:.3} cost {:.1} (was alpha {:.2} beta {:+.2} delta {:.3} cost {:.1})",
                                p.alpha,
                                p.beta,
                                p.delta,
                                now.plan.chosen.terms.total,
                                then.params.alpha,
                                then.params.beta,
                                then.params.delta,
                                then.cost
                            )
                        }
                    }
                    (Err(then), Err(now)) if then == now => format!("same: no grasp ({now})"),
                    (Err(then), Ok(now)) => {
                        plans_differ += 1;
                        let p = now.plan.chosen.params;
                        format!(
                            "DIFFERS: a grasp now (alpha {:.2} beta {:+.2} delta {:.3}), none before ({then})",
                            p.alpha, p.beta, p.delta
                        )
                    }
                    (_, Err(now)) => {
                        plans_differ += 1;
                        format!("DIFFERS: no grasp now ({now})")
                    }
                };
                outln!("{:>9.3}s  plan: {line}", secs(m.time))?;
            }
            _ => {}
        }
    }
    outln!(
        "{frames} frame(s) perceived again, {frames_differ} differ; {plans} plan(s) made again, {plans_differ} differ"
    )?;
    Ok(ExitCode::SUCCESS)
}
