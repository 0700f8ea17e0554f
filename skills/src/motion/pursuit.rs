//! A goal pursued to the end: previewed before the arm moves, followed, and previewed again from
//! wherever the arm is when it stalls.
//!
//! Why: the preview ([`MotionPreview`]) runs the controller on an arm that lags its commands as
//! a first-order lag; the real compliant arm lags a little differently, and now and then that
//! difference takes it into a local minimum the preview went past (a null-space limit cycle near
//! the wrist's limit, one goal in 150 of the goal benchmark). The progress monitor reports it as
//! `Stalled`; then the arm's state is what it is, and the question "how does the controller get
//! to the goal from here?" has a fresh answer: the same preview, from the measured joints, which
//! finds a joint-space way in where the field stalls. A goal that no way reaches from the start
//! is reported before the arm moves.
//!
//! The skill owns a [`Pursuit`] and polls it at its tick rate with the arm's measured joints;
//! nothing here blocks or runs on the arm's thread. Each re-preview costs what a preview does
//! (a few milliseconds, tens at worst), so a robot skill runs `poll` on its compute executor.

use std::time::Duration;

use rosie_drivers::ik::TaskWeights;
use rosie_drivers::{HandJoints, JointVector};

use super::control_loop::MotionHandle;
use super::error::MotionError;
use super::field::VectorField;
use super::preview::{MotionPreview, Preview, Shortfall};
use super::progress::{MotionProgress, MotionStatus};
use super::touch_guard::TouchGuard;

/// Where a pursuit stands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PursuitState {
    /// Following the previewed target.
    Moving,
    /// Arrived (the progress report that said so).
    Arrived(MotionProgress),
    /// Cannot get there: from the start, or from where it stalled with no retries left (the
    /// arm has been told to hold).
    Unreachable(Shortfall),
    /// Held back by a contact: the skill decides (back off, replan).
    Blocked(MotionProgress),
    /// The arm faulted: the skill recovers it (`MotionHandle::recover`) or gives up.
    Faulted(MotionProgress),
    /// The finger watch felt a touch ([`MotionProgress::touch`]); the arm holds.
    Touched(MotionProgress),
}

/// One goal pursued: see the module docs.
#[derive(Debug, Clone)]
pub struct Pursuit {
    field: VectorField,
    task: TaskWeights,
    hand: HandJoints,
    guard: Option<TouchGuard>,
    id: u64,
    retries: usize,
    /// How long the preview took to arrive, and when the arm started on it (the first report
    /// about the target): past [`patience`] of that it is previewed afresh, as after a stall.
    previewed: Duration,
    started: Option<Duration>,
    /// Re-previews made after a stall.
    pub replans: usize,
}

impl Pursuit {
    /// Preview `field` from the measured joints `q` and, when the controller gets there, hand it
    /// the target. `Err` for an invalid field; `Ok(Err(shortfall))` when it does not get there
    /// (the arm has not moved). `retries`: re-previews allowed after stalls.
    pub fn start(
        preview: &MotionPreview,
        handle: &mut MotionHandle,
        q: &JointVector,
        hand: &HandJoints,
        field: VectorField,
        task: TaskWeights,
        retries: usize,
    ) -> Result<Result<Self, Shortfall>, MotionError> {
        Self::start_guarded(preview, handle, q, hand, field, task, retries, None)
    }

    /// [`start`](Self::start) with the fingers watched (`guard`) on every target it hands the
    /// controller, the re-previews' too.
    #[allow(clippy::too_many_arguments)]
    pub fn start_guarded(
        preview: &MotionPreview,
        handle: &mut MotionHandle,
        q: &JointVector,
        hand: &HandJoints,
        field: VectorField,
        task: TaskWeights,
        retries: usize,
        guard: Option<TouchGuard>,
    ) -> Result<Result<Self, Shortfall>, MotionError> {
        let mut pursuit = Self {
            field,
            task,
            hand: *hand,
            guard,
            id: 0,
            retries,
            previewed: Duration::ZERO,
            started: None,
            replans: 0,
        };
        Ok(match pursuit.plan(preview, handle, q)? {
            None => Ok(pursuit),
            Some(why) => Err(why),
        })
    }

    /// Preview from `q` and follow; the shortfall when it does not get there.
    fn plan(
        &mut self,
        preview: &MotionPreview,
        handle: &mut MotionHandle,
        q: &JointVector,
    ) -> Result<Option<Shortfall>, MotionError> {
        match preview.preview(q, &self.hand, &self.field, &self.task)? {
            Preview::Arrives { target, time, .. } => {
                let mut target = *target;
                target.guard = self.guard;
                self.id = handle.follow(target)?;
                self.previewed = time;
                self.started = None;
                Ok(None)
            }
            Preview::Unreachable { why, .. } => Ok(Some(why)),
        }
    }

    /// The id of the target the controller follows now.
    pub fn target_id(&self) -> u64 {
        self.id
    }

    /// Where it stands, given the arm's measured joints `q`: on a stall, a fresh preview from
    /// there (while retries last).
    pub fn poll(
        &mut self,
        preview: &MotionPreview,
        handle: &mut MotionHandle,
        q: &JointVector,
    ) -> Result<PursuitState, MotionError> {
        let p = handle.progress();
        if p.target != self.id {
            return Ok(PursuitState::Moving);
        }
        let started = *self.started.get_or_insert(p.stamp);
        // Moving for much longer than the preview took: a slow limit cycle the stall test
        // does not catch (it sees progress back and forth). Treated as a stall.
        let overdue = p.stamp.saturating_sub(started) > patience(self.previewed);
        let status = if overdue && p.status == MotionStatus::Moving {
            MotionStatus::Stalled
        } else {
            p.status
        };
        Ok(match status {
            MotionStatus::Arrived => PursuitState::Arrived(p),
            MotionStatus::BlockedByContact => PursuitState::Blocked(p),
            MotionStatus::Faulted => PursuitState::Faulted(p),
            MotionStatus::Touched => PursuitState::Touched(p),
            MotionStatus::Stalled if self.retries > 0 => {
                self.retries -= 1;
                self.replans += 1;
                match self.plan(preview, handle, q)? {
                    None => PursuitState::Moving,
                    Some(why) => {
                        handle.hold();
                        PursuitState::Unreachable(why)
                    }
                }
            }
            // Given up: the arm is told to hold, not left driving at a goal nobody waits for.
            MotionStatus::Stalled => {
                handle.hold();
                PursuitState::Unreachable(Shortfall::Stalled)
            }
            MotionStatus::Moving | MotionStatus::Idle => PursuitState::Moving,
        })
    }
}

/// How long a pursuit waits on a target whose preview arrived in `previewed` before it
/// previews again: half as long again and 2 s more (the real arm lags its commands a little
/// differently from the preview's; 2 s is above the stall test's 1.5 s, so a stall is caught
/// by that test first).
pub fn patience(previewed: Duration) -> Duration {
    previewed.mul_f64(1.5) + Duration::from_secs(2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::{Attractor, MotionConfig, PlaneRepeller, motion_loop};
    use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
    use rosie_drivers::arm_loop::Pacing;
    use rosie_drivers::frames::RobotModel;
    use rosie_drivers::{ARM_CYCLE, Arm, ArmState, DriverError, JointCommand, Lwr4};

    /// An arm that takes each command exactly, on a clock of its own.
    struct Loopback {
        model: Lwr4,
        state: ArmState,
    }

    impl Arm for Loopback {
        fn pacing(&self) -> Pacing {
            Pacing::Device { nominal: ARM_CYCLE }
        }
        fn model(&self) -> &Lwr4 {
            &self.model
        }
        fn read(&mut self) -> Result<ArmState, DriverError> {
            self.state.stamp += ARM_CYCLE;
            Ok(self.state.clone())
        }
        fn write(&mut self, command: &JointCommand) -> Result<(), DriverError> {
            self.state.q = command.q;
            self.state.q_commanded = command.q;
            Ok(())
        }
        fn recover(&mut self) -> Result<(), DriverError> {
            Ok(())
        }
        fn stop(&mut self) -> Result<(), DriverError> {
            Ok(())
        }
    }

    fn field(z: f64) -> VectorField {
        let down = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI);
        VectorField {
            attractor: Some(Attractor::new(Isometry3::from_parts(
                Translation3::new(0.6, -0.1, z),
                down,
            ))),
            planes: vec![PlaneRepeller::table(0.75)],
            spheres: vec![],
        }
    }

    #[test]
    fn a_pursuit_arrives_and_an_unreachable_goal_never_moves_the_arm() {
        let robot = RobotModel::default();
        let config = MotionConfig::for_robot(&robot);
        let q0 = config.ready.q;
        let preview = MotionPreview::new(robot.arm.clone(), config.clone()).unwrap();
        let (mut handle, mut driver) = motion_loop(robot.arm.clone(), config).unwrap();
        let mut arm = Loopback {
            model: robot.arm.clone(),
            state: ArmState {
                stamp: Duration::ZERO,
                q: q0,
                q_commanded: q0,
                torque_measured: JointVector::zeros(),
                torque_external: JointVector::zeros(),
                commanding: true,
            },
        };
        let hand = HandJoints::pinch_open();
        // The fingers in the table: refused, and nothing sent.
        let refused = Pursuit::start(
            &preview,
            &mut handle,
            &q0,
            &hand,
            field(0.80),
            TaskWeights::default(),
            1,
        )
        .unwrap();
        assert!(refused.is_err(), "{refused:?}");
        for _ in 0..200 {
            driver.run_once(&mut arm).unwrap();
        }
        assert!((arm.state.q - q0).amax() < 1e-9, "the arm moved");
        // A reachable goal: followed to arrival.
        let mut pursuit = Pursuit::start(
            &preview,
            &mut handle,
            &q0,
            &hand,
            field(0.95),
            TaskWeights::default(),
            1,
        )
        .unwrap()
        .unwrap();
        let mut state = PursuitState::Moving;
        for _ in 0..5000 {
            driver.run_once(&mut arm).unwrap();
            state = pursuit.poll(&preview, &mut handle, &arm.state.q).unwrap();
            if state != PursuitState::Moving {
                break;
            }
        }
        assert!(matches!(state, PursuitState::Arrived(_)), "{state:?}");
        assert_eq!(pursuit.replans, 0);
    }
}
