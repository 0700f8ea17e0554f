//! The simulated devices behind the driver traits. Each handle shares the world with the
//! [`Simulation`](crate::Simulation); the async methods wait on the virtual clock, so they
//! complete only as the simulation steps.

use std::future::Future;
use std::sync::Arc;

use parking_lot::{FairMutex, FairMutexGuard};
use std::time::Duration;

use rosie_drivers::arm_loop::Pacing;
use rosie_drivers::{
    ARM_CYCLE, Arm, ArmState, CameraIntrinsics, DriverError, DriverFuture, HandCommand, HandLimits,
    HandState, JointCommand, Lwr4, PanTilt, PanTiltLimits, PanTiltState, RangeCamera, RangeFrame,
};

use crate::world::{Faults, STEP, World};
use rosie_time::{Clock, VirtualClock};

pub(crate) type SharedWorld = Arc<FairMutex<World>>;

/// The world, locked ([`Simulation::world`](crate::Simulation::world)).
pub type WorldGuard<'a> = FairMutexGuard<'a, World>;

pub(crate) fn lock(world: &SharedWorld) -> WorldGuard<'_> {
    world.lock()
}

fn offline(device: &'static str) -> DriverError {
    DriverError::ConnectionLost {
        device,
        reason: "simulated fault".into(),
    }
}

impl World {
    /// The arm's measurement, with the controller's torque noise. Pure: the noise of a cycle is
    /// drawn once, in [`World::step`], so reading the arm any number of times changes nothing.
    pub fn arm_state(&self) -> ArmState {
        let torque_measured =
            self.arm.torque_motor + self.arm.torque_gravity + self.arm.noise_measured;
        let torque_external = self.arm.torque_external + self.arm.noise_external;
        ArmState {
            stamp: self.time,
            q: self.arm.q,
            q_commanded: self.arm.command.q,
            torque_measured,
            torque_external,
            commanding: self.arm.fault.is_none(),
        }
    }

    /// The hand's reading.
    pub fn hand_state(&self) -> HandState {
        HandState {
            stamp: self.time,
            joints: self.hand.joints,
            torques: self.hand.torques_sensed,
            blocked: self.hand.blocked,
            settled: self.hand.settled(),
        }
    }

    /// Give the hand a new target.
    pub fn command_hand(&mut self, cmd: &HandCommand) -> Result<(), DriverError> {
        cmd.validate(&self.hand.limits)?;
        self.hand.command(cmd);
        Ok(())
    }

    /// Stop the fingers where they are (target and reference become the measured joints).
    pub fn stop_hand(&mut self) {
        self.hand.hold(&self.truth.hand);
    }

    /// Halt the head where it is.
    pub fn stop_pan_tilt(&mut self) {
        self.pan_tilt.target = (self.pan_tilt.pan, self.pan_tilt.tilt);
    }

    /// Send the head toward `(pan, tilt)` at `speed`.
    pub fn command_pan_tilt(
        &mut self,
        limits: &PanTiltLimits,
        pan: f64,
        tilt: f64,
        speed: f64,
    ) -> Result<(), DriverError> {
        limits.check(pan, tilt, speed)?;
        self.pan_tilt.target = (pan, tilt);
        self.pan_tilt.speed = speed;
        Ok(())
    }

    /// The head's reading.
    pub fn pan_tilt_state(&self) -> PanTiltState {
        PanTiltState {
            stamp: self.time,
            pan: self.pan_tilt.pan,
            tilt: self.pan_tilt.tilt,
            moving: self.pan_tilt.moving(),
        }
    }
}

/// The arm on a borrowed world: what the per-step arm controller of
/// [`Simulation::run_arm_cycle`](crate::Simulation::run_arm_cycle) is run on.
pub struct ArmPort<'a> {
    pub(crate) world: &'a mut World,
}

impl<'a> ArmPort<'a> {
    /// The arm of `world`: commands go to [`World::arm`], readings are [`World::arm_state`].
    pub fn new(world: &'a mut World) -> Self {
        Self { world }
    }
}

impl Arm for ArmPort<'_> {
    /// The simulation steps the cycle; a thread driving a port would run on the wall clock.
    fn pacing(&self) -> Pacing {
        Pacing::Timer(ARM_CYCLE)
    }
    fn model(&self) -> &Lwr4 {
        &self.world.believed.arm
    }
    fn read(&mut self) -> Result<ArmState, DriverError> {
        Ok(self.world.arm_state())
    }
    fn write(&mut self, command: &JointCommand) -> Result<(), DriverError> {
        self.world.arm.write(command)
    }
    fn recover(&mut self) -> Result<(), DriverError> {
        self.world.arm.recover();
        Ok(())
    }
    fn stop(&mut self) -> Result<(), DriverError> {
        self.world.arm.stop_commanding();
        Ok(())
    }
}

/// The simulated arm. `read` returns the state after the latest step (it does not wait: the
/// simulation, not a datagram, sets the pace).
pub struct SimArm {
    pub(crate) world: SharedWorld,
    pub(crate) model: Lwr4,
}

impl Arm for SimArm {
    /// `read` returns the state after the latest step at once: a thread driving this handle
    /// keeps time itself (on the wall clock, while the simulation steps on its own).
    fn pacing(&self) -> Pacing {
        Pacing::Timer(ARM_CYCLE)
    }
    fn model(&self) -> &Lwr4 {
        &self.model
    }
    fn read(&mut self) -> Result<ArmState, DriverError> {
        Ok(lock(&self.world).arm_state())
    }
    fn write(&mut self, command: &JointCommand) -> Result<(), DriverError> {
        lock(&self.world).arm.write(command)
    }
    fn recover(&mut self) -> Result<(), DriverError> {
        lock(&self.world).arm.recover();
        Ok(())
    }
    fn stop(&mut self) -> Result<(), DriverError> {
        lock(&self.world).arm.stop_commanding();
        Ok(())
    }
}

/// Runs `motion` and, unless it completes well, `stop` on the world: a move's future that is
/// dropped before it finished, or that ends in an error (a timeout, the device going offline),
/// stops its device (the driver traits' rule).
async fn stop_unless_done<T>(
    world: &SharedWorld,
    stop: fn(&mut World),
    motion: impl Future<Output = Result<T, DriverError>>,
) -> Result<T, DriverError> {
    struct StopOnDrop<'a> {
        world: Option<&'a SharedWorld>,
        stop: fn(&mut World),
    }
    impl Drop for StopOnDrop<'_> {
        fn drop(&mut self) {
            if let Some(world) = self.world {
                (self.stop)(&mut lock(world));
            }
        }
    }
    let mut armed = StopOnDrop {
        world: Some(world),
        stop,
    };
    let result = motion.await;
    if result.is_ok() {
        armed.world = None;
    }
    result
}

/// The world, unless the device is offline (a simulated fault).
fn lock_online<'a>(
    world: &'a SharedWorld,
    device: &'static str,
    offline_now: fn(&Faults) -> bool,
) -> Result<WorldGuard<'a>, DriverError> {
    let w = lock(world);
    if offline_now(&w.faults) {
        return Err(offline(device));
    }
    Ok(w)
}

/// The simulated hand.
pub struct SimHand {
    pub(crate) world: SharedWorld,
    pub(crate) clock: VirtualClock,
    pub(crate) limits: HandLimits,
}

impl rosie_drivers::Hand for SimHand {
    fn limits(&self) -> &HandLimits {
        &self.limits
    }
    fn state(&self) -> Result<HandState, DriverError> {
        Ok(self.online()?.hand_state())
    }
    fn command(&self, command: &HandCommand) -> Result<(), DriverError> {
        self.online()?.command_hand(command)
    }
    fn move_to(&self, command: HandCommand, timeout: Duration) -> DriverFuture<'_, HandState> {
        Box::pin(stop_unless_done(
            &self.world,
            World::stop_hand,
            self.settle(command, timeout),
        ))
    }
    fn stop(&self) -> Result<(), DriverError> {
        self.online()?.stop_hand();
        Ok(())
    }
}

impl SimHand {
    fn online(&self) -> Result<WorldGuard<'_>, DriverError> {
        lock_online(&self.world, "hand", |f| f.hand_offline)
    }

    /// Command `command` and wait for the fingers to settle, for at most `timeout`.
    async fn settle(
        &self,
        command: HandCommand,
        timeout: Duration,
    ) -> Result<HandState, DriverError> {
        use rosie_drivers::Hand;
        self.command(&command)?;
        let deadline = self.clock.now().saturating_add(timeout);
        // Wait at least one step so the fingers have moved under the new target.
        self.clock.sleep_until(self.clock.now() + STEP).await;
        loop {
            let state = self.state()?;
            if state.settled {
                return Ok(state);
            }
            if self.clock.now() >= deadline {
                return Err(DriverError::Timeout {
                    device: "hand",
                    what: "the fingers to settle",
                    after: timeout,
                });
            }
            self.clock.sleep_until(self.clock.now() + STEP).await;
        }
    }
}

/// The simulated pan-tilt head.
pub struct SimPanTilt {
    pub(crate) world: SharedWorld,
    pub(crate) clock: VirtualClock,
    pub(crate) limits: PanTiltLimits,
}

impl PanTilt for SimPanTilt {
    fn limits(&self) -> &PanTiltLimits {
        &self.limits
    }
    fn state(&self) -> Result<PanTiltState, DriverError> {
        Ok(self.online()?.pan_tilt_state())
    }
    fn command(&self, pan: f64, tilt: f64, speed: f64) -> Result<(), DriverError> {
        self.online()?
            .command_pan_tilt(&self.limits, pan, tilt, speed)
    }
    fn move_to(&self, pan: f64, tilt: f64, speed: f64) -> DriverFuture<'_, PanTiltState> {
        Box::pin(stop_unless_done(
            &self.world,
            World::stop_pan_tilt,
            self.ramp(pan, tilt, speed),
        ))
    }
    fn stop(&self) -> Result<(), DriverError> {
        self.online()?.stop_pan_tilt();
        Ok(())
    }
}

impl SimPanTilt {
    fn online(&self) -> Result<WorldGuard<'_>, DriverError> {
        lock_online(&self.world, "pan-tilt", |f| f.pan_tilt_offline)
    }

    /// Ramp to `(pan, tilt)` at `speed` and wait until the head is there.
    async fn ramp(&self, pan: f64, tilt: f64, speed: f64) -> Result<PanTiltState, DriverError> {
        PanTilt::command(self, pan, tilt, speed)?;
        loop {
            let state = self.state()?;
            if !state.moving {
                return Ok(state);
            }
            self.clock.sleep_until(self.clock.now() + STEP).await;
        }
    }
}

/// The simulated SR4000.
pub struct SimCamera {
    pub(crate) world: SharedWorld,
    pub(crate) clock: VirtualClock,
    pub(crate) intrinsics: CameraIntrinsics,
}

impl RangeCamera for SimCamera {
    fn intrinsics(&self) -> &CameraIntrinsics {
        &self.intrinsics
    }
    fn capture(&self) -> DriverFuture<'_, RangeFrame> {
        Box::pin(async move {
            let period = Duration::from_secs_f64(lock(&self.world).camera.frame_period);
            self.clock.sleep_until(self.clock.now() + period).await;
            if lock(&self.world).faults.camera_silent {
                // The driver gives up after ten frame periods without a frame.
                self.clock.sleep_until(self.clock.now() + period * 9).await;
                return Err(DriverError::Timeout {
                    device: "camera",
                    what: "a frame",
                    after: period * 10,
                });
            }
            Ok(lock(&self.world).capture())
        })
    }
}
