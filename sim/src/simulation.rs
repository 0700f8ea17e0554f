//! [`Simulation`]: the world, its virtual clock, and the device handles skills drive; the
//! trial a seed makes of a scene, and the robot's timing (missed arm cycles, compute charged to
//! simulated time) that the step and [`Simulation::compute`] apply.

use std::future::Future;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use rosie_drivers::HandLimits;
use rosie_drivers::arm_loop::{ArmCycle, ArmLoop, CycleFlow};
use rosie_drivers::frames::FrameTree;

use crate::compute::{ChargeMode, ComputeCharge, ComputeKind};
use crate::devices::{ArmPort, SharedWorld, SimArm, SimCamera, SimHand, SimPanTilt, lock};
use crate::error::SimError;
use crate::missed_cycles::{MissInjector, MissedCycles};
use crate::scene::Scene;
use crate::trial::Trial;
use crate::world::World;
use rosie_time::{Clock, VirtualClock};

/// The arm cycle the simulation steps, with what its loop handle sees of it (the handle knows
/// its own cycle by this `Arc`: a stale handle detaches nothing).
struct SteppedCycle {
    cycle: Box<dyn ArmCycle>,
    progress: Arc<SteppedProgress>,
}

/// What the loop handle sees of its stepped cycle, also after the cycle ended itself.
#[derive(Default)]
struct SteppedProgress {
    attached: AtomicBool,
    cycles: AtomicU64,
}

/// The attached cycle, if any. Lock order: the world first, then this slot (`step` holds the
/// world while it runs the cycle; detaching takes both in the same order).
type CycleSlot = Option<SteppedCycle>;

/// The missed-cycle stream of a seed (1-4 are the sensors and the camera unit, 5 the trial).
const MISSED_CYCLE_STREAM: u64 = 6;

/// The robot's timing: which arm cycles are missed, and what compute costs. Locked last, after
/// the world and the cycle slot, and never across an await.
struct Timing {
    misses: MissInjector,
    /// Arm cycles not run because they were missed, while a cycle was attached.
    skipped: u64,
    compute: ComputeCharge,
}

/// A running simulation. Cheap to clone (handles share the world).
///
/// Two ways to run it:
/// - **Scripted** (tests, benches, tools): call [`Simulation::step`] in a loop; give the arm's
///   500 Hz cycle to [`Simulation::run_arm_cycle`] so it runs once before every step, exactly as
///   the FRI cycle would. The simulated arm is *stepped*: no loop thread, no timer — the physics
///   step calls the cycle, so the tree, the controller and the world share one deterministic
///   schedule on the virtual clock.
/// - **Under tokio** (missions): skills await the devices' futures while
///   [`Simulation::drive`] steps the world and yields between steps, so every task woken by a
///   step runs before the next one. Use a current-thread runtime for step-for-step repeatable
///   missions.
///
/// A simulation runs one trial of its scene: `seed` draws the trial's variation
/// ([`Trial::draw`]) as well as every noise stream, so one seed is one run, step for step.
#[derive(Clone)]
pub struct Simulation {
    world: SharedWorld,
    clock: VirtualClock,
    cycle: Arc<Mutex<CycleSlot>>,
    timing: Arc<Mutex<Timing>>,
    trial: Arc<Trial>,
}

impl Simulation {
    /// A simulation of the trial `seed` makes of `scene` ([`Trial`]; the scene as written when
    /// its variation is off), whose noise is seeded by `seed` too.
    pub fn new(scene: &Scene, seed: u64) -> Self {
        let trial = Trial::draw(scene, seed);
        let mut misses = MissInjector::new(seed, MISSED_CYCLE_STREAM);
        misses.set(scene.robot.missed_cycles.as_ref());
        Self {
            world: Arc::new(parking_lot::FairMutex::new(World::new(
                &trial.apply(scene),
                seed,
            ))),
            clock: VirtualClock::new(),
            cycle: Arc::new(Mutex::new(None)),
            timing: Arc::new(Mutex::new(Timing {
                misses,
                skipped: 0,
                compute: scene.robot.compute.clone(),
            })),
            trial: Arc::new(trial),
        }
    }

    /// What this run's trial drew: each object's friction and mass factors and pose, the robot's
    /// calibration error and finger torque bias.
    pub fn trial(&self) -> &Trial {
        &self.trial
    }

    fn timing(&self) -> MutexGuard<'_, Timing> {
        self.timing.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Miss arm cycles at random from the next step on, as `settings` say (`None`: no more; a
    /// gap already begun runs out). The scene's `robot.missed_cycles` sets this at the start.
    ///
    /// Settings that make no sense (a rate outside 0-0.5, a worst case that is not a few
    /// seconds at most) are refused with the scene's own message, before anything is allocated.
    pub fn set_missed_cycles(&self, settings: Option<MissedCycles>) -> Result<(), SimError> {
        if let Some((place, message)) = settings.as_ref().and_then(MissedCycles::problem) {
            return Err(SimError::SceneInvalid {
                file: "Simulation::set_missed_cycles".into(),
                place,
                message,
            });
        }
        self.timing().misses.set(settings.as_ref());
        Ok(())
    }

    /// Miss the next `cycles` arm cycles, as a control computer stalled for `cycles` x 2 ms
    /// would: the cycle is not run, so the arm's controller gets no command in those steps.
    pub fn miss_arm_cycles(&self, cycles: u32) {
        self.timing().misses.force(cycles);
    }

    /// Arm cycles missed so far: steps in which an attached cycle did not run.
    pub fn missed_arm_cycles(&self) -> u64 {
        self.timing().skipped
    }

    /// Charge compute time as `charge` says from now on (the scene's `robot.compute` at the
    /// start).
    ///
    /// A latency that is not a finite, non-negative number of milliseconds is refused.
    pub fn set_compute_charge(&self, charge: ComputeCharge) -> Result<(), SimError> {
        if let Some((place, message)) = charge.problem() {
            return Err(SimError::SceneInvalid {
                file: "Simulation::set_compute_charge".into(),
                place,
                message,
            });
        }
        self.timing().compute = charge;
        Ok(())
    }

    /// Run `work` (perception, planning: a computation of `kind`) at once, then let its cost
    /// pass in simulated time before returning its result, as the robot's computer would take
    /// it; the world keeps stepping meanwhile under [`drive`](Simulation::drive). The cost is the
    /// scene's `robot.compute`: the kind's modelled latency by default (deterministic), the work's
    /// wall-clock time in [`ChargeMode::Measured`] (not repeatable), or nothing. The world steps
    /// in 2 ms, so the wait ends at the first step at or after the charge.
    pub async fn compute<T>(&self, kind: ComputeKind, work: impl FnOnce() -> T) -> T {
        let measured = self.timing().compute.mode == ChargeMode::Measured;
        let started = measured.then(std::time::Instant::now);
        let out = work();
        let wall = started.map(|s| s.elapsed()).unwrap_or_default();
        let charge = self.timing().compute.charge(kind, wall);
        if !charge.is_zero() {
            let deadline = self.clock.now().saturating_add(charge);
            self.clock.sleep_until(deadline).await;
        }
        out
    }

    /// Run `cycle` once per 2 ms step, before the physics, as the arm's FRI cycle, with the
    /// hand's reading of that step (none while the hand is offline), until the returned loop is
    /// stopped or dropped; stopping it takes the cycle out and the arm leaves command mode
    /// holding where it is. A second call replaces the first cycle.
    ///
    /// The cycle runs with the world locked: it talks to the rest of the program through
    /// lock-free buffers or atomics, not through this `Simulation` (calling `world()` from
    /// inside would deadlock).
    #[must_use = "dropping the loop detaches the cycle at once"]
    pub fn run_arm_cycle(&self, cycle: impl ArmCycle + 'static) -> ArmLoop {
        let progress = Arc::new(SteppedProgress::default());
        {
            let _world = lock(&self.world);
            let mut slot = self.cycle.lock().unwrap_or_else(|e| e.into_inner());
            let replaced = slot.replace(SteppedCycle {
                cycle: Box::new(cycle),
                progress: progress.clone(),
            });
            if let Some(old) = replaced {
                old.progress.attached.store(false, Ordering::SeqCst);
            }
            progress.attached.store(true, Ordering::SeqCst);
        }
        let (slot, world) = (self.cycle.clone(), self.world.clone());
        let running = progress.clone();
        ArmLoop::stepped(
            move || running.attached.load(Ordering::SeqCst),
            move || {
                // Lock order, as in `step`: the world, then the slot.
                let mut w = lock(&world);
                let mut slot = slot.lock().unwrap_or_else(|e| e.into_inner());
                if slot
                    .take_if(|c| Arc::ptr_eq(&c.progress, &progress))
                    .is_some()
                {
                    w.arm.stop_commanding();
                }
                progress.attached.store(false, Ordering::SeqCst);
                ArmLoop::stepped_stats(progress.cycles.load(Ordering::SeqCst))
            },
        )
    }

    /// Advance by one 2 ms step and wake the sleepers whose deadline passed. The attached arm
    /// cycle runs first, unless this step's cycle is missed ([`miss_arm_cycles`],
    /// `robot.missed_cycles`).
    ///
    /// [`miss_arm_cycles`]: Simulation::miss_arm_cycles
    pub fn step(&self) {
        let t = {
            let mut w = lock(&self.world);
            let mut slot = self.cycle.lock().unwrap_or_else(|e| e.into_inner());
            let missed = {
                let mut timing = self.timing();
                let missed = timing.misses.miss_this_step();
                if missed && slot.is_some() {
                    timing.skipped += 1;
                }
                missed
            };
            if let Some(attached) = slot.as_mut().filter(|_| !missed) {
                let hand = (!w.faults.hand_offline).then(|| w.hand_state());
                attached.progress.cycles.fetch_add(1, Ordering::SeqCst);
                let flow = attached
                    .cycle
                    .run_cycle(&mut ArmPort::new(&mut w), hand.as_ref());
                if flow == CycleFlow::Stop {
                    // As a loop thread ends: the cycle is gone and the arm holds.
                    attached.progress.attached.store(false, Ordering::SeqCst);
                    *slot = None;
                    w.arm.stop_commanding();
                }
            }
            drop(slot);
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
        self.drive_paced(future, limit, None).await
    }

    /// As [`drive`](Simulation::drive), but with `pace` the world's time runs at most `pace`
    /// times as fast as the wall clock (1.0: real time), so a person can watch it live. Between
    /// steps that are ahead of the wall clock the thread sleeps; a step that falls behind is not
    /// made up by skipping (the schedule stays the same step for step).
    pub async fn drive_paced<F: Future>(
        &self,
        future: F,
        limit: Duration,
        pace: Option<f64>,
    ) -> Option<F::Output> {
        let end = self.clock.now().saturating_add(limit);
        let started = (std::time::Instant::now(), self.clock.now());
        let pace = pace.filter(|p| p.is_finite() && *p > 0.0);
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
                    if let Some(pace) = pace {
                        let world = self.clock.now().saturating_sub(started.1);
                        let due = started.0 + world.div_f64(pace);
                        let now = std::time::Instant::now();
                        if due > now + Duration::from_millis(1) {
                            std::thread::sleep(due - now);
                        }
                    }
                }
            }
        }
    }

    /// The world, to inspect or rearrange. Do not hold it across a step.
    pub fn world(&self) -> crate::devices::WorldGuard<'_> {
        lock(&self.world)
    }

    /// The run's clock: a handle on the virtual clock the devices wait on, which each
    /// [`step`](Simulation::step) advances to the world's time. Give it to the tree and the skills
    /// so every stamp and timeout is in simulated time.
    pub fn clock(&self) -> VirtualClock {
        self.clock.clone()
    }

    /// The frame tree the robot believes in (nominal calibration, measured joints).
    pub fn frames(&self) -> FrameTree {
        self.world().believed_frames()
    }

    /// A handle on the arm, for an arm loop that runs on its own thread (its `read` does not
    /// wait for a step). A loop run by the simulation itself is given with
    /// [`run_arm_cycle`](Simulation::run_arm_cycle) instead.
    pub fn arm(&self) -> SimArm {
        SimArm {
            world: self.world.clone(),
            model: self.world().believed.arm.clone(),
        }
    }

    /// A handle on the hand, with the DLR-HIT hand's default limits; its moves complete as the
    /// simulation steps.
    pub fn hand(&self) -> SimHand {
        SimHand {
            world: self.world.clone(),
            clock: self.clock.clone(),
            limits: HandLimits::default(),
        }
    }

    /// A handle on the pan-tilt head, with the scene's pan and tilt ranges; its moves complete
    /// as the simulation steps.
    pub fn pan_tilt(&self) -> SimPanTilt {
        SimPanTilt {
            world: self.world.clone(),
            clock: self.clock.clone(),
            limits: self.world().pan_tilt_limits.clone(),
        }
    }

    /// A handle on the camera, with the scene's intrinsics; a capture takes one frame period
    /// of simulated time.
    pub fn camera(&self) -> SimCamera {
        SimCamera {
            world: self.world.clone(),
            clock: self.clock.clone(),
            intrinsics: self.world().camera.intrinsics.clone(),
        }
    }
}
