//! `rosie loop-jitter`: how steady the arm's 500 Hz loop is over FRI on this machine.
//!
//! Both sides of the real link, on loopback: the simulated controller (`rosie peer fri`'s
//! peer, in real time: a measurement every 2 ms of wall time, the simulated LWR-4 behind it)
//! on one thread, and the remote side the robot runs (the FRI backend in a device-paced loop
//! thread, with the full motion controller, moving between two postures every 3 s) on another.
//! The loop's lateness is how much longer than 2 ms each measurement came after the one before
//! (the peer's timing, the network and the loop's own scheduling); a missed cycle is an answer
//! that did not reach the controller within its cycle.

use std::net::SocketAddr;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::{Duration, Instant};

use rosie_drivers::arm_loop::{LoopConfig, spawn_arm_loop};
use rosie_fri::peer::{PeerConfig, PeerFaults, PeerPacing};
use rosie_fri::{ControllerPeer, FriArm, FriConfig};
use rosie_sim::{Scene, Simulation};
use rosie_skills::motion::{JointGoal, MotionConfig, motion_loop};
use rosie_time::{Clock, TokioClock};

use super::Result;
use crate::output::{errln, outln};
use crate::stop_flag::StopFlag;

/// `rosie loop-jitter`'s arguments.
#[derive(clap::Args, Debug)]
pub struct LoopJitterArgs {
    /// How long to measure.
    #[arg(long, default_value_t = 60.0)]
    pub seconds: f64,
    /// Datagram loss each way, to see the loop ride through it.
    #[arg(long, default_value_t = 0.0)]
    pub loss: f64,
}

/// Runs the measurement.
pub fn run(args: LoopJitterArgs) -> Result<ExitCode> {
    if !(args.seconds.is_finite() && args.seconds > 0.0 && args.seconds <= 86_400.0) {
        errln!("error: --seconds must be in (0, 86400]");
        return Ok(ExitCode::from(2));
    }
    if !(0.0..=1.0).contains(&args.loss) {
        errln!("error: --loss {} is not a probability in [0, 1]", args.loss);
        return Ok(ExitCode::from(2));
    }
    let stop = StopFlag::install()?;
    let sim = Simulation::new(&Scene::from_yaml("objects: []\n", "the bare table")?, 1);
    let model = sim.world().believed.clone();
    let local = SocketAddr::from(([127, 0, 0, 1], 0));
    let config = FriConfig {
        bind: local,
        ..FriConfig::default()
    };
    let socket = FriArm::bind(&config)?;
    let remote = socket.local_addr()?;
    let peer = ControllerPeer::new(PeerConfig {
        pacing: PeerPacing::RealTime(Duration::from_micros(1600)),
        faults: PeerFaults::default(),
        ..PeerConfig::lock_step(remote)
    })?;
    let control = peer.control();
    let _cycle = sim.run_arm_cycle(peer);
    // The controller runs until the remote has left command mode, whatever a signal does.
    let controller_on = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let stepping = {
        let sim = sim.clone();
        let off = controller_on.clone();
        std::thread::Builder::new()
            .name("fri-controller".into())
            .spawn(move || crate::wall_steps::step_in_real_time(&sim, &off, None))?
    };
    let clock: Arc<dyn Clock> = Arc::new(TokioClock::new());
    let fri = FriArm::connect_on(socket, config, model.arm.clone(), clock)?;
    let link = fri.link();
    // The loss begins once command mode is up: entering it needs a PERFECT link.
    if args.loss > 0.0 {
        control.set_loss(Some(args.loss));
    }
    let (mut handle, driver) = motion_loop(model.arm.clone(), MotionConfig::for_robot(&model))?;
    let arm_loop = spawn_arm_loop(
        fri,
        None,
        driver,
        LoopConfig {
            name: "fri-loop".into(),
            ..LoopConfig::default()
        },
    )?;
    errln!(
        "measuring the FRI loop for {:.0} s (the arm moves between two postures every 3 s)",
        args.seconds
    );
    let ready = MotionConfig::for_robot(&model).ready.q;
    let away = ready
        + rosie_drivers::JointVector::from_column_slice(&[0.3, 0.2, 0.0, -0.3, 0.0, 0.3, 0.0]);
    let started = Instant::now();
    let mut goals = 0u32;
    while !stop.is_set() && started.elapsed().as_secs_f64() < args.seconds {
        let goal = if goals.is_multiple_of(2) { away } else { ready };
        handle.move_joints(JointGoal::new(goal))?;
        goals += 1;
        let until = started + Duration::from_secs(3 * u64::from(goals));
        while !stop.is_set()
            && Instant::now() < until
            && started.elapsed().as_secs_f64() < args.seconds
        {
            std::thread::sleep(Duration::from_millis(20));
        }
    }
    let stats = arm_loop.stop()?;
    control.release(true);
    controller_on.store(true, std::sync::atomic::Ordering::SeqCst);
    let steps = stepping
        .join()
        .map_err(|_| "the controller thread panicked")?;
    let peer = control.report();
    let us = |d: Duration| d.as_secs_f64() * 1e6;
    let report = serde_json::json!({
        "seconds": started.elapsed().as_secs_f64(),
        "cycles": stats.cycles,
        "lateness_us": {
            "p50": us(stats.percentile(0.50)),
            "p99": us(stats.percentile(0.99)),
            "p99_9": us(stats.percentile(0.999)),
            "max": us(stats.max()),
        },
        "missed_cycles_remote": stats.missed,
        "missed_answers_controller": peer.missed,
        "controller_steps": steps.steps,
        "controller_overruns": steps.overruns,
        "link": link.report(),
    });
    outln!("{}", serde_json::to_string_pretty(&report)?)?;
    Ok(ExitCode::SUCCESS)
}
