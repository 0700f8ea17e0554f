//! [`HandPeer`]: plays the hand controller, with any [`Hand`] behind it, for tests, the
//! simulator and a standalone peer process.
//!
//! It speaks exactly what a controller must: it applies each new command once (a re-send keeps
//! its sequence number and is ignored as a duplicate, as is a command that arrives late), it
//! reports the sequence of the last command it applied in every state datagram, and it streams
//! to the remote it heard last (or a configured one). Two ways to publish, because two kinds of
//! caller need them:
//!
//! - [`HandPeer::publish`] sends one reading now: a simulator calls it from its step, so the
//!   readings follow simulated time, one per step.
//! - [`HandPeer::start_publisher`] runs a thread that publishes at a wall-clock rate (500 Hz by
//!   default, the controller's): a standalone peer process.
//!
//! Commands are applied on the peer's own receive thread, as a controller applies them when they
//! arrive. Fault injection: a seeded fraction of datagrams (both directions) is dropped, and the
//! peer can go silent (the link cut: nothing sent, everything received discarded) or report fault
//! bits. The drop pattern comes from a small generator (`fastrand`) seeded by [`PeerConfig::seed`]; which
//! datagrams it hits still depends on how many pass, which depends on thread timing.

use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use rosie_drivers::{Hand, HandState};

use crate::codec_error::CodecError;
use crate::command_datagram::{Command, CommandDatagram};
use crate::faults::FaultFlags;
use crate::link_error::LinkError;
use crate::sequence::Sequence;
use crate::state_datagram::StateDatagram;

/// The rate of [`HandPeer::start_publisher`] a standalone peer uses: the controller's 500 Hz.
pub const DEFAULT_PUBLISH_RATE_HZ: f64 = 500.0;

/// How long the peer's threads block at most before checking that they should still run.
const THREAD_WAIT: Duration = Duration::from_millis(10);

/// How a [`HandPeer`] is set up.
#[derive(Debug, Clone, PartialEq)]
pub struct PeerConfig {
    /// The address to bind: where remotes send commands (a [`UdpHandConfig::controller`]).
    ///
    /// [`UdpHandConfig::controller`]: crate::UdpHandConfig::controller
    pub bind: SocketAddr,
    /// Where to send state datagrams; `None` (the default) learns it from the latest valid
    /// command's source address, and sends nothing until a command came.
    pub remote: Option<SocketAddr>,
    /// Fraction of datagrams (0 to 1) dropped in each direction, as a lossy network would.
    pub drop_fraction: f64,
    /// Seed of the drop pattern.
    pub seed: u64,
}

impl PeerConfig {
    /// A lossless peer bound to `bind` that learns its remote.
    pub fn new(bind: SocketAddr) -> Self {
        Self {
            bind,
            remote: None,
            drop_fraction: 0.0,
            seed: 0,
        }
    }
}

/// What [`HandPeer::publish`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Published {
    /// A state datagram was sent.
    Sent,
    /// No remote is known yet (no command came and none is configured).
    NoRemote,
    /// The peer is silent (injected).
    Silent,
    /// The datagram was dropped (injected loss).
    Dropped,
}

/// Counters of a [`HandPeer`] since it was bound.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PeerStats {
    /// Valid command datagrams received (duplicates included).
    pub commands: u64,
    /// Commands applied to the device (pings included).
    pub applied: u64,
    /// Commands ignored as re-sends or late arrivals of earlier ones.
    pub duplicates: u64,
    /// Commands the device refused.
    pub refused: u64,
    /// Datagrams that did not decode.
    pub corrupt: u64,
    /// State datagrams sent.
    pub states_sent: u64,
    /// Datagrams dropped by the injected loss, both directions.
    pub dropped: u64,
    /// Datagrams discarded or not sent while silent.
    pub silenced: u64,
    /// Why the last rejected datagram was rejected.
    pub last_rejection: Option<CodecError>,
}

#[derive(Default)]
struct Counters {
    commands: AtomicU64,
    applied: AtomicU64,
    duplicates: AtomicU64,
    refused: AtomicU64,
    corrupt: AtomicU64,
    states_sent: AtomicU64,
    dropped: AtomicU64,
    silenced: AtomicU64,
}

fn bump(c: &AtomicU64) {
    c.fetch_add(1, Ordering::Relaxed);
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // Every update under these locks is a few plain stores: nothing half-done to refuse.
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// The seeded loss.
struct Loss {
    rng: fastrand::Rng,
    fraction: f64,
}

/// What the controller knows of its remote.
#[derive(Default)]
struct Session {
    /// Where states go.
    remote: Option<SocketAddr>,
    /// The last command's sequence (applied or refused), to spot duplicates.
    last_received: Option<Sequence>,
    /// The last command applied.
    applied: Option<Sequence>,
    /// The device refused the last command.
    refused: bool,
    /// The last reading the device gave, sent (flagged) while it gives none.
    last_good: Option<HandState>,
    /// Why the last datagram was rejected.
    last_rejection: Option<CodecError>,
}

struct Shared {
    socket: UdpSocket,
    device: Arc<dyn Hand>,
    configured_remote: Option<SocketAddr>,
    running: AtomicBool,
    silent: AtomicBool,
    injected_faults: AtomicU32,
    next_state: AtomicU32,
    loss: Mutex<Loss>,
    session: Mutex<Session>,
    counters: Counters,
}

/// A publisher thread and its stop flag.
struct Publisher {
    stop: Arc<AtomicBool>,
    thread: JoinHandle<()>,
}

/// A simulated hand controller on a UDP socket. Dropping it stops its threads.
pub struct HandPeer {
    shared: Arc<Shared>,
    receiver: Option<JoinHandle<()>>,
    publisher: Mutex<Option<Publisher>>,
}

fn check_fraction(f: f64) -> Result<f64, LinkError> {
    if (0.0..=1.0).contains(&f) {
        Ok(f)
    } else {
        Err(LinkError::Config {
            reason: format!("drop fraction {f} outside 0..=1"),
        })
    }
}

impl HandPeer {
    /// Bind `config.bind` and start applying commands to `device`.
    pub fn bind(device: Arc<dyn Hand>, config: PeerConfig) -> Result<Self, LinkError> {
        let fraction = check_fraction(config.drop_fraction)?;
        let socket = UdpSocket::bind(config.bind).map_err(|source| LinkError::Bind {
            addr: config.bind,
            source,
        })?;
        socket
            .set_read_timeout(Some(THREAD_WAIT))
            .map_err(|source| LinkError::Socket {
                what: "set the read timeout",
                source,
            })?;
        let shared = Arc::new(Shared {
            socket,
            device,
            configured_remote: config.remote,
            running: AtomicBool::new(true),
            silent: AtomicBool::new(false),
            injected_faults: AtomicU32::new(0),
            // A fresh start for every peer, as the remote's commands have: a remote that heard
            // an earlier controller must not take this one's readings for late copies.
            next_state: AtomicU32::new(crate::sequence::session_start().value()),
            loss: Mutex::new(Loss {
                rng: fastrand::Rng::with_seed(config.seed),
                fraction,
            }),
            session: Mutex::new(Session {
                remote: config.remote,
                ..Session::default()
            }),
            counters: Counters::default(),
        });
        let receiver = {
            let shared = Arc::clone(&shared);
            std::thread::Builder::new()
                .name("hand-peer-rx".into())
                .spawn(move || shared.receive_loop())
                .map_err(|source| LinkError::Spawn {
                    thread: "hand peer receive",
                    source,
                })?
        };
        Ok(Self {
            shared,
            receiver: Some(receiver),
            publisher: Mutex::new(None),
        })
    }

    /// The bound address (where remotes send commands).
    pub fn local_addr(&self) -> Result<SocketAddr, LinkError> {
        self.shared
            .socket
            .local_addr()
            .map_err(|source| LinkError::Socket {
                what: "read its local address",
                source,
            })
    }

    /// Where state datagrams go, if known.
    pub fn remote(&self) -> Option<SocketAddr> {
        lock(&self.shared.session).remote
    }

    /// The sequence of the last command applied.
    pub fn applied(&self) -> Option<Sequence> {
        lock(&self.shared.session).applied
    }

    /// Read the device and send one state datagram to the remote.
    pub fn publish(&self) -> Result<Published, LinkError> {
        self.shared.publish()
    }

    /// Send one state datagram with a reading the caller took: for a simulator's step, which
    /// runs with its world locked and so cannot let the peer read the device itself. The
    /// reading must be at least as new as every command applied so far, which holds when the
    /// commands the peer applies wait for the same lock the step holds.
    pub fn publish_state(
        &self,
        reading: Result<HandState, rosie_drivers::DriverError>,
    ) -> Result<Published, LinkError> {
        self.shared.publish_from(|| reading)
    }

    /// Publish from a thread of the peer's own at `rate_hz` (wall clock), replacing a running
    /// one; [`DEFAULT_PUBLISH_RATE_HZ`] is the controller's rate.
    pub fn start_publisher(&self, rate_hz: f64) -> Result<(), LinkError> {
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(LinkError::Config {
                reason: format!("publish rate {rate_hz} Hz is not positive"),
            });
        }
        let period = Duration::try_from_secs_f64(1.0 / rate_hz).map_err(|e| LinkError::Config {
            reason: format!("publish rate {rate_hz} Hz: {e}"),
        })?;
        self.stop_publisher();
        let stop = Arc::new(AtomicBool::new(false));
        let thread = {
            let (shared, stop) = (Arc::clone(&self.shared), Arc::clone(&stop));
            std::thread::Builder::new()
                .name("hand-peer-tx".into())
                .spawn(move || shared.publish_loop(period, &stop))
                .map_err(|source| LinkError::Spawn {
                    thread: "hand peer publisher",
                    source,
                })?
        };
        *lock(&self.publisher) = Some(Publisher { stop, thread });
        Ok(())
    }

    /// Stop the publisher thread, if one runs.
    pub fn stop_publisher(&self) {
        let running = lock(&self.publisher).take();
        if let Some(p) = running {
            p.stop.store(true, Ordering::SeqCst);
            if p.thread.join().is_err() {
                tracing::error!("hand peer: the publisher thread panicked");
            }
        }
    }

    /// Go silent (`true`: send nothing, discard everything received, as a cut link) or speak
    /// again.
    pub fn set_silent(&self, silent: bool) {
        self.shared.silent.store(silent, Ordering::SeqCst);
    }

    /// Change the fraction of datagrams dropped (0 to 1).
    pub fn set_drop_fraction(&self, fraction: f64) -> Result<(), LinkError> {
        lock(&self.shared.loss).fraction = check_fraction(fraction)?;
        Ok(())
    }

    /// Report `faults` in every state datagram from now on (on top of the peer's own).
    pub fn set_faults(&self, faults: FaultFlags) {
        self.shared
            .injected_faults
            .store(faults.bits(), Ordering::SeqCst);
    }

    /// The counters.
    pub fn stats(&self) -> PeerStats {
        let c = &self.shared.counters;
        let n = |a: &AtomicU64| a.load(Ordering::Relaxed);
        PeerStats {
            commands: n(&c.commands),
            applied: n(&c.applied),
            duplicates: n(&c.duplicates),
            refused: n(&c.refused),
            corrupt: n(&c.corrupt),
            states_sent: n(&c.states_sent),
            dropped: n(&c.dropped),
            silenced: n(&c.silenced),
            last_rejection: lock(&self.shared.session).last_rejection.clone(),
        }
    }
}

impl Drop for HandPeer {
    fn drop(&mut self) {
        self.stop_publisher();
        self.shared.running.store(false, Ordering::SeqCst);
        if let Some(t) = self.receiver.take()
            && t.join().is_err()
        {
            tracing::error!("hand peer: the receive thread panicked");
        }
    }
}

impl Shared {
    /// True when the injected loss takes this datagram.
    fn lose(&self) -> bool {
        let mut loss = lock(&self.loss);
        let fraction = loss.fraction;
        fraction > 0.0 && loss.rng.f64() < fraction
    }

    fn publish(&self) -> Result<Published, LinkError> {
        self.publish_from(|| self.device.state())
    }

    fn publish_from(
        &self,
        read: impl FnOnce() -> Result<HandState, rosie_drivers::DriverError>,
    ) -> Result<Published, LinkError> {
        if self.silent.load(Ordering::SeqCst) {
            bump(&self.counters.silenced);
            return Ok(Published::Silent);
        }
        // The applied sequence is read before the device, so the reading is at least as new as
        // the command it claims to reflect (commands are applied to the device before their
        // sequence is recorded).
        let (remote, applied, refused, last_good) = {
            let s = lock(&self.session);
            (s.remote, s.applied, s.refused, s.last_good.clone())
        };
        let Some(remote) = remote else {
            return Ok(Published::NoRemote);
        };
        let mut faults = FaultFlags::from_bits(self.injected_faults.load(Ordering::SeqCst));
        if refused {
            faults = faults | FaultFlags::COMMAND_REFUSED;
        }
        let state = match read() {
            Ok(state) => {
                lock(&self.session).last_good = Some(state.clone());
                state
            }
            Err(e) => {
                tracing::debug!("hand peer: the device gives no reading: {e}");
                faults = faults | FaultFlags::HAND_OFFLINE;
                let mut stale = last_good.unwrap_or_else(|| HandState {
                    stamp: Duration::ZERO,
                    joints: Default::default(),
                    torques: [[0.0; 3]; 4],
                    blocked: [false; 4],
                    settled: false,
                });
                stale.settled = false;
                stale
            }
        };
        let sequence = Sequence::new(self.next_state.fetch_add(1, Ordering::SeqCst));
        let bytes = StateDatagram::from_hand_state(sequence, applied, &state, faults).encode();
        if self.lose() {
            bump(&self.counters.dropped);
            return Ok(Published::Dropped);
        }
        self.socket
            .send_to(&bytes, remote)
            .map_err(|source| LinkError::Send { to: remote, source })?;
        bump(&self.counters.states_sent);
        Ok(Published::Sent)
    }

    fn publish_loop(&self, period: Duration, stop: &AtomicBool) {
        let mut next = Instant::now();
        while !stop.load(Ordering::SeqCst) {
            let now = Instant::now();
            if now >= next {
                if let Err(e) = self.publish() {
                    tracing::debug!("hand peer: publish failed: {e}");
                }
                // Keep the rate without bursting to catch up after a stall.
                next = next.checked_add(period).unwrap_or(now).max(now);
                continue;
            }
            std::thread::sleep(next.saturating_duration_since(now).min(THREAD_WAIT));
        }
    }

    fn receive_loop(&self) {
        let mut buf = [0u8; CommandDatagram::SIZE + 1];
        while self.running.load(Ordering::SeqCst) {
            match self.socket.recv_from(&mut buf) {
                Ok((len, from)) => self.receive(buf.get(..len).unwrap_or(&[]), from),
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) => {}
                Err(e) => {
                    tracing::debug!("hand peer: receive error: {e}");
                    std::thread::sleep(Duration::from_millis(1));
                }
            }
        }
    }

    fn receive(&self, bytes: &[u8], from: SocketAddr) {
        let c = &self.counters;
        if self.silent.load(Ordering::SeqCst) {
            bump(&c.silenced);
            return;
        }
        if self.lose() {
            bump(&c.dropped);
            return;
        }
        let datagram = match CommandDatagram::decode(bytes) {
            Ok(d) => d,
            Err(e) => {
                bump(&c.corrupt);
                tracing::debug!("hand peer: rejected a datagram from {from}: {e}");
                lock(&self.session).last_rejection = Some(e);
                return;
            }
        };
        bump(&c.commands);
        {
            let mut s = lock(&self.session);
            if self.configured_remote.is_none() {
                s.remote = Some(from);
            }
            if s.last_received
                .is_some_and(|last| datagram.sequence.is_stale_after(last))
            {
                bump(&c.duplicates);
                return;
            }
            s.last_received = Some(datagram.sequence);
        }
        // Applied outside the session lock: a device call may take a while (a simulator's world
        // lock), and `publish` must not wait for it.
        let result = match (&datagram.command, datagram.command.to_hand_command()) {
            (_, Some(command)) => self.device.command(&command),
            (Command::Stop, None) => self.device.stop(),
            (Command::Move { .. } | Command::Ping, None) => Ok(()),
        };
        let mut s = lock(&self.session);
        match result {
            Ok(()) => {
                s.applied = Some(datagram.sequence);
                s.refused = false;
                bump(&c.applied);
            }
            Err(e) => {
                tracing::warn!(
                    "hand peer: the hand refused command {}: {e}",
                    datagram.sequence
                );
                s.refused = true;
                bump(&c.refused);
            }
        }
    }
}
