//! Request/answer exchanges with the two modules over a [`Transport`], and the I/O thread that
//! owns the transport.
//!
//! One thread owns the port because the protocol is strictly one request, one answer: nothing
//! else may write between the two. Callers hand it [`Job`]s through a channel and get their
//! answer back through a `tokio::sync::oneshot`, which any executor (or a blocked thread) can
//! wait on. Between jobs the thread polls ActPos and CubeState of both modules every poll period
//! (wall time) and publishes the reading stamped with the run's clock. All timing in here is wall
//! time: it is about the serial line, not about the run.

use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use rosie_drivers::DriverError;
use rosie_time::Clock;
use tokio::sync::oneshot;

use crate::ModuleId;
use crate::cube_state::CubeState;
use crate::message::{Command, Param, Reply, Request};
use crate::probe::ModuleReport;
use crate::transport::Transport;

/// The device name in every error of this crate.
pub(crate) const DEVICE: &str = "pan-tilt";

/// One of the head's two axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Axis {
    Pan,
    Tilt,
}

impl Axis {
    pub(crate) const BOTH: [Axis; 2] = [Axis::Pan, Axis::Tilt];

    pub(crate) fn index(self) -> usize {
        match self {
            Axis::Pan => 0,
            Axis::Tilt => 1,
        }
    }

    pub(crate) fn name(self) -> &'static str {
        match self {
            Axis::Pan => "pan",
            Axis::Tilt => "tilt",
        }
    }

    /// What a timeout waited for, naming the module (follows "waiting for").
    pub(crate) fn answer(self) -> &'static str {
        match self {
            Axis::Pan => "an answer from the pan module",
            Axis::Tilt => "an answer from the tilt module",
        }
    }
}

/// Both modules' latest poll.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Reading {
    /// When it was taken, on the run's clock.
    pub stamp: Duration,
    /// When it was taken, wall time (for staleness).
    pub taken: Instant,
    /// Module angles (rad), pan then tilt.
    pub position: [f64; 2],
    /// CubeState, pan then tilt.
    pub state: [CubeState; 2],
    /// Number of this poll since the thread started.
    pub generation: u64,
}

/// What the I/O thread publishes.
#[derive(Debug, Default)]
pub(crate) struct Shared {
    pub reading: Option<Reading>,
    /// Why the latest poll failed, if it did.
    pub last_error: Option<DriverError>,
}

pub(crate) fn lock(shared: &Mutex<Shared>) -> MutexGuard<'_, Shared> {
    shared.lock().unwrap_or_else(|e| e.into_inner())
}

/// Work for the I/O thread.
pub(crate) enum Job {
    /// Requests in order; stops at the first failure. Answers the poll generation current when
    /// the last request was acknowledged.
    Exchange {
        steps: Vec<(Axis, Request)>,
        answer: oneshot::Sender<Result<u64, DriverError>>,
    },
    /// Halt both modules, each whatever the other answered; `answer`, if any, gets the first
    /// failure (none waits on the drop path of `move_to`).
    Halt {
        answer: Option<oneshot::Sender<Result<u64, DriverError>>>,
    },
    /// State, position and range of both modules.
    Probe {
        answer: oneshot::Sender<[Result<ModuleReport, DriverError>; 2]>,
    },
}

/// A transport with the two modules' ids and the answer timeout.
pub(crate) struct Bus {
    pub transport: Box<dyn Transport>,
    pub modules: [ModuleId; 2],
    pub answer_timeout: Duration,
}

impl Bus {
    pub(crate) fn module(&self, axis: Axis) -> ModuleId {
        match axis {
            Axis::Pan => self.modules[0],
            Axis::Tilt => self.modules[1],
        }
    }

    /// Sends `request` to the axis's module and waits for its answer.
    pub(crate) fn exchange(&mut self, axis: Axis, request: Request) -> Result<Reply, DriverError> {
        let module = self.module(axis);
        exchange(
            self.transport.as_mut(),
            module,
            request,
            self.answer_timeout,
            axis.answer(),
        )
    }

    /// Reads an f32 parameter.
    pub(crate) fn read_f32(&mut self, axis: Axis, param: Param) -> Result<f64, DriverError> {
        let reply = self.exchange(axis, Request::GetExtended { param })?;
        Ok(f64::from(reply.as_f32().unwrap_or(f32::NAN)))
    }

    /// Reads CubeState.
    pub(crate) fn read_state(&mut self, axis: Axis) -> Result<CubeState, DriverError> {
        match self.exchange(
            axis,
            Request::GetExtended {
                param: Param::CubeState,
            },
        )? {
            Reply::Parameter { raw, .. } => Ok(CubeState(raw)),
            other => Err(unexpected(axis, &other)),
        }
    }

    /// ActPos and CubeState of both modules.
    pub(crate) fn poll(&mut self) -> Result<([f64; 2], [CubeState; 2]), DriverError> {
        let mut position = [0.0; 2];
        let mut state = [CubeState::default(); 2];
        for axis in Axis::BOTH {
            position[axis.index()] = self.read_f32(axis, Param::ActPos)?;
            state[axis.index()] = self.read_state(axis)?;
        }
        Ok((position, state))
    }

    pub(crate) fn probe(&mut self, axis: Axis) -> Result<ModuleReport, DriverError> {
        let module = self.module(axis);
        crate::probe::probe_module(
            self.transport.as_mut(),
            module,
            self.answer_timeout,
            axis.answer(),
        )
    }

    /// Halts both modules: the second is sent its Halt even when the first did not answer.
    fn halt_both(&mut self) -> Result<(), DriverError> {
        let mut first = Ok(());
        for axis in Axis::BOTH {
            if let Err(e) = self.exchange(axis, Request::Command(Command::Halt)) {
                tracing::warn!("halting the {} module: {e}", axis.name());
                if first.is_ok() {
                    first = Err(e);
                }
            }
        }
        first
    }
}

fn unexpected(axis: Axis, reply: &Reply) -> DriverError {
    DriverError::ConnectionLost {
        device: DEVICE,
        reason: format!("the {} module answered {reply:?}", axis.name()),
    }
}

/// Sends `request` to `module` and waits up to `timeout` (wall time) for the matching answer;
/// answers that do not match (late ones to an earlier request) are skipped. A missing answer is a
/// [`DriverError::Timeout`] waiting for `what`.
pub(crate) fn exchange(
    transport: &mut dyn Transport,
    module: ModuleId,
    request: Request,
    timeout: Duration,
    what: &'static str,
) -> Result<Reply, DriverError> {
    let lost = |e: crate::transport::TransportError| DriverError::ConnectionLost {
        device: DEVICE,
        reason: e.to_string(),
    };
    transport.send(module, &request).map_err(lost)?;
    let deadline = Instant::now() + timeout;
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(DriverError::Timeout {
                device: DEVICE,
                what,
                after: timeout,
            });
        }
        match transport.receive(left).map_err(lost)? {
            Some((from, reply)) if from == module && request.is_answered_by(&reply) => {
                return Ok(reply);
            }
            Some((from, reply)) => {
                tracing::debug!(
                    "waiting for module {module} to answer {}: skipped {reply:?} from module {from}",
                    request.name()
                );
            }
            None => {}
        }
    }
}

/// The I/O thread's body: jobs as they come, a poll whenever one is due; returns when every job
/// sender is gone.
pub(crate) fn run(
    mut bus: Bus,
    jobs: Receiver<Job>,
    shared: Arc<Mutex<Shared>>,
    clock: Arc<dyn Clock>,
    poll_period: Duration,
    mut generation: u64,
) {
    let mut next_poll = Instant::now();
    loop {
        let now = Instant::now();
        if now >= next_poll {
            let result = bus.poll();
            generation = generation.wrapping_add(1);
            let mut s = lock(&shared);
            match result {
                Ok((position, state)) => {
                    s.reading = Some(Reading {
                        stamp: clock.now(),
                        taken: Instant::now(),
                        position,
                        state,
                        generation,
                    });
                    s.last_error = None;
                }
                Err(e) => {
                    tracing::debug!("pan-tilt poll failed: {e}");
                    s.last_error = Some(e);
                }
            }
            drop(s);
            next_poll = (next_poll + poll_period).max(now);
        }
        let wait = next_poll.saturating_duration_since(Instant::now());
        match jobs.recv_timeout(wait) {
            Ok(Job::Exchange { steps, answer }) => {
                let result = steps
                    .into_iter()
                    .try_for_each(|(axis, request)| bus.exchange(axis, request).map(drop))
                    .map(|()| generation);
                // The caller may have given up (a dropped move_to); nothing to do then.
                let _ = answer.send(result);
            }
            Ok(Job::Halt { answer }) => {
                let result = bus.halt_both().map(|()| generation);
                if let Some(answer) = answer {
                    let _ = answer.send(result);
                }
            }
            Ok(Job::Probe { answer }) => {
                let reports = [bus.probe(Axis::Pan), bus.probe(Axis::Tilt)];
                let _ = answer.send(reports);
            }
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => return,
        }
    }
}
