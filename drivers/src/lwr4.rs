//! The KUKA LWR-4 kinematic model and the controller's limits (docs/hardware.md).

use nalgebra::{Isometry3, SMatrix, Translation3, UnitQuaternion, Vector3, Vector6};

/// The 6x7 geometric Jacobian of the arm: column `i` is joint `i`'s contribution, rows the linear
/// velocity (m/s per rad/s) then the angular velocity (rad/s per rad/s), usually in the arm-base
/// frame (see [`Lwr4::jacobian_at`]).
pub type Jacobian = SMatrix<f64, 6, 7>;
use serde::{Deserialize, Serialize};

use crate::arm::JointVector;

const DEG: f64 = std::f64::consts::PI / 180.0;

/// Joint count of the arm.
pub const JOINTS: usize = 7;

/// The controller's limits for each joint, as docs/hardware.md lists them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmLimits {
    /// Symmetric position limit (rad).
    pub position: [f64; JOINTS],
    /// Velocity limit checked by the controller (rad/s).
    pub velocity: [f64; JOINTS],
    /// Acceleration limit checked by the controller (rad/s²).
    pub acceleration: [f64; JOINTS],
    /// Maximum joint torque (Nm).
    pub torque: [f64; JOINTS],
    /// Margin a driver keeps from the position limits (rad).
    pub position_margin: f64,
}

impl ArmLimits {
    /// The LWR-4's limits.
    pub fn lwr4() -> Self {
        let deg = |a: [f64; JOINTS]| a.map(|v| v * DEG);
        Self {
            position: deg([170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 170.0]),
            velocity: deg([120.0, 120.0, 160.0, 160.0, 250.0, 220.0, 220.0]),
            acceleration: deg([1200.0, 1200.0, 1600.0, 1600.0, 2500.0, 4400.0, 4400.0]),
            torque: [176.0, 176.0, 100.0, 100.0, 100.0, 38.0, 38.0],
            position_margin: 0.5 * DEG,
        }
    }

    /// `q` clamped to the position limits less the driver's margin.
    pub fn clamp_position(&self, q: &JointVector) -> JointVector {
        JointVector::from_fn(|i, _| {
            let lim = self.position[i] - self.position_margin;
            q[i].clamp(-lim, lim)
        })
    }

    /// The first joint of `q` outside the position limits (without margin), if any.
    pub fn position_violation(&self, q: &JointVector) -> Option<usize> {
        (0..JOINTS).find(|&i| !q[i].is_finite() || q[i].abs() > self.position[i])
    }
}

impl Default for ArmLimits {
    fn default() -> Self {
        Self::lwr4()
    }
}

/// The LWR-4 kinematic model: modified DH table, base offset and flange length.
///
/// Modified DH (Craig): every segment is `Rz(q) * Rx(alpha) * Tz(d)` (all `a` and `theta` are 0),
/// after a fixed base offset of 0.31 m along z; the flange adds 0.078 m along the last z. At
/// `q = 0` the arm stands straight up. Every method works on fixed-size nalgebra types and never
/// allocates, so it can run inside the 2 ms control cycle. The inverse kinematics built on this
/// model is [`crate::ik`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Lwr4 {
    /// Height of joint 2's axis above the arm base (0.31 m; 0.3105 in the URDF).
    pub base_offset: f64,
    /// `alpha` of each joint segment (rad).
    pub alpha: [f64; JOINTS],
    /// `d` of each joint segment (m).
    pub d: [f64; JOINTS],
    /// Flange offset along the last z (m).
    pub flange: f64,
    /// The controller's joint limits, which commands are checked against.
    pub limits: ArmLimits,
}

impl Default for Lwr4 {
    fn default() -> Self {
        use std::f64::consts::FRAC_PI_2 as H;
        Self {
            base_offset: 0.31,
            alpha: [H, -H, -H, H, H, -H, 0.0],
            d: [0.0, 0.40, 0.0, 0.39, 0.0, 0.0, 0.0],
            flange: 0.078,
            limits: ArmLimits::lwr4(),
        }
    }
}

/// The frames of the chain at one configuration: `joints[i]` is joint `i`'s frame (its z axis is
/// the joint axis, its origin on the axis), all in the arm-base frame, and the flange.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainFrames {
    /// Joint `i`'s frame in the arm base (`joint_i_in_arm_base`), after its own rotation `q[i]`:
    /// z along the joint axis, origin on it.
    pub joints: [Isometry3<f64>; JOINTS],
    /// The flange in the arm base (`flange_in_arm_base`), as [`Lwr4::forward`] gives it.
    pub flange: Isometry3<f64>,
}

impl Lwr4 {
    /// The flange pose in the arm-base frame.
    pub fn forward(&self, q: &JointVector) -> Isometry3<f64> {
        self.chain(q).flange
    }

    /// All joint frames and the flange pose in the arm-base frame.
    pub fn chain(&self, q: &JointVector) -> ChainFrames {
        let mut t = Isometry3::from_parts(
            Translation3::new(0.0, 0.0, self.base_offset),
            UnitQuaternion::identity(),
        );
        let mut joints = [Isometry3::identity(); JOINTS];
        for i in 0..JOINTS {
            t *= UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q[i]);
            joints[i] = t;
            t *= UnitQuaternion::from_axis_angle(&Vector3::x_axis(), self.alpha[i]);
            t *= Translation3::new(0.0, 0.0, self.d[i]);
        }
        t *= Translation3::new(0.0, 0.0, self.flange);
        ChainFrames { joints, flange: t }
    }

    /// The geometric Jacobian of a point rigidly attached to the flange, `tool` given in the
    /// flange frame, in the arm-base frame. Rows: linear x y z, then angular x y z (FRI orders its
    /// rows X Y Z RZ RY RX; convert at the wire).
    pub fn jacobian_at(&self, q: &JointVector, tool: &Vector3<f64>) -> Jacobian {
        let chain = self.chain(q);
        let p = chain.flange * nalgebra::Point3::from(*tool);
        Self::jacobian_of_point(&chain, &p.coords, JOINTS)
    }

    /// The geometric Jacobian of the flange origin.
    pub fn jacobian(&self, q: &JointVector) -> Jacobian {
        self.jacobian_at(q, &Vector3::zeros())
    }

    /// The Jacobian of a point `p` (arm-base frame) moved by the first `moving` joints only (a
    /// point on link `moving`); columns of later joints are zero. The simulator uses it to turn a
    /// contact force on a link into joint torques.
    pub fn jacobian_of_point(chain: &ChainFrames, p: &Vector3<f64>, moving: usize) -> Jacobian {
        let mut j = Jacobian::zeros();
        for (i, frame) in chain.joints.iter().enumerate().take(moving.min(JOINTS)) {
            let z = frame.rotation * Vector3::z();
            let o = frame.translation.vector;
            let lin = z.cross(&(p - o));
            j.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
            j.fixed_view_mut::<3, 1>(3, i).copy_from(&z);
        }
        j
    }
}

/// The 6-vector that takes `from` to `to`: position difference, then the rotation vector of
/// `to.rotation * from.rotation⁻¹`, both in the common parent frame.
pub fn pose_error(from: &Isometry3<f64>, to: &Isometry3<f64>) -> Vector6<f64> {
    let dp = to.translation.vector - from.translation.vector;
    let dr = (to.rotation * from.rotation.inverse()).scaled_axis();
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn q(v: [f64; 7]) -> JointVector {
        JointVector::from_column_slice(&v)
    }

    #[test]
    fn jacobian_matches_finite_differences_of_forward_kinematics() {
        let arm = Lwr4::default();
        let q0 = q([0.3, -0.5, 0.2, 1.1, -0.4, 0.7, 0.1]);
        let j = arm.jacobian(&q0);
        let h = 1e-6;
        for i in 0..7 {
            let mut qp = q0;
            qp[i] += h;
            let d = pose_error(&arm.forward(&q0), &arm.forward(&qp)) / h;
            for r in 0..6 {
                assert!((d[r] - j[(r, i)]).abs() < 1e-4, "J[{r},{i}]");
            }
        }
    }

    #[test]
    fn limits_clamp_with_margin() {
        let lim = ArmLimits::lwr4();
        let c = lim.clamp_position(&q([4.0, -4.0, 0.0, 0.0, 0.0, 0.0, 0.0]));
        assert!((c[0] - (170.0 - 0.5) * DEG).abs() < 1e-12);
        assert!((c[1] + (120.0 - 0.5) * DEG).abs() < 1e-12);
        assert_eq!(
            lim.position_violation(&q([0.0, FRAC_PI_2 * 1.5, 0.0, 0.0, 0.0, 0.0, 0.0])),
            Some(1)
        );
    }
}
