//! The remote end of the link: one UDP socket, a thread that receives the controller's state
//! datagrams, and the outbox of commands awaiting acknowledgement.
//!
//! Why this shape:
//!
//! - **Latest reading in an [`ArcSwapOption`].** The arm's 500 Hz loop reads the hand's state
//!   every cycle, so the read must never wait for the link thread. The thread builds each
//!   reading in a fresh `Arc` and swaps it in; a reader loads it lock-free (no mutex, no
//!   priority inversion), and a reading is never seen half-written.
//! - **Stamping at reception with the run's clock.** The controller's own timestamp is on
//!   another epoch; the run's clock at arrival is what every other device's stamps compare to.
//! - **Re-sends from the link thread, on wall time.** UDP loses datagrams; losing one is a
//!   property of the network, not of the run's (possibly virtual) clock, so the thread re-sends
//!   the latest command until a state datagram acknowledges it (its applied-command sequence),
//!   for every command alike (`command`, `move_to`, `stop`). Only the latest command is kept: a
//!   newer one supersedes it, and the controller ignores an older one arriving late.
//! - **Pings while nothing comes.** A controller streams to the remote it heard last; while no
//!   reading arrives and nothing is pending, the thread sends a ping every re-send interval, so
//!   a freshly opened link (or one whose controller restarted) starts receiving without having
//!   to command the hand.
//! - **The outbox is a mutex**, held only to number, encode and send one 72-byte datagram.
//!   Only command senders and the link thread take it; the 500 Hz `state()` path never does.

use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use arc_swap::ArcSwapOption;
use rosie_drivers::{DriverError, HandState};
use rosie_time::Clock;

use crate::codec_error::CodecError;
use crate::command_datagram::{Command, CommandDatagram};
use crate::config::UdpHandConfig;
use crate::link_error::LinkError;
use crate::link_stats::LinkStats;
use crate::sequence::{self, Sequence};
use crate::state_datagram::StateDatagram;

/// The longest the link thread blocks in one receive, so it notices a shutdown and due
/// re-sends promptly even when no datagram comes.
const MAX_RECEIVE_WAIT: Duration = Duration::from_millis(10);
/// The shortest receive wait: a zero read timeout would mean "block forever".
const MIN_RECEIVE_WAIT: Duration = Duration::from_millis(1);

/// One accepted state datagram.
#[derive(Debug)]
pub(crate) struct Reading {
    /// The reading, stamped with the run's clock at reception.
    pub state: HandState,
    /// The datagram it came in (applied command, faults, controller time).
    pub datagram: StateDatagram,
    /// Wall time of reception, for the staleness limit.
    pub received_at: Instant,
}

/// The command awaiting the controller's acknowledgement.
struct Pending {
    sequence: Sequence,
    bytes: [u8; CommandDatagram::SIZE],
    sent_at: Instant,
}

struct Outbox {
    /// The number the next command gets.
    next: Sequence,
    /// The number of the last command sent, if any.
    last_sent: Option<Sequence>,
    /// The latest move or stop, until acknowledged.
    pending: Option<Pending>,
    /// When anything was last sent (for pacing pings).
    last_send_at: Option<Instant>,
}

#[derive(Default)]
struct Counters {
    received: AtomicU64,
    corrupt: AtomicU64,
    stale: AtomicU64,
    foreign: AtomicU64,
    controller_restarts: AtomicU64,
    sent: AtomicU64,
    resent: AtomicU64,
    io_errors: AtomicU64,
    last_rejection: Mutex<Option<CodecError>>,
}

fn bump(c: &AtomicU64) {
    c.fetch_add(1, Ordering::Relaxed);
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // The guarded values stay consistent at every await-free step, so a panic elsewhere while
    // holding the lock leaves nothing half-updated worth refusing.
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

struct Shared {
    socket: UdpSocket,
    controller: SocketAddr,
    clock: Arc<dyn Clock>,
    resend_interval: Duration,
    latest: ArcSwapOption<Reading>,
    outbox: Mutex<Outbox>,
    counters: Counters,
    running: AtomicBool,
}

/// The socket, its receive thread and the outbox. Dropping it stops and joins the thread.
pub(crate) struct Link {
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
}

impl Link {
    /// Bind, start the receive thread and send the first ping.
    pub fn open(config: &UdpHandConfig, clock: Arc<dyn Clock>) -> Result<Self, LinkError> {
        config.check()?;
        let socket = UdpSocket::bind(config.bind).map_err(|source| LinkError::Bind {
            addr: config.bind,
            source,
        })?;
        let wait = config
            .resend_interval
            .clamp(MIN_RECEIVE_WAIT, MAX_RECEIVE_WAIT);
        socket
            .set_read_timeout(Some(wait))
            .map_err(|source| LinkError::Socket {
                what: "set the read timeout",
                source,
            })?;
        let shared = Arc::new(Shared {
            socket,
            controller: config.controller,
            clock,
            resend_interval: config.resend_interval,
            latest: ArcSwapOption::empty(),
            outbox: Mutex::new(Outbox {
                next: sequence::session_start(),
                last_sent: None,
                pending: None,
                last_send_at: None,
            }),
            counters: Counters::default(),
            running: AtomicBool::new(true),
        });
        let thread = {
            let shared = Arc::clone(&shared);
            std::thread::Builder::new()
                .name("hand-link".into())
                .spawn(move || receive_loop(&shared))
                .map_err(|source| LinkError::Spawn {
                    thread: "hand-link receive",
                    source,
                })?
        };
        Ok(Self {
            shared,
            thread: Some(thread),
        })
    }

    /// The bound local address.
    pub fn local_addr(&self) -> Result<SocketAddr, LinkError> {
        self.shared
            .socket
            .local_addr()
            .map_err(|source| LinkError::Socket {
                what: "read its local address",
                source,
            })
    }

    /// The controller's address.
    pub fn controller(&self) -> SocketAddr {
        self.shared.controller
    }

    /// Number and send `command`; it stays pending (re-sent by the link thread) until the
    /// controller acknowledges it or a newer command replaces it.
    pub fn send(&self, command: Command) -> Result<Sequence, DriverError> {
        let mut outbox = lock(&self.shared.outbox);
        let sequence = outbox.next;
        let bytes = CommandDatagram { sequence, command }.encode();
        // Pending before the first send: a send that fails (a full buffer, a network briefly
        // unreachable) leaves the link thread re-sending it, so a stop is never lost.
        let now = Instant::now();
        outbox.next = sequence.next();
        outbox.last_sent = Some(sequence);
        outbox.last_send_at = Some(now);
        outbox.pending = Some(Pending {
            sequence,
            bytes,
            sent_at: now,
        });
        bump(&self.shared.counters.sent);
        self.shared
            .socket
            .send_to(&bytes, self.shared.controller)
            .map_err(|e| DriverError::ConnectionLost {
                device: "hand",
                reason: format!(
                    "sending a command to {} (it will be sent again): {e}",
                    self.shared.controller
                ),
            })?;
        Ok(sequence)
    }

    /// The number of the last command sent.
    pub fn last_sent(&self) -> Option<Sequence> {
        lock(&self.shared.outbox).last_sent
    }

    /// `f` of the latest reading, without locking or copying it.
    pub fn with_latest<R>(&self, f: impl FnOnce(Option<&Reading>) -> R) -> R {
        let guard = self.shared.latest.load();
        f(guard.as_deref())
    }

    /// The counters.
    pub fn stats(&self) -> LinkStats {
        let c = &self.shared.counters;
        let n = |a: &AtomicU64| a.load(Ordering::Relaxed);
        LinkStats {
            received: n(&c.received),
            corrupt: n(&c.corrupt),
            stale: n(&c.stale),
            foreign: n(&c.foreign),
            controller_restarts: n(&c.controller_restarts),
            sent: n(&c.sent),
            resent: n(&c.resent),
            io_errors: n(&c.io_errors),
            last_rejection: lock(&c.last_rejection).clone(),
        }
    }
}

impl Drop for Link {
    fn drop(&mut self) {
        self.shared.running.store(false, Ordering::SeqCst);
        if let Some(t) = self.thread.take()
            && t.join().is_err()
        {
            tracing::error!("hand link: the receive thread panicked");
        }
    }
}

/// The link thread: receive, decode, publish; re-send and ping between datagrams.
fn receive_loop(shared: &Shared) {
    // One byte more than a state datagram, so a longer datagram shows as too long instead of
    // being silently truncated to the right size.
    let mut buf = [0u8; StateDatagram::SIZE + 1];
    let mut latest_sequence: Option<Sequence> = None;
    while shared.running.load(Ordering::SeqCst) {
        match shared.socket.recv_from(&mut buf) {
            Ok((len, from)) => {
                let bytes = buf.get(..len).unwrap_or(&[]);
                accept(shared, bytes, from, &mut latest_sequence);
            }
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) => {}
            Err(e) => {
                // E.g. an ICMP "port unreachable" reported on the socket (some systems do so
                // for UDP): count it, keep listening, and do not spin on a persistent error.
                bump(&shared.counters.io_errors);
                tracing::debug!("hand link: receive error: {e}");
                std::thread::sleep(MIN_RECEIVE_WAIT);
            }
        }
        keep_sending(shared);
    }
}

/// Decode one datagram from `from` and make it the latest reading if it is the controller's,
/// valid and newer than the last.
fn accept(shared: &Shared, bytes: &[u8], from: SocketAddr, latest: &mut Option<Sequence>) {
    let c = &shared.counters;
    if from != shared.controller {
        bump(&c.foreign);
        return;
    }
    let datagram = match StateDatagram::decode(bytes) {
        Ok(d) => d,
        Err(e) => {
            bump(&c.corrupt);
            tracing::debug!("hand link: rejected a datagram from {from}: {e}");
            *lock(&c.last_rejection) = Some(e);
            return;
        }
    };
    if let Some(last) = *latest {
        if datagram.sequence.is_stale_after(last) {
            bump(&c.stale);
            return;
        }
        if !datagram.sequence.is_after(last) {
            bump(&c.controller_restarts);
            tracing::info!(
                "hand link: controller sequence jumped back from {last} to {}: taken as a restart",
                datagram.sequence
            );
        }
    }
    *latest = Some(datagram.sequence);
    let reading = Reading {
        state: datagram.to_hand_state(shared.clock.now()),
        received_at: Instant::now(),
        datagram,
    };
    if let Some(applied) = reading.datagram.applied {
        let mut outbox = lock(&shared.outbox);
        let acknowledged = match (&outbox.pending, outbox.last_sent) {
            (Some(p), Some(last)) => applied.is_within(p.sequence, last),
            _ => false,
        };
        if acknowledged {
            outbox.pending = None;
        }
    }
    shared.latest.store(Some(Arc::new(reading)));
    bump(&c.received);
}

/// Re-send the pending command when it is overdue; ping when nothing is pending and no reading
/// is coming.
fn keep_sending(shared: &Shared) {
    let now = Instant::now();
    let interval = shared.resend_interval;
    let due = |t: Instant| now.saturating_duration_since(t) >= interval;
    let mut outbox = lock(&shared.outbox);
    if let Some(p) = outbox.pending.as_mut() {
        if due(p.sent_at) {
            p.sent_at = now;
            match shared.socket.send_to(&p.bytes, shared.controller) {
                Ok(_) => bump(&shared.counters.resent),
                Err(e) => {
                    bump(&shared.counters.io_errors);
                    tracing::debug!("hand link: re-send to {} failed: {e}", shared.controller);
                }
            }
        }
        return;
    }
    let quiet = shared
        .latest
        .load()
        .as_deref()
        .is_none_or(|r| due(r.received_at));
    if quiet && outbox.last_send_at.is_none_or(due) {
        let sequence = outbox.next;
        let bytes = CommandDatagram {
            sequence,
            command: Command::Ping,
        }
        .encode();
        outbox.last_send_at = Some(now);
        match shared.socket.send_to(&bytes, shared.controller) {
            Ok(_) => {
                outbox.next = sequence.next();
                outbox.last_sent = Some(sequence);
                bump(&shared.counters.sent);
            }
            Err(e) => {
                bump(&shared.counters.io_errors);
                tracing::debug!("hand link: ping to {} failed: {e}", shared.controller);
            }
        }
    }
}
