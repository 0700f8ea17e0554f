//! [`PowerCubePanTilt`]: the PW-070 head as a [`PanTilt`], over any [`Transport`].
//!
//! The design follows from the two clocks. The serial line is wall time: a background I/O thread
//! owns the port, answers requests in order and polls both modules every `poll_period`, so
//! [`state`](PanTilt::state) never does I/O and never blocks on the line. The run is on the run's
//! clock (virtual in the simulator): readings are stamped with it, and `move_to` waits on it
//! (`clock.sleep_until`, every 10 ms) with a timeout derived from distance and speed, so a
//! simulator that runs faster than real time sees moves take their simulated time.
//!
//! Safety: limits are checked before anything is sent; `move_to` holds a guard that halts both
//! modules if the future is dropped early or fails; a module reporting ERROR makes `state`,
//! `command` and `move_to` fail with [`DriverError::Faulted`].

use std::sync::mpsc::{self, Sender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use rosie_drivers::{DriverError, DriverFuture, PanTilt, PanTiltLimits, PanTiltState};
use rosie_time::Clock;
use tokio::sync::oneshot;

use crate::bus::{self, Axis, Bus, DEVICE, Job, Reading, Shared};
use crate::config::{AxisConfig, PowerCubeConfig};
use crate::message::{Command, Param, Request};
use crate::probe::ModuleReport;
use crate::serial::SerialTransport;
use crate::transport::Transport;

/// How often `move_to` looks at the latest reading (run clock).
const MOVE_POLL: Duration = Duration::from_millis(10);

/// Slack when comparing the configured range with a module's own (its f32 limits round).
const RANGE_SLACK: f64 = 1e-6;

/// Why the backend could not start.
#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    /// The configuration is inconsistent.
    #[error("pan-tilt: invalid configuration: {0}")]
    Config(String),
    /// The port could not be opened.
    #[error("pan-tilt: {0}")]
    Transport(#[from] crate::transport::TransportError),
    /// A module did not answer, or answered nonsense, during start-up.
    #[error("pan-tilt: start-up failed: {0}")]
    Device(#[from] DriverError),
    /// A module did not report HOME_OK within the homing time.
    #[error(
        "pan-tilt: the {axis} module (id {module}) did not home within {after:?} (state {state})"
    )]
    NotHomed {
        /// `"pan"` or `"tilt"`.
        axis: &'static str,
        /// Its bus id.
        module: u8,
        /// How long it was given.
        after: Duration,
        /// Its CubeState when the wait ended.
        state: crate::CubeState,
    },
    /// A module still reports ERROR after Reset.
    #[error("pan-tilt: the {axis} module (id {module}) reports {state} after Reset")]
    Faulted {
        /// `"pan"` or `"tilt"`.
        axis: &'static str,
        /// Its bus id.
        module: u8,
        /// Its CubeState.
        state: crate::CubeState,
    },
    /// The configured head range needs more than the module allows.
    #[error(
        "pan-tilt: the configured {axis} range needs module {module} to reach [{needed_min:.4}, {needed_max:.4}] rad, but the module allows only [{module_min:.4}, {module_max:.4}] rad"
    )]
    RangeExceeded {
        /// `"pan"` or `"tilt"`.
        axis: &'static str,
        /// The module's bus id.
        module: u8,
        /// Lower end of the configured range, in module angle.
        needed_min: f64,
        /// Upper end of the configured range, in module angle.
        needed_max: f64,
        /// The module's MinPos.
        module_min: f64,
        /// The module's MaxPos.
        module_max: f64,
    },
    /// The I/O thread could not be started.
    #[error("pan-tilt: cannot start the I/O thread: {0}")]
    Thread(std::io::Error),
}

impl From<OpenError> for DriverError {
    fn from(e: OpenError) -> Self {
        match e {
            OpenError::Device(d) => d,
            other => DriverError::ConnectionLost {
                device: DEVICE,
                reason: other.to_string(),
            },
        }
    }
}

/// The PW-070 pan-tilt head: two PowerCube modules behind one transport.
pub struct PowerCubePanTilt {
    config: PowerCubeConfig,
    clock: Arc<dyn Clock>,
    jobs: Sender<Job>,
    shared: Arc<Mutex<Shared>>,
    thread: Option<JoinHandle<()>>,
    link: String,
    /// Set by every Halt this handle sends: the next command resets the modules first, even
    /// before a poll has shown them HALTED.
    halted: Arc<std::sync::atomic::AtomicBool>,
}

impl std::fmt::Debug for PowerCubePanTilt {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PowerCubePanTilt")
            .field("link", &self.link)
            .field("config", &self.config)
            .finish()
    }
}

impl PowerCubePanTilt {
    /// Opens the head on the serial port at `path` (38400 baud 8N1). See [`open`](Self::open).
    pub fn open_serial(
        path: &str,
        config: PowerCubeConfig,
        clock: Arc<dyn Clock>,
    ) -> Result<Self, OpenError> {
        config.validate().map_err(OpenError::Config)?;
        let transport = SerialTransport::open(path)?;
        Self::open(Box::new(transport), config, clock)
    }

    /// Starts the head on `transport`: Resets both modules (clearing errors), reads their
    /// CubeState and MinPos/MaxPos, refuses to start when a module stays in ERROR or the
    /// configured range exceeds a module's own, takes a first reading, then starts the I/O thread.
    /// A dead bus is an error here, not later.
    pub fn open(
        transport: Box<dyn Transport>,
        config: PowerCubeConfig,
        clock: Arc<dyn Clock>,
    ) -> Result<Self, OpenError> {
        config.validate().map_err(OpenError::Config)?;
        let link = transport.describe();
        let mut bus = Bus {
            transport,
            modules: [config.pan.module, config.tilt.module],
            answer_timeout: config.answer_timeout,
        };
        for axis in Axis::BOTH {
            bus.exchange(axis, Request::Command(Command::Reset))?;
        }
        for axis in Axis::BOTH {
            let module = bus.module(axis).get();
            let mut state = bus.read_state(axis)?;
            if !state.error() && !state.has(crate::CubeState::HOME_OK) {
                // Modules move only once homed; after power-up they are not.
                tracing::info!("pan-tilt: homing the {} module (id {module})", axis.name());
                bus.exchange(axis, Request::Command(Command::Home))?;
                let deadline = Instant::now() + config.home_timeout;
                loop {
                    state = bus.read_state(axis)?;
                    if state.has(crate::CubeState::HOME_OK) || state.error() {
                        break;
                    }
                    if Instant::now() >= deadline {
                        return Err(OpenError::NotHomed {
                            axis: axis.name(),
                            module,
                            after: config.home_timeout,
                            state,
                        });
                    }
                    std::thread::sleep(Duration::from_millis(20));
                }
            }
            if state.error() {
                return Err(OpenError::Faulted {
                    axis: axis.name(),
                    module,
                    state,
                });
            }
            let module_min = bus.read_f32(axis, Param::MinPos)?;
            let module_max = bus.read_f32(axis, Param::MaxPos)?;
            let (head_range, axis_config) = match axis {
                Axis::Pan => (config.limits.pan, &config.pan),
                Axis::Tilt => (config.limits.tilt, &config.tilt),
            };
            let (needed_min, needed_max) = axis_config.module_range(head_range);
            let fits =
                needed_min >= module_min - RANGE_SLACK && needed_max <= module_max + RANGE_SLACK;
            if !fits {
                return Err(OpenError::RangeExceeded {
                    axis: axis.name(),
                    module,
                    needed_min,
                    needed_max,
                    module_min,
                    module_max,
                });
            }
        }
        let (position, state) = bus.poll()?;
        let shared = Arc::new(Mutex::new(Shared {
            reading: Some(Reading {
                stamp: clock.now(),
                taken: Instant::now(),
                position,
                state,
                generation: 0,
            }),
            last_error: None,
        }));
        let (jobs, rx) = mpsc::channel();
        let thread = {
            let shared = shared.clone();
            let clock = clock.clone();
            let period = config.poll_period;
            std::thread::Builder::new()
                .name("powercube-io".into())
                .spawn(move || bus::run(bus, rx, shared, clock, period, 0))
                .map_err(OpenError::Thread)?
        };
        Ok(PowerCubePanTilt {
            config,
            clock,
            jobs,
            shared,
            thread: Some(thread),
            link,
            halted: Arc::new(std::sync::atomic::AtomicBool::new(false)),
        })
    }

    /// The configuration the head was opened with.
    pub fn config(&self) -> &PowerCubeConfig {
        &self.config
    }

    /// Both modules' CubeState, ActPos and range, read now (pan first), for a hardware check.
    pub fn probe(&self) -> Result<[Result<ModuleReport, DriverError>; 2], DriverError> {
        let (answer, rx) = oneshot::channel();
        self.submit(Job::Probe { answer })?;
        wait(rx).map_err(|_| self.thread_gone())
    }

    fn submit(&self, job: Job) -> Result<(), DriverError> {
        self.jobs.send(job).map_err(|_| self.thread_gone())
    }

    fn thread_gone(&self) -> DriverError {
        DriverError::ConnectionLost {
            device: DEVICE,
            reason: format!("the I/O thread for {} has stopped", self.link),
        }
    }

    fn axis(&self, axis: Axis) -> &AxisConfig {
        match axis {
            Axis::Pan => &self.config.pan,
            Axis::Tilt => &self.config.tilt,
        }
    }

    /// The latest reading, or why there is none fit to use (stale, or a module in ERROR).
    fn reading(&self) -> Result<Reading, DriverError> {
        let s = bus::lock(&self.shared);
        let Some(reading) = s.reading else {
            return Err(s.last_error.clone().unwrap_or(DriverError::Timeout {
                device: DEVICE,
                what: "a first reading from the head",
                after: self.config.stale_limit,
            }));
        };
        let age = reading.taken.elapsed();
        if age > self.config.stale_limit {
            return Err(s.last_error.clone().unwrap_or(DriverError::Timeout {
                device: DEVICE,
                what: "a fresh reading from the head",
                after: age,
            }));
        }
        drop(s);
        for axis in Axis::BOTH {
            let state = reading.state[axis.index()];
            if state.error() {
                return Err(DriverError::Faulted {
                    device: DEVICE,
                    reason: format!(
                        "the {} module (id {}) reports {state}",
                        axis.name(),
                        self.axis(axis).module
                    ),
                });
            }
        }
        Ok(reading)
    }

    fn head_state(&self, reading: &Reading) -> PanTiltState {
        PanTiltState {
            stamp: reading.stamp,
            pan: self.config.pan.to_head(reading.position[0]),
            tilt: self.config.tilt.to_head(reading.position[1]),
            moving: reading.state.iter().any(|s| s.moving()),
        }
    }

    /// Checks the command and queues it: TargetVel and TargetAcc on both modules, then FRAMP on
    /// both. The receiver yields the poll generation current when the last ack came.
    fn start_command(
        &self,
        pan: f64,
        tilt: f64,
        speed: f64,
    ) -> Result<oneshot::Receiver<Result<u64, DriverError>>, DriverError> {
        self.config.limits.check(pan, tilt, speed)?;
        let reading = self.reading()?;
        let (vel, acc) = (speed as f32, self.config.acceleration as f32);
        let mut steps = Vec::with_capacity(8);
        // A halted module takes no motion command until it is reset (as the vendor's drivers
        // do after every Halt): the head's own Halt, or one from a skill that was stopped.
        let halted = self.halted.swap(false, std::sync::atomic::Ordering::AcqRel);
        if halted
            || reading
                .state
                .iter()
                .any(|s| s.has(crate::CubeState::HALTED))
        {
            for axis in Axis::BOTH {
                steps.push((axis, Request::Command(Command::Reset)));
            }
        }
        for axis in Axis::BOTH {
            steps.push((
                axis,
                Request::SetExtended {
                    param: Param::TargetVel,
                    value: vel,
                },
            ));
            steps.push((
                axis,
                Request::SetExtended {
                    param: Param::TargetAcc,
                    value: acc,
                },
            ));
        }
        for (axis, head) in [(Axis::Pan, pan), (Axis::Tilt, tilt)] {
            let position = self.axis(axis).to_module(head) as f32;
            steps.push((axis, Request::RampTo { position }));
        }
        let (answer, rx) = oneshot::channel();
        self.submit(Job::Exchange { steps, answer })?;
        Ok(rx)
    }

    /// The run-clock time a move may take: the slower axis's trapezoidal ramp (distance / speed
    /// plus speed / acceleration for speeding up and braking) plus the configured margin.
    fn move_timeout(
        &self,
        from: Option<&PanTiltState>,
        pan: f64,
        tilt: f64,
        speed: f64,
    ) -> Duration {
        let l = &self.config.limits;
        let distance = match from {
            Some(s) => (pan - s.pan).abs().max((tilt - s.tilt).abs()),
            None => (l.pan.1 - l.pan.0).max(l.tilt.1 - l.tilt.0),
        };
        let seconds = distance / speed + speed / self.config.acceleration;
        Duration::try_from_secs_f64(seconds).unwrap_or(Duration::from_secs(3600))
            + self.config.move_margin
    }
}

/// Halts both modules when dropped, unless disarmed: the cancellation and failure path of
/// `move_to`. It only queues the Halt (a drop must not block).
struct HaltOnDrop<'a> {
    jobs: &'a Sender<Job>,
    halted: &'a std::sync::atomic::AtomicBool,
    armed: bool,
}

impl Drop for HaltOnDrop<'_> {
    fn drop(&mut self) {
        if self.armed {
            self.halted
                .store(true, std::sync::atomic::Ordering::Release);
        }
        if self.armed && self.jobs.send(Job::Halt { answer: None }).is_err() {
            tracing::warn!("pan-tilt: move_to ended early but the I/O thread is gone: cannot halt");
        }
    }
}

impl PanTilt for PowerCubePanTilt {
    fn limits(&self) -> &PanTiltLimits {
        &self.config.limits
    }

    fn state(&self) -> Result<PanTiltState, DriverError> {
        self.reading().map(|r| self.head_state(&r))
    }

    fn command(&self, pan: f64, tilt: f64, speed: f64) -> Result<(), DriverError> {
        let rx = self.start_command(pan, tilt, speed)?;
        wait(rx).map_err(|_| self.thread_gone())?.map(drop)
    }

    fn move_to(&self, pan: f64, tilt: f64, speed: f64) -> DriverFuture<'_, PanTiltState> {
        Box::pin(async move {
            // Refused before anything is sent, so nothing to halt.
            self.config.limits.check(pan, tilt, speed)?;
            let from = self.state().ok();
            let start = self.clock.now();
            let mut guard = HaltOnDrop {
                jobs: &self.jobs,
                halted: &self.halted,
                armed: true,
            };
            let rx = self.start_command(pan, tilt, speed)?;
            let commanded = rx.await.map_err(|_| self.thread_gone())??;
            let timeout = self.move_timeout(from.as_ref(), pan, tilt, speed);
            let deadline = start.saturating_add(timeout);
            loop {
                let reading = self.reading()?;
                let there = [(Axis::Pan, pan), (Axis::Tilt, tilt)]
                    .iter()
                    .all(|&(axis, head)| {
                        (reading.position[axis.index()] - self.axis(axis).to_module(head)).abs()
                            <= ARRIVED
                    });
                if reading.generation > commanded
                    && there
                    && reading.state.iter().all(|s| s.arrived())
                {
                    guard.armed = false;
                    return Ok(self.head_state(&reading));
                }
                let now = self.clock.now();
                if now >= deadline {
                    return Err(DriverError::Timeout {
                        device: DEVICE,
                        what: "the head to reach its target",
                        after: timeout,
                    });
                }
                self.clock
                    .sleep_until((now + MOVE_POLL).min(deadline))
                    .await;
            }
        })
    }

    fn stop(&self) -> Result<(), DriverError> {
        self.halted
            .store(true, std::sync::atomic::Ordering::Release);
        let (answer, rx) = oneshot::channel();
        self.submit(Job::Halt {
            answer: Some(answer),
        })?;
        wait(rx).map_err(|_| self.thread_gone())?.map(drop)
    }
}

/// How close (rad, module angle) a module must be to its target for a move to have arrived, on
/// top of its RAMP_END flag: a module that ignored the ramp (halted, not homed) reports the
/// flag at its old position.
const ARRIVED: f64 = 0.005;

/// Blocks the calling thread until the I/O thread answers. `unconstrained`: inside a tokio
/// task whose cooperative budget is spent, a oneshot would otherwise hand its waker to the
/// scheduler and never wake this parked thread.
fn wait<T>(rx: oneshot::Receiver<T>) -> Result<T, oneshot::error::RecvError> {
    pollster::block_on(tokio::task::unconstrained(rx))
}

impl Drop for PowerCubePanTilt {
    fn drop(&mut self) {
        // Closing the job channel ends the I/O thread after its current exchange.
        let (closed, _) = mpsc::channel();
        self.jobs = closed;
        if let Some(thread) = self.thread.take()
            && thread.join().is_err()
        {
            tracing::warn!("pan-tilt: the I/O thread panicked");
        }
    }
}
