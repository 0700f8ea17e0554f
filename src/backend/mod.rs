//! The backend a run drives: which robot the skills get.
//!
//! `none` runs built-in nodes and test doubles only (no robot resource: a robot skill in the
//! tree fails at load, naming itself). `sim` builds the simulated robot and hands its [`Robot`]
//! to the build; the tree then runs on the simulator's virtual clock, inside the simulation's
//! drive loop, so robot time runs as fast as the CPU allows. The real robot's backends join
//! here, each behind a cargo feature.

pub mod hardware;
#[cfg(all(feature = "fri", feature = "hand-link", feature = "powercube"))]
pub mod loopback;

use std::sync::Arc;

use rosie_drivers::arm_loop::ArmLoop;
use rosie_sim::{ComputeKind, Scene, Simulation};
use rosie_skills::compute::{Compute, Work, WorkFuture, WorkKind};
use rosie_skills::motion::{ArmTap, MotionConfig, MotionError, motion_loop};
use rosie_skills::recording::RobotLog;
use rosie_skills::{ArmMotion, Robot};

/// Which robot a run drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    /// No robot: built-in nodes and test doubles only.
    None,
    /// The built-in simulator.
    Sim,
    /// The built-in simulator behind the real robot's protocols on loopback: FRI, the hand
    /// link and the PowerCube bus, each against a simulated peer.
    #[cfg(all(feature = "fri", feature = "hand-link", feature = "powercube"))]
    Loopback,
}

impl Backend {
    /// Whether the backend runs the simulator (and so takes `--scene` and `--seed`).
    pub fn simulates(self) -> bool {
        !matches!(self, Backend::None)
    }

    /// The name `--backend` takes.
    pub fn name(self) -> &'static str {
        match self {
            Backend::None => "none",
            Backend::Sim => "sim",
            #[cfg(all(feature = "fri", feature = "hand-link", feature = "powercube"))]
            Backend::Loopback => "loopback",
        }
    }
}

/// The simulator's compute executor: the work runs inline, between two steps, and its modelled
/// cost then passes in simulated time while the world steps on (`Simulation::compute`).
pub(crate) struct SimCompute(pub(crate) Simulation);

impl Compute for SimCompute {
    fn run(&self, kind: WorkKind, work: Work) -> WorkFuture {
        let sim = self.0.clone();
        let kind = match kind {
            WorkKind::Perception => ComputeKind::Perception,
            WorkKind::GraspPlanning => ComputeKind::GraspPlanning,
            WorkKind::ReachQuery => ComputeKind::ReachQuery,
        };
        Box::pin(async move {
            sim.compute(kind, work).await;
            Ok(())
        })
    }
}

/// A simulation and the robot skills see in it.
pub struct Simulated {
    /// The world, stepped by the run's drive loop.
    pub sim: Simulation,
    /// The driver handles on it, as skills get them.
    pub robot: Arc<Robot>,
    /// The arm controller's cycle, stepped by the physics while this lives: the backend's, not
    /// a skill's.
    pub arm_loop: ArmLoop,
}

/// The simulated robot in the trial `seed` makes of `scene` (its noise seeded by `seed` too): the
/// arm's controller stepped by the physics, the device handles, the believed model and the
/// virtual clock.
pub fn simulated(
    scene: &Scene,
    seed: u64,
    log: Option<&rosie_record::Recorder>,
) -> Result<Simulated, SimulatedError> {
    let sim = Simulation::new(scene, seed);
    let model = sim.world().believed.clone();
    let (handle, mut driver) = motion_loop(model.arm.clone(), MotionConfig::for_robot(&model))?;
    let robot_log = match log {
        Some(rec) => {
            driver.record_to(ArmTap::new(rec)?);
            Some(RobotLog::new(rec, &model)?)
        }
        None => None,
    };
    let arm_loop = sim.run_arm_cycle(driver);
    let robot = Robot {
        arm: ArmMotion::new(handle),
        hand: Arc::new(sim.hand()),
        pan_tilt: Arc::new(sim.pan_tilt()),
        camera: Arc::new(sim.camera()),
        model,
        clock: Arc::new(sim.clock()),
        compute: Arc::new(SimCompute(sim.clone())),
        log: robot_log,
    };
    Ok(Simulated {
        sim,
        robot: Arc::new(robot),
        arm_loop,
    })
}

/// Why the simulated robot could not be built.
#[derive(Debug, thiserror::Error)]
pub enum SimulatedError {
    /// The motion controller refused the robot's model.
    #[error(transparent)]
    Motion(#[from] MotionError),
    /// The mission log's channels could not be made.
    #[error("mission log: {0}")]
    Log(#[from] rosie_record::RecordError),
}
