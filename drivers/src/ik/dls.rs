//! Weighted damped-least-squares inverse kinematics for the 7-DOF arm: one problem per control
//! cycle, stated and solved as [`WeightedDls`] describes.

use crate::JointVector;
use crate::lwr4::Jacobian;
use nalgebra::{SMatrix, Vector6};
use serde::{Deserialize, Serialize};

use super::error::{IkError, positive};
use super::weights::TaskWeights;

type Matrix7 = SMatrix<f64, 7, 7>;

/// One extra one-dimensional task: `row · qd` should be `velocity`, with this `weight`.
///
/// The motion controller makes one per body part near an obstacle: `row` is `nᵀ J_p` (the linear
/// Jacobian of the part's point nearest the obstacle, projected on the obstacle's outward
/// normal, in the arm-base frame), `velocity` the speed away from the obstacle it should have
/// (m/s; negative: the fastest it may come nearer).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointRow {
    /// `a_k`: the joint-space row whose product with `qd` (rad/s) is the velocity this task
    /// constrains, e.g. m/s per rad/s for a point's velocity along a direction.
    pub row: JointVector,
    /// `v_k`: the wanted value of `row · qd`, in the row's units (m/s for a point's velocity).
    pub velocity: f64,
    /// `w_k >= 0`: the task's weight against the hand task's [`TaskWeights`] (0 switches it off).
    pub weight: f64,
}

/// Damping and regularisation of the solver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DlsConfig {
    /// Smallest singular value of the weighted Jacobian below which damping starts.
    pub singular_threshold: f64,
    /// Damping factor λ reached at an exact singularity.
    pub max_damping: f64,
    /// Constant regularisation μ (keeps the 7x7 system positive definite; tiny).
    pub regularisation: f64,
}

impl Default for DlsConfig {
    fn default() -> Self {
        Self {
            singular_threshold: 0.08,
            max_damping: 0.06,
            regularisation: 1e-5,
        }
    }
}

/// The answer of one solve, with what it says about the arm's conditioning.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DlsSolution {
    /// Joint velocity (rad/s).
    pub qd: JointVector,
    /// Smallest singular value of the weighted Jacobian.
    pub sigma_min: f64,
    /// The damping factor λ used.
    pub damping: f64,
}

/// The solver. Holds only its configuration; every call is independent.
///
/// Each [`WeightedDls::solve`] finds the joint velocity `qd` that best gives the hand the twist
/// asked for, while the extra [`JointRow`] tasks are met, joints with large weights (near their
/// limits) move little, and the arm drifts toward its preferred posture where that costs the task
/// nothing; as one weighted least-squares problem,
///
/// ```text
/// minimise  |J qd - x|²_Wt  +  Σ_k w_k (a_k · qd - v_k)²  +  |qd - qd_posture|²_D
///           D = (λ² + μ) Wq
/// ```
///
/// with `J` the 6x7 Jacobian, `Wt` the [`TaskWeights`], `Wq` the joint weights, λ the damping and
/// μ the constant regularisation of [`DlsConfig`]. Its normal equations are a 7x7 symmetric
/// positive-definite system solved by a fixed-size Cholesky factorisation: no allocation, no
/// iteration, bounded time. In the task's null space the `D` term alone decides, so the posture
/// acts only there; across the task λ² is the damping, which rises from zero as the smallest
/// singular value of the weighted Jacobian falls below [`DlsConfig::singular_threshold`]
/// (Maciejewski and Klein): exact far from singularities, bounded joint speeds near them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WeightedDls {
    /// Damping and regularisation.
    pub config: DlsConfig,
}

impl DlsConfig {
    /// An [`IkError::InvalidParameter`] unless every setting is finite and positive.
    pub fn validate(&self) -> Result<(), IkError> {
        positive("singular threshold", self.singular_threshold)?;
        positive("max damping", self.max_damping)?;
        positive("regularisation", self.regularisation)
    }
}

impl WeightedDls {
    /// A solver with `config`, checked by [`DlsConfig::validate`].
    pub fn new(config: DlsConfig) -> Result<Self, IkError> {
        config.validate()?;
        Ok(Self { config })
    }

    /// The damping factor for a smallest singular value `sigma`.
    pub fn damping_for(&self, sigma: f64) -> f64 {
        let e = self.config.singular_threshold;
        if sigma >= e {
            0.0
        } else {
            let r = sigma / e;
            self.config.max_damping * (1.0 - r * r).max(0.0).sqrt()
        }
    }

    /// Solve for the joint velocity (rad/s). `jacobian` and `twist` (m/s then rad/s) in one
    /// frame, linear rows first; `joint_weights` all `>= 1`; `rows` the extra tasks; `posture` the
    /// joint velocity wished for in the null space (rad/s). An [`IkError::Singular`] when the
    /// normal equations cannot be solved (non-finite inputs).
    pub fn solve(
        &self,
        jacobian: &Jacobian,
        twist: &Vector6<f64>,
        task: &TaskWeights,
        joint_weights: &JointVector,
        rows: &[JointRow],
        posture: &JointVector,
    ) -> Result<DlsSolution, IkError> {
        let sigma_min = self.sigma_min(jacobian, task, joint_weights);
        self.solve_at(
            jacobian,
            twist,
            task,
            joint_weights,
            rows,
            posture,
            sigma_min,
        )
    }

    /// The smallest singular value of the weighted Jacobian `Wt^½ J Wq^-½` (from the 6x6
    /// eigenvalues of its product with its transpose), which sets the damping. It depends on
    /// the Jacobian and the weights only, so a caller solving twice at one configuration (with
    /// and without extra rows) works it out once and calls [`solve_at`](Self::solve_at).
    pub fn sigma_min(
        &self,
        jacobian: &Jacobian,
        task: &TaskWeights,
        joint_weights: &JointVector,
    ) -> f64 {
        let wt = task_weights(task);
        let scaled = Jacobian::from_fn(|r, c| {
            jacobian[(r, c)] * wt[r].sqrt() / joint_weights[c].max(1e-9).sqrt()
        });
        let jjt = scaled * scaled.transpose();
        jjt.symmetric_eigenvalues().min().max(0.0).sqrt()
    }

    /// [`solve`](Self::solve) with the smallest singular value already worked out
    /// ([`sigma_min`](Self::sigma_min) of the same Jacobian and weights).
    #[allow(clippy::too_many_arguments)]
    pub fn solve_at(
        &self,
        jacobian: &Jacobian,
        twist: &Vector6<f64>,
        task: &TaskWeights,
        joint_weights: &JointVector,
        rows: &[JointRow],
        posture: &JointVector,
        sigma_min: f64,
    ) -> Result<DlsSolution, IkError> {
        let wt = task_weights(task);
        let lambda = self.damping_for(sigma_min);

        // Normal equations.
        let wj = Jacobian::from_fn(|r, c| jacobian[(r, c)] * wt[r]);
        let mut h: Matrix7 = jacobian.transpose() * wj;
        let mut g: JointVector = wj.transpose() * twist;
        for k in rows {
            h += k.row * k.row.transpose() * k.weight;
            g += k.row * (k.velocity * k.weight);
        }
        // Damping λ² pulls toward rest; only the constant regularisation μ carries the posture
        // wish. (Pulling the damping toward the posture too would make the posture fight the
        // task whenever λ > 0: near a singularity the hand then settled centimetres short of
        // its goal, its attractor balanced by the posture pull.)
        let mu = self.config.regularisation;
        let d = lambda * lambda + mu;
        for i in 0..7 {
            h[(i, i)] += joint_weights[i] * d;
            g[i] += joint_weights[i] * mu * posture[i];
        }
        let chol = h
            .cholesky()
            .ok_or(IkError::Singular("normal equations not positive definite"))?;
        let qd = chol.solve(&g);
        if qd.iter().any(|v| !v.is_finite()) {
            return Err(IkError::Singular("non-finite joint velocity"));
        }
        Ok(DlsSolution {
            qd,
            sigma_min,
            damping: lambda,
        })
    }
}

/// The task weights as one per row of the Jacobian: position three times, then orientation.
fn task_weights(task: &TaskWeights) -> Vector6<f64> {
    Vector6::new(
        task.position,
        task.position,
        task.position,
        task.orientation,
        task.orientation,
        task.orientation,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Lwr4;

    fn q(v: [f64; 7]) -> JointVector {
        JointVector::from_column_slice(&v)
    }

    /// Default task and joint weights, no extra rows, no posture pull.
    fn plain(j: &Jacobian, x: &Vector6<f64>) -> DlsSolution {
        weighted(j, x, &JointVector::repeat(1.0), &JointVector::zeros())
    }

    /// Default task weights and no extra rows, with joint weights `w` and posture pull `pull`.
    fn weighted(
        j: &Jacobian,
        x: &Vector6<f64>,
        w: &JointVector,
        pull: &JointVector,
    ) -> DlsSolution {
        solver()
            .solve(j, x, &TaskWeights::default(), w, &[], pull)
            .unwrap()
    }

    fn solver() -> WeightedDls {
        WeightedDls::new(DlsConfig::default()).unwrap()
    }

    #[test]
    fn away_from_singularities_the_twist_is_met_exactly() {
        let arm = Lwr4::default();
        let q0 = q([0.3, 0.6, -0.2, -1.3, 0.4, 0.8, 0.1]);
        let j = arm.jacobian(&q0);
        let x = Vector6::new(0.1, -0.05, 0.08, 0.2, -0.1, 0.3);
        let s = plain(&j, &x);
        assert_eq!(s.damping, 0.0);
        assert!((j * s.qd - x).norm() < 1e-3, "{}", (j * s.qd - x).norm());
    }

    #[test]
    fn posture_acts_in_the_null_space_only() {
        let arm = Lwr4::default();
        let q0 = q([0.3, 0.6, -0.2, -1.3, 0.4, 0.8, 0.1]);
        let j = arm.jacobian(&q0);
        let pull = JointVector::repeat(0.3);
        let s = weighted(&j, &Vector6::zeros(), &JointVector::repeat(1.0), &pull);
        assert!(s.qd.norm() > 0.01, "the null space moves");
        assert!((j * s.qd).norm() < 1e-3, "the hand does not");
    }

    #[test]
    fn heavy_joint_moves_less() {
        let arm = Lwr4::default();
        let q0 = q([0.3, 0.6, -0.2, -1.3, 0.4, 0.8, 0.1]);
        let j = arm.jacobian(&q0);
        let x = Vector6::new(0.1, 0.0, 0.0, 0.0, 0.0, 0.0);
        let mut w = JointVector::repeat(1.0);
        let free = weighted(&j, &x, &w, &JointVector::zeros());
        w[2] = 50.0;
        let held = weighted(&j, &x, &w, &JointVector::zeros());
        assert!(held.qd[2].abs() < free.qd[2].abs() * 0.5);
        assert!((j * held.qd - x).norm() < 1e-3);
    }

    #[test]
    fn stretched_arm_is_damped_and_bounded() {
        let arm = Lwr4::default();
        let q0 = q([0.0, 0.3, 0.0, 1e-4, 0.0, 0.0, 0.0]);
        let j = arm.jacobian(&q0);
        // Straight along the arm: the direction a stretched arm cannot move.
        let axis = arm.forward(&q0).translation.vector - nalgebra::Vector3::new(0.0, 0.0, 0.31);
        let dir = axis.normalize() * 0.2;
        let x = Vector6::new(dir.x, dir.y, dir.z, 0.0, 0.0, 0.0);
        let s = plain(&j, &x);
        assert!(s.damping > 0.03);
        assert!(s.qd.amax() < 5.0, "{}", s.qd);
    }

    #[test]
    fn damped_near_a_singularity_the_posture_does_not_move_the_hand() {
        let arm = Lwr4::default();
        let q0 = q([0.0, 0.3, 0.0, 0.02, 0.0, 0.0, 0.0]);
        let j = arm.jacobian(&q0);
        let s = weighted(
            &j,
            &Vector6::zeros(),
            &JointVector::repeat(1.0),
            &JointVector::repeat(0.2),
        );
        assert!(s.damping > 0.0);
        assert!((j * s.qd).norm() < 1e-3, "hand moved {}", (j * s.qd).norm());
    }

    #[test]
    fn an_extra_row_is_followed() {
        let arm = Lwr4::default();
        let q0 = q([0.3, 0.6, -0.2, -1.3, 0.4, 0.8, 0.1]);
        let j = arm.jacobian(&q0);
        let mut row = JointVector::zeros();
        row[0] = 1.0;
        let rows = [JointRow {
            row,
            velocity: 0.2,
            weight: 100.0,
        }];
        let s = solver()
            .solve(
                &j,
                &Vector6::zeros(),
                &TaskWeights::position_only(),
                &JointVector::repeat(1.0),
                &rows,
                &JointVector::zeros(),
            )
            .unwrap();
        assert!(s.qd[0] > 0.1, "{}", s.qd[0]);
    }
}
