//! [`ModulePeer`]: two simulated PowerCube modules on the serial protocol, over a
//! pseudo-terminal, with any [`PanTilt`] (the simulator's head) behind them.
//!
//! It exists so the real backend, byte for byte, can be tested and run in the loopback mission
//! without a robot: the backend opens the pty's slave by its path like any serial port, the peer
//! serves the master on its own thread. What each request does:
//!
//! - **SetMotion FRAMP** on one module: that axis's new target, the other axis keeps its last
//!   target (its current position before any), and the head is commanded with
//!   `device.command(pan, tilt, speed)`. Each module has its own TargetVel, the head takes one
//!   speed: the smaller of the two, so neither axis moves faster than its module was told.
//! - **Halt**: `device.stop()`; the module reports HALTED until its next ramp.
//! - **Home**: sets HOME_OK (the simulated head needs no referencing, so nothing moves).
//! - **Reset**: clears the module's ERROR.
//! - **GetExtended**: ActPos from `device.state()` (through the axis's sign and offset); CubeState
//!   MOTION while the head moves, RAMP_END when it is not, HOME_OK after Home, HALTED after Halt,
//!   ERROR after any device error (sticky until Reset); MinPos/MaxPos from the configured module
//!   ranges (by default the device's limits mapped to module angles); TargetVel/TargetAcc as set.
//! - **SetExtended**: stores TargetVel, TargetAcc, MinPos, MaxPos; others are acknowledged and
//!   ignored.
//!
//! Fault injection: [`ModulePeer::set_silent`] stops all answers (and all effects), as if the
//! modules had lost power while the link stayed up. Dropping the peer stops its thread and
//! removes its symlink.

use std::io::{Read, Write};

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

use rosie_drivers::PanTilt;
use serialport::{SerialPort, TTYPort};

use crate::config::AxisConfig;
use crate::cube_state::CubeState;
use crate::frame::Direction;
use crate::frame::FrameDecoder;
use crate::message::{Command, Param, Reply, Request};
use crate::transport::nothing_yet;

/// How the simulated modules are addressed and mounted.
#[derive(Debug, Clone, PartialEq)]
pub struct PeerConfig {
    /// The pan module (its id, and the sign and offset between head and module angle).
    pub pan: AxisConfig,
    /// The tilt module.
    pub tilt: AxisConfig,
    /// The pan module's MinPos/MaxPos (rad); `None`: the device's pan limits in module angles.
    pub pan_range: Option<(f64, f64)>,
    /// The tilt module's MinPos/MaxPos (rad); `None`: the device's tilt limits in module angles.
    pub tilt_range: Option<(f64, f64)>,
    /// The modules' MaxAcc (rad/s²), reported on request.
    pub max_acceleration: f64,
    /// Also publish the slave's path as a symlink here (replaced if it exists, removed on drop).
    pub symlink: Option<PathBuf>,
}

impl Default for PeerConfig {
    /// The robot's modules as [`PowerCubeConfig::default`](crate::PowerCubeConfig) expects them.
    fn default() -> Self {
        let backend = crate::PowerCubeConfig::default();
        PeerConfig {
            pan: backend.pan,
            tilt: backend.tilt,
            pan_range: None,
            tilt_range: None,
            max_acceleration: 5.0,
            symlink: None,
        }
    }
}

/// Why the peer could not start.
#[derive(Debug, thiserror::Error)]
pub enum PeerError {
    /// The pseudo-terminal pair could not be made.
    #[error("pan-tilt peer: cannot open a pseudo-terminal: {0}")]
    Pty(#[from] serialport::Error),
    /// The symlink could not be made.
    #[error("pan-tilt peer: cannot link {link} to {target}: {source}")]
    Symlink {
        /// Where the link was to go.
        link: PathBuf,
        /// The slave's path.
        target: PathBuf,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
    /// The pan and tilt modules have the same id.
    #[error("pan-tilt peer: pan and tilt both use module {0}")]
    SameModule(u8),
    /// The thread could not be started.
    #[error("pan-tilt peer: cannot start its thread: {0}")]
    Thread(std::io::Error),
}

/// Counters of what the peer has received.
#[derive(Debug, Default)]
struct Counters {
    reads: AtomicU64,
    commands: AtomicU64,
    halts: AtomicU64,
    corrupt: AtomicU64,
}

/// What the peer has seen so far.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PeerStats {
    /// GetExtended requests (polls, probes).
    pub reads: u64,
    /// Every other request (Reset, Home, Halt, SetExtended, SetMotion).
    pub commands: u64,
    /// Halt requests.
    pub halts: u64,
    /// Frames that did not decode, or were not requests this peer speaks.
    pub corrupt: u64,
}

/// Two simulated PowerCube modules serving a pseudo-terminal. Dropping it stops them.
pub struct ModulePeer {
    slave_path: PathBuf,
    symlink: Option<PathBuf>,
    silent: Arc<AtomicBool>,
    stop: Arc<AtomicBool>,
    counters: Arc<Counters>,
    thread: Option<JoinHandle<()>>,
    /// Held open so the pty stays usable between the backend's opens.
    _slave: TTYPort,
}

impl std::fmt::Debug for ModulePeer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ModulePeer")
            .field("slave_path", &self.slave_path)
            .field("symlink", &self.symlink)
            .finish()
    }
}

impl ModulePeer {
    /// Makes a pseudo-terminal pair and serves its master with `device` behind two modules.
    pub fn spawn(device: Arc<dyn PanTilt>, config: PeerConfig) -> Result<ModulePeer, PeerError> {
        if config.pan.module == config.tilt.module {
            return Err(PeerError::SameModule(config.pan.module.get()));
        }
        let (mut master, slave) = TTYPort::pair()?;
        master.set_timeout(Duration::from_millis(20))?;
        let slave_path = PathBuf::from(slave.name().unwrap_or_default());
        let symlink = match &config.symlink {
            Some(link) => {
                let _ = std::fs::remove_file(link);
                std::os::unix::fs::symlink(&slave_path, link).map_err(|source| {
                    PeerError::Symlink {
                        link: link.clone(),
                        target: slave_path.clone(),
                        source,
                    }
                })?;
                Some(link.clone())
            }
            None => None,
        };
        let silent = Arc::new(AtomicBool::new(false));
        let stop = Arc::new(AtomicBool::new(false));
        let counters = Arc::new(Counters::default());
        let modules = Modules::new(device, &config);
        let thread = {
            let (silent, stop, counters) = (silent.clone(), stop.clone(), counters.clone());
            std::thread::Builder::new()
                .name("powercube-peer".into())
                .spawn(move || serve(master, modules, &silent, &stop, &counters))
                .map_err(PeerError::Thread)?
        };
        Ok(ModulePeer {
            slave_path,
            symlink,
            silent,
            stop,
            counters,
            thread: Some(thread),
            _slave: slave,
        })
    }

    /// The path a backend opens: the symlink if one was asked for, else the slave's own path.
    pub fn path(&self) -> &Path {
        self.symlink.as_deref().unwrap_or(&self.slave_path)
    }

    /// The pseudo-terminal slave's own path (`/dev/pts/N`).
    pub fn slave_path(&self) -> &Path {
        &self.slave_path
    }

    /// While `true`, the modules neither answer nor act on anything they receive.
    pub fn set_silent(&self, silent: bool) {
        self.silent.store(silent, Ordering::SeqCst);
    }

    /// What the peer has received so far.
    pub fn stats(&self) -> PeerStats {
        let c = &self.counters;
        PeerStats {
            reads: c.reads.load(Ordering::SeqCst),
            commands: c.commands.load(Ordering::SeqCst),
            halts: c.halts.load(Ordering::SeqCst),
            corrupt: c.corrupt.load(Ordering::SeqCst),
        }
    }
}

impl Drop for ModulePeer {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take()
            && t.join().is_err()
        {
            tracing::warn!("pan-tilt peer: its thread panicked");
        }
        if let Some(link) = &self.symlink {
            let _ = std::fs::remove_file(link);
        }
    }
}

/// One simulated module's own state.
#[derive(Debug, Clone)]
struct Module {
    axis: AxisConfig,
    range: (f64, f64),
    target_vel: f32,
    target_acc: f32,
    /// Last commanded head angle (rad).
    target: Option<f64>,
    homed: bool,
    halted: bool,
    error: bool,
}

/// Both modules and the head behind them.
struct Modules {
    device: Arc<dyn PanTilt>,
    pan: Module,
    tilt: Module,
    max_acceleration: f64,
}

impl Modules {
    fn new(device: Arc<dyn PanTilt>, config: &PeerConfig) -> Modules {
        let limits = device.limits().clone();
        let module = |axis: AxisConfig, range: Option<(f64, f64)>, head: (f64, f64)| Module {
            axis,
            range: range.unwrap_or_else(|| axis.module_range(head)),
            target_vel: limits.default_speed as f32,
            target_acc: config.max_acceleration as f32,
            target: None,
            homed: false,
            halted: false,
            error: false,
        };
        Modules {
            pan: module(config.pan, config.pan_range, limits.pan),
            tilt: module(config.tilt, config.tilt_range, limits.tilt),
            max_acceleration: config.max_acceleration,
            device,
        }
    }

    /// Which module (pan = true) a frame is for.
    fn which(&self, id: crate::ModuleId) -> Option<bool> {
        if id == self.pan.axis.module {
            Some(true)
        } else if id == self.tilt.axis.module {
            Some(false)
        } else {
            None
        }
    }

    fn handle(&mut self, is_pan: bool, request: Request) -> Reply {
        match request {
            Request::Command(c) => {
                let m = if is_pan {
                    &mut self.pan
                } else {
                    &mut self.tilt
                };
                match c {
                    Command::Reset => {
                        m.error = false;
                        m.halted = false;
                    }
                    Command::Home => m.homed = true,
                    Command::Halt => {
                        m.halted = true;
                        // Halted where it is: a later ramp of the other axis keeps this one.
                        m.target = None;
                        if let Err(e) = self.device.stop() {
                            tracing::debug!("pan-tilt peer: stop failed: {e}");
                            m.error = true;
                        }
                    }
                }
                Reply::CommandDone(c)
            }
            Request::SetExtended { param, value } => {
                let m = if is_pan {
                    &mut self.pan
                } else {
                    &mut self.tilt
                };
                match param {
                    Param::TargetVel => m.target_vel = value.abs(),
                    Param::TargetAcc => m.target_acc = value.abs(),
                    Param::MinPos => m.range.0 = f64::from(value),
                    Param::MaxPos => m.range.1 = f64::from(value),
                    _ => {}
                }
                Reply::ParameterSet(param)
            }
            Request::GetExtended { param } => self.read(is_pan, param),
            Request::RampTo { position } => {
                self.ramp(is_pan, f64::from(position));
                Reply::RampStarted
            }
        }
    }

    fn ramp(&mut self, is_pan: bool, module_angle: f64) {
        let current = self.device.state().ok();
        let m = if is_pan {
            &mut self.pan
        } else {
            &mut self.tilt
        };
        if m.halted {
            // A halted module ignores motion until it is reset, as the real modules do.
            tracing::debug!("pan-tilt peer: ramp ignored: the module is halted (Reset first)");
            return;
        }
        m.target = Some(m.axis.to_head(module_angle));
        let other_now = current.map(|s| if is_pan { s.tilt } else { s.pan });
        // The relayed angle went through f32: clamp it into the head's range, as a module
        // clamps to its MinPos/MaxPos (1.57 as f32 is above 1.57).
        let limits = self.device.limits().clone();
        let pan = self
            .pan
            .target
            .or(other_now)
            .unwrap_or(0.0)
            .clamp(limits.pan.0, limits.pan.1);
        let tilt = self
            .tilt
            .target
            .or(other_now)
            .unwrap_or(0.0)
            .clamp(limits.tilt.0, limits.tilt.1);
        let speed = f64::from(self.pan.target_vel.min(self.tilt.target_vel));
        if let Err(e) = self.device.command(pan, tilt, speed) {
            tracing::debug!("pan-tilt peer: command failed: {e}");
            let m = if is_pan {
                &mut self.pan
            } else {
                &mut self.tilt
            };
            m.error = true;
        }
    }

    fn read(&mut self, is_pan: bool, param: Param) -> Reply {
        let state = self.device.state();
        let m = if is_pan {
            &mut self.pan
        } else {
            &mut self.tilt
        };
        if state.is_err() {
            m.error = true;
        }
        let float = |v: f64| Reply::float(param, v as f32);
        match param {
            Param::CubeState => {
                let mut bits = 0;
                let flag = |on: bool, bit: u32| if on { bit } else { 0 };
                bits |= flag(m.error, CubeState::ERROR);
                bits |= flag(m.homed, CubeState::HOME_OK);
                bits |= flag(m.halted, CubeState::HALTED);
                match &state {
                    Ok(s) if s.moving => bits |= CubeState::MOTION,
                    Ok(_) => bits |= CubeState::RAMP_END,
                    Err(_) => {}
                }
                Reply::Parameter { param, raw: bits }
            }
            Param::ActPos => {
                let head = match (&state, is_pan) {
                    (Ok(s), true) => s.pan,
                    (Ok(s), false) => s.tilt,
                    (Err(_), _) => m.target.unwrap_or(0.0),
                };
                float(m.axis.to_module(head))
            }
            Param::ActVel => match &state {
                Ok(s) if s.moving => float(f64::from(m.target_vel)),
                _ => float(0.0),
            },
            Param::MinPos => float(m.range.0),
            Param::MaxPos => float(m.range.1),
            Param::MaxVel => float(self.device.limits().max_speed),
            Param::MaxAcc => float(self.max_acceleration),
            Param::TargetVel => float(f64::from(m.target_vel)),
            Param::TargetAcc => float(f64::from(m.target_acc)),
        }
    }
}

/// The peer thread: read, decode, answer, until told to stop.
fn serve(
    mut master: TTYPort,
    mut modules: Modules,
    silent: &AtomicBool,
    stop: &AtomicBool,
    counters: &Counters,
) {
    let mut decoder = FrameDecoder::new();
    let mut buf = [0u8; 64];
    let mut out = Vec::with_capacity(crate::frame::MAX_ENCODED);
    while !stop.load(Ordering::SeqCst) {
        let n = match master.read(&mut buf) {
            Ok(n) => n,
            Err(e) if nothing_yet(&e) => {
                continue;
            }
            Err(e) => {
                // No slave open at the moment (EIO on Linux): wait for the next opener.
                tracing::trace!("pan-tilt peer: read: {e}");
                std::thread::sleep(Duration::from_millis(10));
                continue;
            }
        };
        for result in decoder.feed(buf.get(..n).unwrap_or(&[])) {
            let frame = match result {
                Ok(f) if f.direction == Direction::ToModule => f,
                Ok(_) => continue,
                Err(e) => {
                    counters.corrupt.fetch_add(1, Ordering::SeqCst);
                    tracing::debug!("pan-tilt peer: corrupt frame: {e}");
                    continue;
                }
            };
            // Another module on the bus (none here) would answer; these two stay quiet.
            let Some(is_pan) = modules.which(frame.module) else {
                continue;
            };
            let request = match Request::from_frame(&frame) {
                Ok(r) => r,
                Err(e) => {
                    counters.corrupt.fetch_add(1, Ordering::SeqCst);
                    tracing::debug!("pan-tilt peer: module {}: {e}", frame.module);
                    continue;
                }
            };
            if silent.load(Ordering::SeqCst) {
                continue;
            }
            match request {
                Request::GetExtended { .. } => counters.reads.fetch_add(1, Ordering::SeqCst),
                Request::Command(Command::Halt) => {
                    counters.halts.fetch_add(1, Ordering::SeqCst);
                    counters.commands.fetch_add(1, Ordering::SeqCst)
                }
                _ => counters.commands.fetch_add(1, Ordering::SeqCst),
            };
            let reply = modules.handle(is_pan, request);
            out.clear();
            reply.to_frame(frame.module).encode_into(&mut out);
            if let Err(e) = master.write_all(&out) {
                tracing::debug!("pan-tilt peer: write: {e}");
            }
        }
    }
}
