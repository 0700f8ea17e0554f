//! What a hardware check wants to know about one module: its CubeState, where it is and the
//! range it allows, read without moving it.
//!
//! Usable on a bare transport (before, or instead of, opening the backend) so a check-hardware
//! command can tell a dead module from a dead link, and through
//! [`PowerCubePanTilt::probe`](crate::PowerCubePanTilt::probe) while the backend runs.

use std::fmt;
use std::time::Duration;

use rosie_drivers::DriverError;

use crate::ModuleId;
use crate::bus::{DEVICE, exchange};
use crate::cube_state::CubeState;
use crate::message::{Param, Reply, Request};
use crate::transport::Transport;

/// One module as the hardware check reports it (module angles, not head angles).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModuleReport {
    /// The module's bus id.
    pub module: ModuleId,
    /// Its CubeState flags.
    pub state: CubeState,
    /// ActPos (rad).
    pub position: f64,
    /// `(MinPos, MaxPos)` (rad).
    pub range: (f64, f64),
}

impl fmt::Display for ModuleReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "module {}: state {}, position {:.4} rad, range [{:.4}, {:.4}] rad",
            self.module, self.state, self.position, self.range.0, self.range.1
        )
    }
}

/// Reads CubeState, ActPos, MinPos and MaxPos of `module`, each answer awaited up to
/// `answer_timeout`; a silent module is a [`DriverError::Timeout`] waiting for `what`.
pub fn probe_module(
    transport: &mut dyn Transport,
    module: ModuleId,
    answer_timeout: Duration,
    what: &'static str,
) -> Result<ModuleReport, DriverError> {
    let mut read = |param| -> Result<u32, DriverError> {
        match exchange(
            transport,
            module,
            Request::GetExtended { param },
            answer_timeout,
            what,
        )? {
            Reply::Parameter { raw, .. } => Ok(raw),
            other => Err(DriverError::ConnectionLost {
                device: DEVICE,
                reason: format!("module {module} answered {other:?} to GetExtended {param:?}"),
            }),
        }
    };
    let float = |raw: u32| f64::from(f32::from_bits(raw));
    let state = CubeState(read(Param::CubeState)?);
    let position = float(read(Param::ActPos)?);
    let min = float(read(Param::MinPos)?);
    let max = float(read(Param::MaxPos)?);
    Ok(ModuleReport {
        module,
        state,
        position,
        range: (min, max),
    })
}

/// [`probe_module`] for each of `modules`, one result per module, in order.
pub fn probe(
    transport: &mut dyn Transport,
    modules: &[ModuleId],
    answer_timeout: Duration,
) -> Vec<Result<ModuleReport, DriverError>> {
    modules
        .iter()
        .map(|&m| {
            probe_module(
                transport,
                m,
                answer_timeout,
                "an answer from the probed module",
            )
        })
        .collect()
}
