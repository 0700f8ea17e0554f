//! [`Simulation`]: the world, its virtual clock, and the device handles skills drive.
//!
//! Two ways to run it:
//! - **Scripted** (tests, benches, tools): call [`Simulation::step`] in a loop; give the arm's
//!   500 Hz control loop to [`Simulation::set_arm_controller`] so it runs once before every step,
//!   exactly as the FRI cycle would.
//! - **Under tokio** (missions): skills await the devices' futures while
//!   [`Simulation::drive`] steps the world and yields between steps, so every task woken by a
//!   step runs before the next one. Use a current-thread runtime for step-for-step repeatable
//!   missions.

use std::future::Future;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use rosie_drivers::{Arm, FrameTree, HandLimits};

use crate::devices::{ArmPort, SharedWorld, SimArm, SimCamera, SimHand, SimPanTilt, lock};
use crate::scene::Scene;
use crate::world::World;
use rosie_time::{Clock, VirtualClock};

/// The per-step arm controller.
pub type ArmController = Box<dyn FnMut(&mut dyn Arm) + Send>;

/// A running simulation. Cheap to clone (handles share the world).
#[derive(Clone)]
pub struct Simulation {
    world: SharedWorld,
    clock: VirtualClock,
    controller: Arc<Mutex<Option<ArmController>>>,
}

impl Simulation {
    /// A simulation of `scene` whose noise is seeded by `seed`.
    pub fn new(scene: &Scene, seed: u64) -> Self {
        Self {
            world: Arc::new(Mutex::new(World::new(scene, seed))),
            clock: VirtualClock::new(),
            controller: Arc::new(Mutex::new(None)),
        }
    }

    /// Run `controller` once per 2 ms step, before the physics, as the arm's FRI cycle. It runs
    /// with the world locked: talk to the rest of the program through channels or atomics, not
    /// through this `Simulation` (calling `world()` from inside would deadlock).
    pub fn set_arm_controller(&self, controller: impl FnMut(&mut dyn Arm) + Send + 'static) {
        *self.controller.lock().unwrap_or_else(|e| e.into_inner()) = Some(Box::new(controller));
    }

    /// Advance by one 2 ms step and wake the sleepers whose deadline passed.
    pub fn step(&self) {
        let t = {
            let mut w = lock(&self.world);
            if let Some(c) = self
                .controller
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .as_mut()
            {
                c(&mut ArmPort::new(&mut w));
            }
            w.step();
            w.time
        };
        self.clock.advance_to(t);
    }

    /// Advance by `duration` (rounded up to whole steps) without yielding.
    pub fn run_for(&self, duration: Duration) {
        let end = self.clock.now().saturating_add(duration);
        while self.clock.now() < end {
            self.step();
        }
    }

    /// Run `future` (a skill awaiting the devices) while stepping the world, for at most `limit`
    /// of virtual time. `None` when the limit passed first.
    pub async fn drive<F: Future>(&self, future: F, limit: Duration) -> Option<F::Output> {
        let end = self.clock.now().saturating_add(limit);
        let mut future = std::pin::pin!(future);
        loop {
            tokio::select! {
                biased;
                out = &mut future => return Some(out),
                _ = tokio::task::yield_now() => {
                    if self.clock.now() >= end {
                        return None;
                    }
                    self.step();
                }
            }
        }
    }

    /// The world, to inspect or rearrange. Do not hold it across a step.
    pub fn world(&self) -> MutexGuard<'_, World> {
        lock(&self.world)
    }

    pub fn clock(&self) -> VirtualClock {
        self.clock.clone()
    }

    /// The frame tree the robot believes in (nominal calibration, measured joints).
    pub fn frames(&self) -> FrameTree {
        self.world().believed_frames()
    }

    pub fn arm(&self) -> SimArm {
        SimArm {
            world: self.world.clone(),
            model: self.world().believed.arm.clone(),
        }
    }

    pub fn hand(&self) -> SimHand {
        SimHand {
            world: self.world.clone(),
            clock: self.clock.clone(),
            limits: HandLimits::default(),
        }
    }

    pub fn pan_tilt(&self) -> SimPanTilt {
        SimPanTilt {
            world: self.world.clone(),
            clock: self.clock.clone(),
            limits: self.world().pan_tilt_limits.clone(),
        }
    }

    pub fn camera(&self) -> SimCamera {
        SimCamera {
            world: self.world.clone(),
            clock: self.clock.clone(),
            intrinsics: self.world().camera.intrinsics.clone(),
        }
    }
}
