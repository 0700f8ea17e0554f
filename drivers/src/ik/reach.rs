//! The grasp planner's reachability check: can the hand get to this pose, and with which joints?
//! How it searches is on [`ReachQuery`].

use crate::lwr4::{JOINTS, Jacobian, pose_error};
use crate::{JointVector, Lwr4};
use nalgebra::{Isometry3, Vector6};
use serde::{Deserialize, Serialize};

use super::dls::{DlsConfig, WeightedDls};
use super::error::{IkError, finite};
use super::hand_mount::HandMount;
use super::motion_limits::{JointMotionLimits, LimitFractions};
use super::weights::{JointLimitWeighting, PreferredPosture, TaskWeights};

/// Tolerances and effort of a query.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReachConfig {
    /// Reachable within this position error of the flange (m; the query solves for the flange
    /// pose that puts the hand at the goal) ...
    pub position_tolerance: f64,
    /// ... and this orientation error of the flange, which is the hand's (rad).
    pub orientation_tolerance: f64,
    /// Iterations per seed.
    pub iterations: usize,
    /// Largest joint step per iteration (rad).
    pub max_step: f64,
}

impl Default for ReachConfig {
    fn default() -> Self {
        Self {
            position_tolerance: 1e-3,
            orientation_tolerance: 0.5f64.to_radians(),
            iterations: 150,
            max_step: 0.2,
        }
    }
}

/// The answer of [`ReachQuery::reach`]. The errors are those of the flange pose the joints give
/// against the flange pose that puts the hand on the target (so the orientation error is the
/// hand's).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Reach {
    /// The pose is reachable with joints `q`.
    Reachable {
        /// Joints (rad) that put the hand on the target, inside the position limits less the
        /// driver's margin.
        q: JointVector,
        /// Remaining position error (m), within [`ReachConfig::position_tolerance`].
        position_error: f64,
        /// Remaining orientation error (rad, rotation angle), within
        /// [`ReachConfig::orientation_tolerance`].
        orientation_error: f64,
        /// Smallest distance of a joint to its limit (less margin), rad.
        limit_clearance: f64,
    },
    /// No seed got there; the closest configuration found.
    Unreachable {
        /// The joints (rad) of the seed's solution that came closest (position error plus a
        /// tenth of the orientation error, in m and rad).
        closest: JointVector,
        /// Its position error (m); infinite if no solve ran.
        position_error: f64,
        /// Its orientation error (rad); infinite if no solve ran.
        orientation_error: f64,
    },
}

impl Reach {
    /// True for [`Reach::Reachable`].
    pub fn is_reachable(&self) -> bool {
        matches!(self, Reach::Reachable { .. })
    }

    /// The joints, when reachable.
    pub fn joints(&self) -> Option<JointVector> {
        match self {
            Reach::Reachable { q, .. } => Some(*q),
            Reach::Unreachable { .. } => None,
        }
    }
}

/// Answers reachability queries for one arm: can the hand get to this pose, and with which joints?
///
/// A position IK query, not a motion: the same weighted damped least squares as the controller
/// ([`WeightedDls`] with [`JointLimitWeighting`] and the [`PreferredPosture`] pull), iterated to
/// convergence from a few seeds — the caller's (e.g. the arm's current joints), the preferred
/// posture and variants of it with the redundant upper-arm roll (joint 3) turned — because a local
/// IK from one seed can stall against a limit where another seed succeeds. Every answer stays
/// inside the position limits less the driver's margin. "Unreachable" is an answer
/// ([`Reach::Unreachable`], with how close it came), not an error; only a malformed pose is an
/// error.
#[derive(Debug, Clone)]
pub struct ReachQuery {
    model: Lwr4,
    mount: HandMount,
    limits: JointMotionLimits,
    dls: WeightedDls,
    weighting: JointLimitWeighting,
    posture: PreferredPosture,
    /// Tolerances and iteration budget; [`ReachConfig::default`] unless changed.
    pub config: ReachConfig,
}

impl ReachQuery {
    /// A query for the arm `model` mounted as `mount`, with the default weighting, posture and
    /// [`ReachConfig`]; an [`IkError`] if `mount` is not finite.
    pub fn new(model: Lwr4, mount: HandMount) -> Result<Self, IkError> {
        mount.validate()?;
        let limits = JointMotionLimits::new(&model.limits, &LimitFractions::default())?;
        Ok(Self {
            model,
            mount,
            limits,
            dls: WeightedDls::new(DlsConfig {
                max_damping: 0.05,
                ..DlsConfig::default()
            })?,
            weighting: JointLimitWeighting::default(),
            posture: PreferredPosture::default(),
            config: ReachConfig::default(),
        })
    }

    /// Is the hand pose `target` (the palm frame in the world, `palm_in_world`) reachable? `seed`
    /// (e.g. the arm's current joints, rad) is tried first. An [`IkError::NotFinite`] for a NaN or
    /// infinite target or seed.
    pub fn reach(
        &self,
        target: &Isometry3<f64>,
        seed: Option<&JointVector>,
    ) -> Result<Reach, IkError> {
        finite("hand pose", target.translation.vector.iter())?;
        finite("hand orientation", target.rotation.coords.iter())?;
        if let Some(s) = seed {
            finite("seed", s.iter())?;
        }
        // The flange pose that puts the hand there, in the arm-base frame.
        let flange =
            self.mount.arm_base_in_world.inverse() * target * self.mount.palm_in_flange.inverse();
        let mut seeds = [self.posture.q; 5];
        let mut n = 0;
        if let Some(s) = seed {
            seeds[n] = *s;
            n += 1;
        }
        for roll in [0.0, 0.8, -0.8, 1.6] {
            if n < seeds.len() {
                let mut q = self.posture.q;
                q[2] = roll;
                seeds[n] = q;
                n += 1;
            }
        }
        let mut best: Option<(JointVector, f64, f64)> = None;
        for s in &seeds[..n] {
            let (q, ep, eo) = self.solve_from(&flange, s);
            if ep <= self.config.position_tolerance && eo <= self.config.orientation_tolerance {
                let clearance = (0..7)
                    .map(|i| {
                        (self.limits.position_high[i] - q[i])
                            .min(q[i] - self.limits.position_low[i])
                    })
                    .fold(f64::INFINITY, f64::min);
                return Ok(Reach::Reachable {
                    q,
                    position_error: ep,
                    orientation_error: eo,
                    limit_clearance: clearance,
                });
            }
            if best.is_none_or(|b| ep + 0.1 * eo < b.1 + 0.1 * b.2) {
                best = Some((q, ep, eo));
            }
        }
        let (closest, position_error, orientation_error) =
            best.unwrap_or((self.posture.q, f64::INFINITY, f64::INFINITY));
        Ok(Reach::Unreachable {
            closest,
            position_error,
            orientation_error,
        })
    }

    fn solve_from(&self, flange: &Isometry3<f64>, seed: &JointVector) -> (JointVector, f64, f64) {
        let mut q = self.limits.clamp(seed);
        let (mut ep, mut eo) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..self.config.iterations {
            // One chain for the pose and the Jacobian (of the flange origin).
            let chain = self.model.chain(&q);
            let e: Vector6<f64> = pose_error(&chain.flange, flange);
            ep = e.fixed_rows::<3>(0).norm();
            eo = e.fixed_rows::<3>(3).norm();
            if ep <= self.config.position_tolerance * 0.5
                && eo <= self.config.orientation_tolerance * 0.5
            {
                break;
            }
            let j: Jacobian =
                Lwr4::jacobian_of_point(&chain, &chain.flange.translation.vector, JOINTS);
            let w = self.weighting.weights(&q, &self.limits);
            let pull = self.posture.pull(&q, &self.weighting, &self.limits);
            let Ok(s) = self.dls.solve(
                &j,
                &e,
                &TaskWeights {
                    position: 1.0,
                    orientation: 0.5,
                },
                &w,
                &[],
                &pull,
            ) else {
                break;
            };
            let step = s.qd.amax().max(1e-12);
            q = self
                .limits
                .clamp(&(q + s.qd * (self.config.max_step / step).min(1.0)));
        }
        (q, ep, eo)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::RobotModel;

    fn query() -> (ReachQuery, RobotModel) {
        let robot = RobotModel::default();
        (
            ReachQuery::new(robot.arm.clone(), HandMount::from_robot(&robot)).unwrap(),
            robot,
        )
    }

    #[test]
    fn a_pose_the_arm_can_take_is_reachable_and_the_answer_checks_out() {
        let (rq, robot) = query();
        let q0 = JointVector::from_column_slice(&[0.3, -0.6, 0.4, 1.2, -0.3, -0.9, 0.5]);
        let mount = HandMount::from_robot(&robot);
        let target = mount.hand(&robot.arm.chain(&q0));
        let r = rq.reach(&target, None).unwrap();
        let q = r.joints().expect("reachable");
        let got = mount.hand(&robot.arm.chain(&q));
        assert!((got.translation.vector - target.translation.vector).norm() < 1e-3);
        assert!((got.rotation.inverse() * target.rotation).angle() < 0.01);
        assert!(rq.limits.contains(&q));
    }

    #[test]
    fn a_far_pose_is_unreachable_not_an_error() {
        let (rq, _) = query();
        let r = rq
            .reach(&Isometry3::translation(3.0, 0.0, 1.0), None)
            .unwrap();
        assert!(!r.is_reachable());
        assert!(matches!(r, Reach::Unreachable { position_error, .. } if position_error > 1.0));
    }

    #[test]
    fn a_nan_pose_is_an_error() {
        let (rq, _) = query();
        assert!(
            rq.reach(&Isometry3::translation(f64::NAN, 0.0, 1.0), None)
                .is_err()
        );
    }
}
