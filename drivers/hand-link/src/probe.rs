//! [`probe`]: is a hand controller there, and what does it report? For a `check-hardware`
//! command, run before a mission with nothing else using the link.
//!
//! Blocking and on wall time only, with its own socket: a check needs no run clock and no
//! executor. It pings (a no-op the controller acknowledges, so the check moves no finger) once
//! per re-send interval, each ping with a new sequence number, so the acknowledgement of a ping
//! times the round trip of exactly that ping even when earlier ones were lost.

use std::fmt;
use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use rosie_drivers::Finger;

use crate::codec_error::CodecError;
use crate::command_datagram::{Command, CommandDatagram};
use crate::config::UdpHandConfig;
use crate::link_error::LinkError;
use crate::sequence::{self, Sequence};
use crate::state_datagram::StateDatagram;

/// How many pings the probe remembers the send time of (older acknowledgements are ignored).
const PINGS_REMEMBERED: usize = 64;

/// What a probe found.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeReport {
    /// The controller probed.
    pub controller: SocketAddr,
    /// The first valid state datagram received.
    pub state: StateDatagram,
    /// Wall time from the probe's start to that datagram.
    pub first_state_after: Duration,
    /// Wall time from sending a ping to the first state datagram acknowledging it; `None` when
    /// no ping was acknowledged before the probe's time ran out (the controller streams but
    /// does not apply commands).
    pub round_trip: Option<Duration>,
    /// Datagrams from the controller that did not decode, and the last one's reason.
    pub rejected: u64,
    /// Why the last rejected datagram was rejected.
    pub last_rejection: Option<CodecError>,
}

/// The probe found no working controller.
#[derive(Debug, thiserror::Error)]
pub enum ProbeError {
    /// The probe's socket failed.
    #[error(transparent)]
    Link(#[from] LinkError),
    /// No valid state datagram arrived in time.
    #[error(
        "no valid state datagram from {controller} within {after:?} ({rejected} rejected{})",
        last_rejection.as_ref().map(|e| format!(", the last because: {e}")).unwrap_or_default()
    )]
    NoReading {
        /// The controller probed.
        controller: SocketAddr,
        /// How long the probe waited.
        after: Duration,
        /// Datagrams from the controller that did not decode.
        rejected: u64,
        /// Why the last of them was rejected.
        last_rejection: Option<CodecError>,
    },
}

/// Ping the controller of `config` for up to `wait` (wall time): returns at the first state
/// datagram that acknowledges a ping, or when `wait` ends with the first state datagram and no
/// round trip.
pub fn probe(config: &UdpHandConfig, wait: Duration) -> Result<ProbeReport, ProbeError> {
    config.check()?;
    let controller = config.controller;
    let socket = UdpSocket::bind(config.bind).map_err(|source| LinkError::Bind {
        addr: config.bind,
        source,
    })?;
    let start = Instant::now();
    let deadline = start.checked_add(wait).unwrap_or(start);
    let mut next = sequence::session_start();
    let mut pings: Vec<(Sequence, Instant)> = Vec::with_capacity(PINGS_REMEMBERED);
    let mut last_ping: Option<Instant> = None;
    let mut first: Option<(StateDatagram, Duration)> = None;
    let mut rejected = 0u64;
    let mut last_rejection = None;
    let mut buf = [0u8; StateDatagram::SIZE + 1];
    loop {
        let now = Instant::now();
        if now >= deadline {
            break;
        }
        if last_ping.is_none_or(|t| now.saturating_duration_since(t) >= config.resend_interval) {
            let bytes = CommandDatagram {
                sequence: next,
                command: Command::Ping,
            }
            .encode();
            socket
                .send_to(&bytes, controller)
                .map_err(|source| LinkError::Send {
                    to: controller,
                    source,
                })?;
            if pings.len() == PINGS_REMEMBERED {
                pings.remove(0);
            }
            pings.push((next, now));
            next = next.next();
            last_ping = Some(now);
        }
        let wait_now = deadline
            .saturating_duration_since(now)
            .min(config.resend_interval)
            .max(Duration::from_millis(1));
        socket
            .set_read_timeout(Some(wait_now))
            .map_err(|source| LinkError::Socket {
                what: "set the read timeout",
                source,
            })?;
        let (len, from) = match socket.recv_from(&mut buf) {
            Ok(r) => r,
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                continue;
            }
            // ICMP errors from a controller that is not listening: keep trying until `wait`.
            Err(_) => {
                std::thread::sleep(Duration::from_millis(1));
                continue;
            }
        };
        if from != controller {
            continue;
        }
        let state = match StateDatagram::decode(buf.get(..len).unwrap_or(&[])) {
            Ok(s) => s,
            Err(e) => {
                rejected += 1;
                last_rejection = Some(e);
                continue;
            }
        };
        let arrived = Instant::now();
        let acked = state
            .applied
            .and_then(|a| pings.iter().find(|(s, _)| *s == a))
            .map(|(_, sent)| arrived.saturating_duration_since(*sent));
        let (state, first_state_after) =
            first.get_or_insert_with(|| (state, arrived.saturating_duration_since(start)));
        if acked.is_some() {
            return Ok(ProbeReport {
                controller,
                state: state.clone(),
                first_state_after: *first_state_after,
                round_trip: acked,
                rejected,
                last_rejection,
            });
        }
    }
    match first {
        Some((state, first_state_after)) => Ok(ProbeReport {
            controller,
            state,
            first_state_after,
            round_trip: None,
            rejected,
            last_rejection,
        }),
        None => Err(ProbeError::NoReading {
            controller,
            after: wait,
            rejected,
            last_rejection,
        }),
    }
}

/// A few lines for an operator: the joints in degrees, torques, flags, faults, round trip.
impl fmt::Display for ProbeReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = &self.state;
        writeln!(
            f,
            "hand controller {}: first reading after {:.1?}, controller time {} us, sequence {}",
            self.controller, self.first_state_after, s.controller_time_us, s.sequence
        )?;
        match self.round_trip {
            Some(rtt) => writeln!(f, "  ping round trip: {rtt:.2?}")?,
            None => writeln!(f, "  ping round trip: not acknowledged")?,
        }
        writeln!(f, "  faults: {}", s.faults)?;
        let [thumb_base, ..] = s.joints;
        writeln!(f, "  thumb base: {:7.2} deg", thumb_base.to_degrees())?;
        for finger in Finger::ALL {
            let i = finger.index();
            let j = s.joints.get(1 + 3 * i..4 + 3 * i).unwrap_or(&[]);
            let t = s.torques.get(i).map(|t| t.as_slice()).unwrap_or(&[]);
            let deg: Vec<String> = j
                .iter()
                .map(|v| format!("{:7.2}", v.to_degrees()))
                .collect();
            let nm: Vec<String> = t.iter().map(|v| format!("{v:6.3}")).collect();
            writeln!(
                f,
                "  {:<6} joints (abd, prox, mid) [{}] deg, torques [{}] Nm{}",
                finger.name(),
                deg.join(", "),
                nm.join(", "),
                if s.blocked.get(i).copied().unwrap_or(false) {
                    ", blocked"
                } else {
                    ""
                }
            )?;
        }
        write!(
            f,
            "  settled: {}; rejected datagrams: {}",
            s.settled, self.rejected
        )
    }
}
