//! [`UdpHand`]: the [`Hand`] of a hand controller on the network.
//!
//! The trait's promises and how they are kept:
//!
//! - `state()` never waits: it reads the link thread's latest reading lock-free
//!   (see the `link` module) and only judges its age (wall time, since datagrams arrive in wall
//!   time whatever the run's clock does) and the controller's fault word.
//! - Commands are validated against the configured [`HandLimits`] before anything is sent, and
//!   must survive the datagram's f32.
//! - `move_to` waits on the run's clock (a 2 ms poll with `Clock::sleep_until`, so it works under
//!   any executor and in virtual time) for a reading that reflects its command (the controller's
//!   applied-command sequence at or after it) and reports `settled`. A reading from before the
//!   command arrived could show the fingers settled at the old target; the sequence rules it out.
//! - A `move_to` that is dropped or fails sends a stop (a drop guard), the trait's rule; so does
//!   one refused as invalid (nothing of it was sent, but the trait promises a stop on any error).
//! - Errors: no reading yet is [`DriverError::Timeout`], readings that stopped coming are
//!   [`DriverError::ConnectionLost`], a fault bit from the controller is
//!   [`DriverError::Faulted`] naming the faults. The `after` of a timeout about readings is
//!   wall time (that is what the staleness limit measures); the `after` of a move that did not
//!   settle is the caller's timeout on the run's clock.

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{Duration, Instant};

use rosie_drivers::{DriverError, DriverFuture, Hand, HandCommand, HandLimits, HandState};
use rosie_time::Clock;

use crate::command_datagram::Command;
use crate::config::UdpHandConfig;
use crate::link::{Link, Reading};
use crate::link_error::LinkError;
use crate::link_stats::LinkStats;
use crate::sequence::Sequence;

/// How often `move_to` looks at the latest reading (on the run's clock): one controller cycle.
const POLL: Duration = Duration::from_millis(2);

/// The DLR-HIT hand behind a hand controller, over UDP.
///
/// Opening binds the socket and starts the link thread, which pings the controller until its
/// readings arrive; until then `state()` fails with [`DriverError::Timeout`]. Dropping the hand
/// stops the thread (it does not stop the fingers: the controller keeps the last target).
pub struct UdpHand {
    link: Link,
    config: UdpHandConfig,
    clock: Arc<dyn Clock>,
    opened_at: Instant,
}

/// What the latest reading is worth to a caller.
enum Verdict<'a> {
    /// Recent and fault-free.
    Fresh(&'a Reading),
    /// None recent yet, but the wait has not exceeded the staleness limit.
    NotYet,
    /// The link or the hand failed.
    Failed(DriverError),
}

impl UdpHand {
    /// Bind `config.bind` and start talking to `config.controller`; readings are stamped with
    /// `clock`, the run's clock.
    pub fn open(config: UdpHandConfig, clock: Arc<dyn Clock>) -> Result<Self, LinkError> {
        let link = Link::open(&config, Arc::clone(&clock))?;
        Ok(Self {
            link,
            config,
            clock,
            opened_at: Instant::now(),
        })
    }

    /// The local address the link is bound to (where the controller sends state datagrams).
    pub fn local_addr(&self) -> Result<SocketAddr, LinkError> {
        self.link.local_addr()
    }

    /// The configuration the hand was opened with.
    pub fn config(&self) -> &UdpHandConfig {
        &self.config
    }

    /// The link's counters (received, corrupt, stale, re-sent, ...).
    pub fn link_stats(&self) -> LinkStats {
        self.link.stats()
    }

    /// Judge the latest reading; `waiting_since` is when the caller started expecting one.
    fn judge<'a>(&self, reading: Option<&'a Reading>, waiting_since: Instant) -> Verdict<'a> {
        let limit = self.config.staleness;
        match reading {
            Some(r) if r.received_at.elapsed() <= limit => {
                if r.datagram.faults.is_empty() {
                    Verdict::Fresh(r)
                } else {
                    Verdict::Failed(DriverError::Faulted {
                        device: "hand",
                        reason: format!("the hand controller reports: {}", r.datagram.faults),
                    })
                }
            }
            _ if waiting_since.elapsed() <= limit => Verdict::NotYet,
            None => Verdict::Failed(DriverError::Timeout {
                device: "hand",
                what: "a first state datagram from the hand controller",
                after: waiting_since.elapsed(),
            }),
            Some(r) => Verdict::Failed(DriverError::ConnectionLost {
                device: "hand",
                reason: format!(
                    "no state datagram from {} for {:.0?} (the limit is {:.0?})",
                    self.link.controller(),
                    r.received_at.elapsed(),
                    limit
                ),
            }),
        }
    }

    /// Validate and send a move; its sequence number.
    fn send_move(&self, command: &HandCommand) -> Result<Sequence, DriverError> {
        command.validate(&self.config.limits)?;
        let wire = Command::from_hand_command(command)?;
        self.link.send(wire)
    }

    /// Send `command` and wait on the run's clock until a reading reflecting it is settled.
    async fn settle(
        &self,
        command: HandCommand,
        timeout: Duration,
    ) -> Result<HandState, DriverError> {
        let sequence = self.send_move(&command)?;
        let sent_at = Instant::now();
        let deadline = self.clock.now().saturating_add(timeout);
        let mut acknowledged = false;
        loop {
            let wake = self.clock.now().saturating_add(POLL).min(deadline);
            self.clock.sleep_until(wake).await;
            let last_sent = self.link.last_sent().unwrap_or(sequence);
            let outcome = self.link.with_latest(|r| match self.judge(r, sent_at) {
                Verdict::Fresh(r) => {
                    // A later command (from another caller) supersedes this one; the move then
                    // completes when the hand settles under it.
                    let reflects = r
                        .datagram
                        .applied
                        .is_some_and(|a| a.is_within(sequence, last_sent));
                    acknowledged |= reflects;
                    (reflects && r.datagram.settled).then(|| Ok(r.state.clone()))
                }
                Verdict::NotYet => None,
                Verdict::Failed(e) => Some(Err(e)),
            });
            if let Some(result) = outcome {
                return result;
            }
            if self.clock.now() >= deadline {
                return Err(DriverError::Timeout {
                    device: "hand",
                    what: if acknowledged {
                        "the fingers to settle"
                    } else {
                        "the hand controller to acknowledge the move"
                    },
                    after: timeout,
                });
            }
        }
    }
}

/// Sends a stop when dropped armed: the `move_to` future's guard.
struct StopOnDrop<'a> {
    hand: Option<&'a UdpHand>,
}

impl Drop for StopOnDrop<'_> {
    fn drop(&mut self) {
        if let Some(hand) = self.hand
            && let Err(e) = hand.stop()
        {
            tracing::warn!("hand: could not send the stop of an abandoned move: {e}");
        }
    }
}

impl Hand for UdpHand {
    fn limits(&self) -> &HandLimits {
        &self.config.limits
    }

    fn state(&self) -> Result<HandState, DriverError> {
        self.link
            .with_latest(|r| match self.judge(r, self.opened_at) {
                Verdict::Fresh(r) => Ok(r.state.clone()),
                Verdict::NotYet => Err(DriverError::Timeout {
                    device: "hand",
                    what: "a first state datagram from the hand controller",
                    after: self.opened_at.elapsed(),
                }),
                Verdict::Failed(e) => Err(e),
            })
    }

    fn command(&self, command: &HandCommand) -> Result<(), DriverError> {
        self.send_move(command).map(|_| ())
    }

    fn move_to(&self, command: HandCommand, timeout: Duration) -> DriverFuture<'_, HandState> {
        Box::pin(async move {
            let mut guard = StopOnDrop { hand: Some(self) };
            let result = self.settle(command, timeout).await;
            if result.is_ok() {
                guard.hand = None;
            }
            result
        })
    }

    fn stop(&self) -> Result<(), DriverError> {
        self.link.send(Command::Stop).map(|_| ())
    }
}
