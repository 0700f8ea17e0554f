//! `rosie check-hardware robot.yaml`: which of the robot's devices answer, and with what.
//!
//! Every check only listens and reads: the arm is watched in monitor mode (every measurement
//! answered with the mirror, command mode never requested; a controller found in command mode
//! is asked to leave it, as any remote that is not commanding must), the hand is pinged, the
//! PowerCube modules are asked for their state and range (not reset), the camera gives one
//! frame. So the command is safe to run with the robot powered and the arm free. One line per device; exit 0
//! when every device described answered, 1 otherwise.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use super::Result;
use crate::output::{errln, outln};
use crate::robot_description::RobotDescription;

/// `rosie check-hardware`'s arguments.
#[derive(clap::Args, Debug)]
pub struct CheckHardwareArgs {
    /// The robot description (robot.yaml).
    pub file: PathBuf,
    /// How long to watch the arm's and the hand's links.
    #[arg(long, default_value = "1s", value_parser = humantime::parse_duration)]
    pub watch: Duration,
}

/// One device's result.
struct Checked {
    device: &'static str,
    result: std::result::Result<String, String>,
}

/// Runs the checks.
pub fn run(args: CheckHardwareArgs) -> Result<ExitCode> {
    let desc = match RobotDescription::load(&args.file) {
        Ok(d) => d,
        Err(e) => {
            errln!("error: {e}");
            return Ok(ExitCode::FAILURE);
        }
    };
    if args.watch.is_zero() || args.watch > Duration::from_secs(3600) {
        errln!("error: --watch must be in (0 s, 1 h]");
        return Ok(ExitCode::from(2));
    }
    let mut results = Vec::new();
    if desc.arm.is_some() {
        results.push(Checked {
            device: "arm",
            result: arm(&desc, args.watch),
        });
    }
    if desc.hand.is_some() {
        results.push(Checked {
            device: "hand",
            result: hand(&desc, args.watch),
        });
    }
    if desc.pan_tilt.is_some() {
        results.push(Checked {
            device: "pan_tilt",
            result: pan_tilt(&desc),
        });
    }
    if desc.camera.is_some() {
        results.push(Checked {
            device: "camera",
            result: camera(&desc),
        });
    }
    if results.is_empty() {
        errln!("error: {}: no device described", args.file.display());
        return Ok(ExitCode::FAILURE);
    }
    let mut all = true;
    for c in &results {
        match &c.result {
            Ok(what) => outln!("{:<9} answers: {what}", c.device)?,
            Err(why) => {
                all = false;
                outln!("{:<9} FAILED: {why}", c.device)?;
            }
        }
    }
    Ok(if all {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

#[cfg(feature = "fri")]
fn arm(desc: &RobotDescription, watch: Duration) -> std::result::Result<String, String> {
    use rosie_fri::FriArm;
    let Some(config) = desc.arm.clone() else {
        return Err("not described".into());
    };
    let model = rosie_drivers::Lwr4::default();
    let clock: std::sync::Arc<dyn rosie_time::Clock> =
        std::sync::Arc::new(rosie_time::TokioClock::new());
    let socket = FriArm::bind(&config).map_err(|e| e.to_string())?;
    let mut arm = FriArm::listen_on(socket, config.clone(), model, clock)
        .map_err(|e| format!("{e} (is the KRL program running FRI with this host as remote?)"))?;
    arm.monitor_for(watch).map_err(|e| e.to_string())?;
    let m = arm.latest();
    let link = arm.link().report();
    let joints: Vec<String> = m
        .msr_jnt_pos
        .iter()
        .map(|q| format!("{:.1}", q.to_degrees()))
        .collect();
    Ok(format!(
        "FRI on {}: state {}, quality {}, control {}, drives {} (power {:#04x}), safety factor \
         {:.2}; {} measurements in {:.1} s, {} lost, {} refused; joints [{}] deg",
        config.bind,
        m.intf.state.name(),
        m.intf.quality.name(),
        m.robot.control.name(),
        if m.robot.drives_on() { "on" } else { "off" },
        m.robot.power,
        m.intf.safety_limits,
        link.received,
        watch.as_secs_f64(),
        link.lost,
        link.rejected,
        joints.join(", ")
    ))
}

#[cfg(not(feature = "fri"))]
fn arm(_: &RobotDescription, _: Duration) -> std::result::Result<String, String> {
    Err("rosie was built without the `fri` feature".into())
}

#[cfg(feature = "hand-link")]
fn hand(desc: &RobotDescription, watch: Duration) -> std::result::Result<String, String> {
    let Some(h) = &desc.hand else {
        return Err("not described".into());
    };
    let config = crate::backend::hardware::hand_config(h)?;
    rosie_hand_link::probe(&config, watch)
        .map(|r| r.to_string())
        .map_err(|e| e.to_string())
}

#[cfg(not(feature = "hand-link"))]
fn hand(_: &RobotDescription, _: Duration) -> std::result::Result<String, String> {
    Err("rosie was built without the `hand-link` feature".into())
}

#[cfg(feature = "powercube")]
fn pan_tilt(desc: &RobotDescription) -> std::result::Result<String, String> {
    let Some(p) = &desc.pan_tilt else {
        return Err("not described".into());
    };
    let config = crate::backend::hardware::powercube_config(p)?;
    let path = p.port.to_string_lossy();
    let mut transport = rosie_powercube::SerialTransport::open(&path)
        .map_err(|e| format!("{}: {e}", p.port.display()))?;
    let reports = rosie_powercube::probe(
        &mut transport,
        &[config.pan.module, config.tilt.module],
        config.answer_timeout,
    );
    let mut lines = Vec::new();
    let mut failed = false;
    for (axis, r) in ["pan", "tilt"].iter().zip(reports) {
        match r {
            Ok(r) => lines.push(format!("{axis} {r}")),
            Err(e) => {
                failed = true;
                lines.push(format!("{axis}: {e}"));
            }
        }
    }
    let text = format!("{}: {}", p.port.display(), lines.join("; "));
    if failed { Err(text) } else { Ok(text) }
}

#[cfg(not(feature = "powercube"))]
fn pan_tilt(_: &RobotDescription) -> std::result::Result<String, String> {
    Err("rosie was built without the `powercube` feature".into())
}

#[cfg(feature = "sr4000")]
fn camera(desc: &RobotDescription) -> std::result::Result<String, String> {
    let Some(c) = &desc.camera else {
        return Err("not described".into());
    };
    let config = crate::backend::hardware::sr4000_config(c)?;
    rosie_sr4000::probe(&config)
        .map(|r| r.to_string())
        .map_err(|e| e.to_string())
}

#[cfg(not(feature = "sr4000"))]
fn camera(_: &RobotDescription) -> std::result::Result<String, String> {
    Err("rosie was built without the `sr4000` feature".into())
}
