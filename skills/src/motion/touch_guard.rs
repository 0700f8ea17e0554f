//! The finger-torque watch of an approach, run inside the arm's 500 Hz cycle (seed paper, section
//! VI-A: "a collision can simply be detected by applying a threshold on the filtered torque
//! streams", Fig. 9(b)).
//!
//! Why in the cycle and not in the skill: a skill sees the hand at the tree's tick, tens of
//! milliseconds apart, and by then the arm has pushed the finger further into whatever it met.
//! The arm's cycle already receives the hand's newest reading every 2 ms (the backend passes it
//! to [`ArmCycle::run_cycle`](rosie_drivers::arm_loop::ArmCycle::run_cycle)), so the crossing is
//! seen in the cycle of the reading that shows it and the arm brakes from that same cycle on.
//!
//! The watch compares each finger's low-pass-filtered base and middle torques with their values
//! when the watched goal began (its *baseline*): the sensors' zero offsets and slow drift, and
//! the fingers' own weight in the hand's orientation, cancel, and only what changed during the
//! approach counts. A crossing is latched for the goal: the loop holds the arm and reports
//! [`MotionStatus::Touched`](crate::motion::MotionStatus::Touched) with the [`FingerTouch`] until
//! the skill sets another goal.

use std::time::Duration;

use rosie_drivers::{Finger, HandState, JointVector};
use serde::{Deserialize, Serialize};

use super::error::{MotionError, positive};

/// What the watch looks for: set it on a goal ([`MotionTarget::guard`](crate::motion::MotionTarget::guard)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TouchGuard {
    /// Change of a filtered finger torque from its baseline that means contact (Nm).
    pub threshold: f64,
    /// Time constant of the low-pass filter on each torque stream.
    pub filter: Duration,
}

impl TouchGuard {
    /// The watch an approach runs with: 0.08 Nm through a 20 ms filter.
    ///
    /// Sources: the simulated (and the DLR-HIT hand's specified) sensor noise is 0.012 Nm per
    /// reading; a 20 ms first-order filter over 2 ms readings leaves sqrt(2 ms / 40 ms) of it,
    /// 0.0027 Nm, so 0.08 Nm is 30 standard deviations of noise — no false trip in a mission's
    /// millions of samples. A finger pressed by the arm pushes back with its position stiffness up
    /// to its force limit times its lever (about 1 Nm at a 10 N limit and 0.1 m), so a touch
    /// crosses 0.08 Nm after a small fraction of a millimetre of finger deflection. A finger's
    /// own weight turning with the hand moves its readings by its mass times g times its lever, a
    /// few hundredths of a newton-metre for a finger of some tens of grams: the baseline is taken
    /// afresh at each watched goal, and `Approach` watches only the straight last leg, where the
    /// hand does not turn.
    pub fn approach() -> Self {
        Self {
            threshold: 0.08,
            filter: Duration::from_millis(20),
        }
    }

    /// [`MotionError::InvalidParameter`] unless the threshold and the filter are positive.
    pub fn validate(&self) -> Result<(), MotionError> {
        positive("touch threshold", self.threshold)?;
        positive("touch filter", self.filter.as_secs_f64())
    }
}

/// Where a watched approach felt a finger touch something.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FingerTouch {
    /// Time of the hand reading that crossed the threshold.
    pub stamp: Duration,
    /// Which finger.
    pub finger: Finger,
    /// Which of its joints' torque crossed: 1 base (proximal), 2 middle.
    pub joint: usize,
    /// The filtered torque's change from its baseline at the crossing (Nm).
    pub torque: f64,
    /// The arm's measured joints at the crossing, to place the finger in the world.
    pub arm_q: JointVector,
}

/// The watch's state for one goal.
#[derive(Debug, Clone)]
pub(crate) struct TouchWatch {
    goal: u64,
    guard: TouchGuard,
    baseline: Option<[[f64; 3]; 4]>,
    filtered: [[f64; 3]; 4],
    last_stamp: Duration,
    touch: Option<FingerTouch>,
}

/// The joints watched on each finger: base and middle flexion (the abduction joint carries no
/// load from a touch along the approach).
const WATCHED_JOINTS: [usize; 2] = [1, 2];

impl TouchWatch {
    /// A watch for goal `goal`; its baseline is the first reading it gets.
    pub(crate) fn new(goal: u64, guard: TouchGuard) -> Self {
        Self {
            goal,
            guard,
            baseline: None,
            filtered: [[0.0; 3]; 4],
            last_stamp: Duration::ZERO,
            touch: None,
        }
    }

    /// The goal it watches.
    pub(crate) fn goal(&self) -> u64 {
        self.goal
    }

    /// The latched touch, if any.
    pub(crate) fn touch(&self) -> Option<FingerTouch> {
        self.touch
    }

    /// The filtered torques (the baseline's until the second reading).
    pub(crate) fn filtered(&self) -> [[f64; 3]; 4] {
        self.filtered
    }

    /// The torques when the goal began, once read.
    pub(crate) fn baseline(&self) -> Option<[[f64; 3]; 4]> {
        self.baseline
    }

    /// The change from the baseline that counts as a touch (Nm).
    pub(crate) fn threshold(&self) -> f64 {
        self.guard.threshold
    }

    /// Feed one hand reading (the arm at `arm_q`); returns the touch once it is latched. A reading
    /// with a non-finite torque, or one not newer than the last, changes nothing.
    pub(crate) fn feed(&mut self, hand: &HandState, arm_q: &JointVector) -> Option<FingerTouch> {
        if self.touch.is_some() {
            return self.touch;
        }
        if hand.torques.iter().flatten().any(|t| !t.is_finite()) {
            return None;
        }
        let Some(baseline) = self.baseline else {
            self.baseline = Some(hand.torques);
            self.filtered = hand.torques;
            self.last_stamp = hand.stamp;
            return None;
        };
        let dt = hand
            .stamp
            .checked_sub(self.last_stamp)
            .filter(|d| !d.is_zero())?;
        self.last_stamp = hand.stamp;
        let a = (dt.as_secs_f64() / self.guard.filter.as_secs_f64()).min(1.0);
        let mut worst: Option<(f64, Finger, usize)> = None;
        for f in Finger::ALL {
            let i = f.index();
            for j in WATCHED_JOINTS {
                self.filtered[i][j] += (hand.torques[i][j] - self.filtered[i][j]) * a;
                let change = (self.filtered[i][j] - baseline[i][j]).abs();
                if change > self.guard.threshold && worst.is_none_or(|(w, _, _)| change > w) {
                    worst = Some((change, f, j));
                }
            }
        }
        self.touch = worst.map(|(torque, finger, joint)| FingerTouch {
            stamp: hand.stamp,
            finger,
            joint,
            torque,
            arm_q: *arm_q,
        });
        self.touch
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rosie_drivers::HandJoints;

    fn reading(ms: u64, torques: [[f64; 3]; 4]) -> HandState {
        HandState {
            stamp: Duration::from_millis(ms),
            joints: HandJoints::pinch_open(),
            torques,
            blocked: [false; 4],
            settled: true,
        }
    }

    #[test]
    fn an_offset_present_from_the_start_does_not_trip_a_step_does() {
        let q = JointVector::zeros();
        let mut w = TouchWatch::new(3, TouchGuard::approach());
        let mut t = [[0.3, -0.2, 0.15]; 4];
        for ms in (0..200).step_by(2) {
            assert_eq!(w.feed(&reading(ms, t), &q), None, "offset alone at {ms} ms");
        }
        t[2][1] += 0.5;
        let mut tripped = None;
        for ms in (200..300).step_by(2) {
            if let Some(touch) = w.feed(&reading(ms, t), &q) {
                tripped = Some((ms, touch));
                break;
            }
        }
        let (ms, touch) = tripped.expect("a 0.5 Nm step trips");
        assert_eq!((touch.finger, touch.joint), (Finger::Middle, 1));
        // 0.08 of 0.5 Nm through a 20 ms filter: about 3.5 ms, the second reading.
        assert!(ms <= 206, "tripped at {ms} ms");
        // Latched: the touch stays whatever the torque does next.
        t[2][1] -= 0.5;
        assert_eq!(w.feed(&reading(400, t), &q), Some(touch));
    }

    #[test]
    fn noise_and_nan_readings_do_not_trip() {
        let q = JointVector::zeros();
        let mut w = TouchWatch::new(1, TouchGuard::approach());
        let mut state = 12345u64;
        for ms in (0..20_000).step_by(2) {
            // Uniform noise of +-0.03 Nm: 2.5 times the sensors' standard deviation, every reading.
            let mut t = [[0.0; 3]; 4];
            for v in t.iter_mut().flatten() {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                *v = ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.06;
            }
            if ms == 10_000 {
                t[0][1] = f64::NAN;
            }
            assert_eq!(w.feed(&reading(ms, t), &q), None, "at {ms} ms");
        }
    }
}
