//! What can be done to the simulated controller's link: loss, delay, reordering, a quality drop,
//! silence. Set before the run ([`PeerFaults`]) or while it runs ([`PeerControl`]), so a test can
//! cut 20 measurements in a row at the moment it chooses.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicI32, AtomicU32, AtomicU64, Ordering};
use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::modes::{FriState, Quality};

/// Random faults, drawn per datagram from a seeded generator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PeerFaults {
    /// Probability that a measurement is not sent (lost on the way to the remote).
    pub measurement_loss: f64,
    /// Probability that a received answer is thrown away (lost on the way back).
    pub answer_loss: f64,
    /// Probability that a measurement is sent late, by `delay_by`.
    pub delay: f64,
    /// How late a delayed measurement is sent.
    #[serde(with = "humantime_serde")]
    pub delay_by: Duration,
    /// Probability that a measurement is held back and sent after the next one.
    pub reorder: f64,
    /// Seed of the generator.
    pub seed: u64,
}

impl Default for PeerFaults {
    fn default() -> Self {
        Self {
            measurement_loss: 0.0,
            answer_loss: 0.0,
            delay: 0.0,
            delay_by: Duration::from_millis(1),
            reorder: 0.0,
            seed: 1,
        }
    }
}

impl PeerFaults {
    /// Datagram loss `p` in both directions.
    pub fn loss(p: f64, seed: u64) -> Self {
        Self {
            measurement_loss: p,
            answer_loss: p,
            seed,
            ..Self::default()
        }
    }

    /// Whether every probability is in [0, 1].
    pub fn check(&self) -> Result<(), String> {
        for (name, p) in [
            ("measurement_loss", self.measurement_loss),
            ("answer_loss", self.answer_loss),
            ("delay", self.delay),
            ("reorder", self.reorder),
        ] {
            if !(0.0..=1.0).contains(&p) {
                return Err(format!("{name} {p} is not a probability in [0, 1]"));
            }
        }
        Ok(())
    }
}

const NO_QUALITY: i32 = i32::MIN;

/// Live controls and counters of a running peer, shared with whoever injects faults.
#[derive(Debug, Default)]
pub(crate) struct Shared {
    pub(crate) lose_next: AtomicU32,
    pub(crate) forced_quality: AtomicI32,
    pub(crate) silent: AtomicBool,
    pub(crate) released: AtomicBool,
    pub(crate) drop_answers: AtomicBool,
    pub(crate) restart: AtomicBool,
    /// A loss probability set while running (f64 bits; NaN: the configured one).
    pub(crate) loss: AtomicU64,
    pub(crate) cycles: AtomicU64,
    pub(crate) sent: AtomicU64,
    pub(crate) answered: AtomicU64,
    pub(crate) missed: AtomicU64,
    pub(crate) rejected: AtomicU64,
    pub(crate) applied: AtomicU64,
    pub(crate) state: AtomicI32,
    pub(crate) quality: AtomicI32,
    pub(crate) entered: AtomicU64,
    pub(crate) left: AtomicU64,
    pub(crate) arm_faults: AtomicU64,
}

/// A handle on a running peer: inject faults and read what it saw.
#[derive(Debug, Clone)]
pub struct PeerControl(pub(crate) Arc<Shared>);

/// A peer's counters at one moment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct PeerReport {
    /// Cycles run.
    pub cycles: u64,
    /// Measurements sent.
    pub sent: u64,
    /// Answers received in time.
    pub answered: u64,
    /// Cycles without an answer (lost either way, or late).
    pub missed: u64,
    /// Datagrams refused by the decoder.
    pub rejected: u64,
    /// Commands applied to the arm.
    pub applied: u64,
    /// Times command mode was entered.
    pub entered: u64,
    /// Times it was left (on request, or forced by a fault or a quality drop).
    pub left: u64,
    /// Times the arm behind the peer was found faulted by its controller checks.
    pub arm_faults: u64,
}

impl PeerControl {
    pub(crate) fn new() -> Self {
        let s = Shared::default();
        s.forced_quality.store(NO_QUALITY, Ordering::Relaxed);
        s.loss.store(f64::NAN.to_bits(), Ordering::Relaxed);
        s.state.store(
            i32::from(FriState::Monitor.to_wire() as i16),
            Ordering::Relaxed,
        );
        Self(Arc::new(s))
    }

    /// Lose the next `n` measurements, in a row.
    pub fn lose_next(&self, n: u32) {
        self.0.lose_next.store(n, Ordering::Relaxed);
    }

    /// Report `quality` from now on, whatever the link does; `None` returns to the measured one.
    pub fn force_quality(&self, quality: Option<Quality>) {
        let v = quality.map_or(NO_QUALITY, |q| i32::from(q.to_wire() as i16));
        self.0.forced_quality.store(v, Ordering::Relaxed);
    }

    pub(crate) fn forced(&self) -> Option<Quality> {
        match self.0.forced_quality.load(Ordering::Relaxed) {
            NO_QUALITY => None,
            v => Quality::from_wire(v as i16 as u16).ok(),
        }
    }

    /// Lose datagrams with probability `p` each way from now on, instead of the configured
    /// rates (`None`: the configured rates again). A probability outside [0, 1] is clamped.
    pub fn set_loss(&self, p: Option<f64>) {
        let v = p.map_or(
            f64::NAN,
            |p| if p.is_nan() { 0.0 } else { p.clamp(0.0, 1.0) },
        );
        self.0.loss.store(v.to_bits(), Ordering::Relaxed);
    }

    pub(crate) fn loss(&self) -> Option<f64> {
        let v = f64::from_bits(self.0.loss.load(Ordering::Relaxed));
        (!v.is_nan()).then_some(v)
    }

    /// Throw away every answer from now on (`true`), as a link that carries measurements out but
    /// nothing back.
    pub fn drop_answers(&self, drop: bool) {
        self.0.drop_answers.store(drop, Ordering::Relaxed);
    }

    /// Start the datagram counter again at the next cycle, as the KRL program's `friClose` and
    /// `friOpen` do.
    pub fn restart_counter(&self) {
        self.0.restart.store(true, Ordering::Relaxed);
    }

    /// Stop sending measurements (the controller's side of the link goes quiet).
    pub fn set_silent(&self, silent: bool) {
        self.0.silent.store(silent, Ordering::Relaxed);
    }

    /// Stop waiting for answers (`true`): the remote has closed, so a lock-step peer must not
    /// hold its stepper for the answer timeout on every cycle. Measurements still go out.
    pub fn release(&self, released: bool) {
        self.0.released.store(released, Ordering::Relaxed);
    }

    /// The interface state the peer is in now.
    pub fn state(&self) -> FriState {
        FriState::from_wire(self.0.state.load(Ordering::Relaxed) as i16 as u16)
            .unwrap_or(FriState::Invalid)
    }

    /// The quality the peer reported last.
    pub fn quality(&self) -> Quality {
        Quality::from_wire(self.0.quality.load(Ordering::Relaxed) as i16 as u16)
            .unwrap_or(Quality::Invalid)
    }

    /// The counters now.
    pub fn report(&self) -> PeerReport {
        let r = |a: &AtomicU64| a.load(Ordering::Relaxed);
        let s = &self.0;
        PeerReport {
            cycles: r(&s.cycles),
            sent: r(&s.sent),
            answered: r(&s.answered),
            missed: r(&s.missed),
            rejected: r(&s.rejected),
            applied: r(&s.applied),
            entered: r(&s.entered),
            left: r(&s.left),
            arm_faults: r(&s.arm_faults),
        }
    }
}
