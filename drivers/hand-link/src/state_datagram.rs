//! The state datagram, controller to remote: one reading of the hand (136 bytes).
//!
//! Fixed size and fixed offsets, so a reading decodes without any length field to trust. Values
//! are f32 like FRI's, which is ample for joint angles (1e-7 rad) and torques. The datagram
//! carries the sequence number of the last command the controller applied, so a remote tells a
//! reading that already reflects its command from one taken before the command arrived; the
//! status byte says whether that field is meaningful at all (a controller that has applied no
//! command yet). See `PROTOCOL.md` for the table.

use std::time::Duration;

use rosie_drivers::{FingerJoints, HandJoints, HandState};

use crate::codec_error::CodecError;
use crate::faults::FaultFlags;
use crate::frame::{self, Writer, kind};
use crate::sequence::Sequence;

/// Status byte (offset 125), bit 0: every finger is at its target or blocked.
const SETTLED: u8 = 1 << 0;
/// Status byte, bit 1: the applied-command field holds a command's sequence number.
const APPLIED: u8 = 1 << 1;
/// Blocked byte (offset 124): one bit per finger, bit `Finger::index`.
const BLOCKED_MASK: u8 = 0b1111;

/// One reading as the controller sends it.
#[derive(Debug, Clone, PartialEq)]
pub struct StateDatagram {
    /// This datagram's number; the controller counts up by one per datagram.
    pub sequence: Sequence,
    /// The controller's own time of the reading (µs since its epoch). Not the run's clock: the
    /// remote stamps readings with the run's clock when they arrive.
    pub controller_time_us: u64,
    /// The last command the controller applied, `None` before its first.
    pub applied: Option<Sequence>,
    /// The 13 joint positions (rad), in [`HandJoints::to_array`] order.
    pub joints: [f32; 13],
    /// Joint torques (Nm) per finger (by `Finger::index`): abduction, proximal, middle.
    pub torques: [[f32; 3]; 4],
    /// Per finger: held back from its target by resistance.
    pub blocked: [bool; 4],
    /// Every finger at its target or blocked.
    pub settled: bool,
    /// The controller's faults.
    pub faults: FaultFlags,
}

impl StateDatagram {
    /// The datagram's size in bytes.
    pub const SIZE: usize = 136;

    /// A datagram of the reading `state` (its stamp becomes the controller time, in µs).
    pub fn from_hand_state(
        sequence: Sequence,
        applied: Option<Sequence>,
        state: &HandState,
        faults: FaultFlags,
    ) -> Self {
        Self {
            sequence,
            controller_time_us: u64::try_from(state.stamp.as_micros()).unwrap_or(u64::MAX),
            applied,
            joints: state.joints.to_array().map(|v| v as f32),
            torques: state.torques.map(|f| f.map(|v| v as f32)),
            blocked: state.blocked,
            settled: state.settled,
            faults,
        }
    }

    /// The reading as a [`HandState`] stamped `stamp` (the run's clock at reception).
    pub fn to_hand_state(&self, stamp: Duration) -> HandState {
        HandState {
            stamp,
            joints: joints_from_array(self.joints.map(f64::from)),
            torques: self.torques.map(|f| f.map(f64::from)),
            blocked: self.blocked,
            settled: self.settled,
        }
    }

    /// The datagram's bytes.
    pub fn encode(&self) -> [u8; Self::SIZE] {
        let mut w = Writer::<{ Self::SIZE }>::new(kind::STATE, self.sequence);
        w.u64(self.controller_time_us);
        w.u32(self.applied.map_or(0, Sequence::value));
        w.f32s(&self.joints);
        for finger in &self.torques {
            w.f32s(finger);
        }
        let blocked = self
            .blocked
            .iter()
            .enumerate()
            .fold(0u8, |bits, (i, &b)| bits | (u8::from(b) << i));
        w.u8(blocked);
        let mut status = 0;
        if self.settled {
            status |= SETTLED;
        }
        if self.applied.is_some() {
            status |= APPLIED;
        }
        w.u8(status);
        w.zeros(2);
        w.u32(self.faults.bits());
        w.seal()
    }

    /// Decode a received datagram, rejecting anything that is not exactly a well-formed state
    /// datagram of this version.
    pub fn decode(bytes: &[u8]) -> Result<Self, CodecError> {
        let opened = frame::open(bytes, "state", Self::SIZE)?;
        if opened.kind != kind::STATE {
            return Err(CodecError::UnexpectedKind {
                datagram: "state",
                found: opened.kind,
            });
        }
        let mut r = opened.fields;
        let controller_time_us = r.u64()?;
        let applied_at = r.offset();
        let applied_raw = r.u32()?;
        let joints = r.finite_f32s::<13>("joint position")?;
        let mut torques = [[0.0; 3]; 4];
        for (i, finger) in torques.iter_mut().enumerate() {
            for (j, v) in finger.iter_mut().enumerate() {
                *v = r.finite_f32("joint torque", 3 * i + j)?;
            }
        }
        let blocked_at = r.offset();
        let blocked_bits = r.u8()?;
        reserved(blocked_bits & !BLOCKED_MASK, "blocked bits", blocked_at)?;
        let blocked = [0, 1, 2, 3].map(|i| blocked_bits & (1 << i) != 0);
        let status_at = r.offset();
        let status = r.u8()?;
        reserved(status & !(SETTLED | APPLIED), "status bits", status_at)?;
        r.zeros("reserved", 2)?;
        let faults = FaultFlags::from_bits(r.u32()?);
        let applied = if status & APPLIED != 0 {
            Some(Sequence::new(applied_raw))
        } else {
            // One encoding per value: without the flag the field must be zero.
            reserved_u32(applied_raw, "applied command (none applied)", applied_at)?;
            None
        };
        Ok(Self {
            sequence: opened.sequence,
            controller_time_us,
            applied,
            joints,
            torques,
            blocked,
            settled: status & SETTLED != 0,
            faults,
        })
    }
}

fn reserved(bits: u8, field: &'static str, offset: usize) -> Result<(), CodecError> {
    reserved_u32(u32::from(bits), field, offset)
}

fn reserved_u32(bits: u32, field: &'static str, offset: usize) -> Result<(), CodecError> {
    if bits == 0 {
        Ok(())
    } else {
        Err(CodecError::ReservedBits {
            field,
            offset,
            value: bits,
        })
    }
}

/// The inverse of [`HandJoints::to_array`].
pub(crate) fn joints_from_array(a: [f64; 13]) -> HandJoints {
    let [thumb_base, t0, t1, t2, f0, f1, f2, m0, m1, m2, r0, r1, r2] = a;
    HandJoints {
        thumb_base,
        fingers: [
            FingerJoints::new(t0, t1, t2),
            FingerJoints::new(f0, f1, f2),
            FingerJoints::new(m0, m1, m2),
            FingerJoints::new(r0, r1, r2),
        ],
    }
}
