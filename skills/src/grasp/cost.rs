//! The grasp cost, eq. (1)-(3) and (12)-(13) of the seed paper.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use super::hand_model::HandModel;
use super::params::GraspParams;

/// A Gaussian prepared for fast density evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Density {
    /// The object centre `Q` = mu (m), in the frame the hand points are evaluated in (the
    /// planner's planning frame).
    pub mean: Vector3<f64>,
    /// `Sigma^-1` (1/m^2) of the symmetrised covariance with [`MIN_VARIANCE`] added.
    pub inverse: Matrix3<f64>,
    /// `1 / ((2 pi)^(3/2) sqrt(det Sigma))` (1/m^3): the density at the mean.
    pub scale: f64,
}

/// Variance added to every covariance (m^2): a flat cluster (a box top seen face-on) has a
/// near-singular covariance, and (2) needs its inverse.
pub const MIN_VARIANCE: f64 = 1e-6;

impl Density {
    /// `None` when the mean or covariance is not finite.
    pub fn new(mean: &Vector3<f64>, covariance: &Matrix3<f64>) -> Option<Self> {
        if !mean.iter().chain(covariance.iter()).all(|v| v.is_finite()) {
            return None;
        }
        let sym = (covariance + covariance.transpose()) * 0.5 + Matrix3::identity() * MIN_VARIANCE;
        let det = sym.determinant();
        let inverse = sym.try_inverse().filter(|_| det > 0.0)?;
        let c = (2.0 * std::f64::consts::PI).powf(1.5);
        Some(Self {
            mean: *mean,
            inverse,
            scale: 1.0 / (c * det.sqrt()),
        })
    }

    /// Eq. (2): the density at `p`.
    pub fn at(&self, p: &Vector3<f64>) -> f64 {
        let d = p - self.mean;
        self.scale * (-0.5 * d.dot(&(self.inverse * d))).exp()
    }
}

/// The hand's axes at a grasp, in the planning frame: `(u, X, Y)` of eq. (3) as corrected in
/// [`cost`].
pub fn hand_axes(alpha: f64, beta: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    (
        Vector3::new(ca * sb, ca * cb, sa),
        Vector3::new(cb, -sb, 0.0),
        Vector3::new(-sa * sb, -sa * cb, ca),
    )
}

/// Eq. (3): hand point `h` (hand coordinates) at grasp `g` around `q`, in the planning frame.
pub fn hand_point(h: &Vector3<f64>, g: &GraspParams, q: &Vector3<f64>) -> Vector3<f64> {
    let (u, x, y) = hand_axes(g.alpha, g.beta);
    q + u * (g.delta - h.z) + x * h.x + y * h.y
}

/// The terms of one grasp's cost, so a log can show why one grasp won.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct CostTerms {
    /// Sum of the hand points' densities under the target (1/m^3): the target part of eq. (13).
    pub target_collision: f64,
    /// Sum of the hand points' densities under the relevant obstacles and the contact points
    /// (1/m^3): the `j >= 1` part of eq. (13).
    pub obstacle_collision: f64,
    /// The enclosure reward (subtracted): `CostWeights::enclosure` times the target density at
    /// the hand centre.
    pub enclosure: f64,
    /// The charge a_delta (added): `CostWeights::delta_charge` times the number of hand points
    /// times delta (m).
    pub delta_charge: f64,
    /// The cost that is minimised: `target_collision + obstacle_collision - enclosure +
    /// delta_charge`; lower is better.
    pub total: f64,
}

/// Weights of the cost.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CostWeights {
    /// Enclosure reward factor (seed implementation: 60).
    pub enclosure: f64,
    /// a_delta per hand point per metre of delta.
    pub delta_charge: f64,
}

/// Eq. (13) for one grasp: `objects[0]` is the target, the rest relevant obstacles and contacts.
/// Points are in the planning frame.
///
/// - (1)-(2): the collision probability of a hand point `P` with an object `(Q, Sigma)` is the
///   Gaussian density `f(P, Q, Sigma) = exp(-d^T Sigma^-1 d / 2) / ((2 pi)^(3/2) sqrt(det Sigma))`.
/// - (3): the hand point `i` (hand coordinates `x_i, y_i, z_i`) at grasp `(alpha, beta, delta)`
///   around `Q` is `Q + (delta - z_i) u + x_i X + y_i Y` with the approach direction
///   `u = [c_a s_b, c_a c_b, s_a]` (from the object to the hand) as printed. The printed x and y
///   columns are `X = [c_b, s_b, 0]` and `Y = [-s_a s_b, s_a c_b, c_a]`, which are not
///   orthogonal to `u` for a side grasp (alpha = 0) unless beta is a multiple of pi/2: the hand
///   would be sheared. We keep the printed `u`, x and z rows and flip the two y-row signs,
///   `X = [c_b, -s_b, 0]`, `Y = [-s_a s_b, -s_a c_b, c_a]`: then `(X, Y, -u)` is a right-handed
///   rotation (the hand's z points at the object, as the paper says) and every point keeps its
///   distance to the others. For beta = 0 and for top grasps the two forms place the hand alike
///   up to the mirror of the hand's y axis.
/// - (12)-(13): the cost is the sum of those densities over the hand points and over the target
///   and every relevant obstacle, minus the enclosure reward (the seed implementation's
///   `60 x f(hand centre, Q, Sigma)`, the probability that the hand centre is inside the target),
///   plus the charge `a_delta` on the distance (`a_delta = charge x points x delta`: the paper
///   calls it "a factor charging for a further delta depending on the number of finger points
///   and delta", so it enters the minimised cost as a penalty).
pub fn cost(
    hand: &HandModel,
    g: &GraspParams,
    objects: &[Density],
    weights: &CostWeights,
) -> CostTerms {
    let Some(target) = objects.first() else {
        return CostTerms::default();
    };
    let mut t = CostTerms::default();
    for h in &hand.points {
        let p = hand_point(h, g, &target.mean);
        t.target_collision += target.at(&p);
        t.obstacle_collision += objects[1..].iter().map(|o| o.at(&p)).sum::<f64>();
    }
    let centre = hand_point(&Vector3::zeros(), g, &target.mean);
    t.enclosure = weights.enclosure * target.at(&centre);
    t.delta_charge = weights.delta_charge * hand.points.len() as f64 * g.delta;
    t.total = t.target_collision + t.obstacle_collision - t.enclosure + t.delta_charge;
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_density_of_a_unit_gaussian_at_its_mean_and_one_sigma_out() {
        let g = Density::new(
            &Vector3::zeros(),
            &(Matrix3::identity() * (1.0 - MIN_VARIANCE)),
        )
        .unwrap();
        let c = (2.0 * std::f64::consts::PI).powf(1.5);
        assert!((g.at(&Vector3::zeros()) - 1.0 / c).abs() < 1e-12);
        assert!((g.at(&Vector3::x()) - (-0.5f64).exp() / c).abs() < 1e-12);
        assert!(Density::new(&Vector3::repeat(f64::NAN), &Matrix3::identity()).is_none());
    }

    #[test]
    fn eq3_places_a_rigid_hand_at_every_alpha_and_beta() {
        let hand = HandModel::default();
        let q = Vector3::new(0.1, 0.2, 0.3);
        for alpha in [0.0, std::f64::consts::FRAC_PI_2, 0.7] {
            for beta in [-1.2, -0.3, 0.0, 0.4, 1.5] {
                let g = GraspParams {
                    alpha,
                    beta,
                    delta: 0.05,
                };
                let (u, x, y) = hand_axes(alpha, beta);
                assert!(
                    (x.cross(&y) + u).norm() < 1e-12,
                    "right-handed, z toward the object"
                );
                for a in &hand.points {
                    for b in &hand.points {
                        let d = (hand_point(a, &g, &q) - hand_point(b, &g, &q)).norm();
                        assert!((d - (a - b).norm()).abs() < 1e-12);
                    }
                }
                // The hand centre is delta from Q along u.
                let c = hand_point(&Vector3::zeros(), &g, &q);
                assert!(((c - q) - u * 0.05).norm() < 1e-12);
            }
        }
    }

    #[test]
    fn the_printed_eq3_shears_a_side_grasp() {
        // As printed, X = [c_b, s_b, 0] and u = [s_b, c_b, 0] at alpha = 0: at beta = pi/4
        // they coincide, so the hand would collapse onto its approach line.
        let b = std::f64::consts::FRAC_PI_4;
        let printed_x = Vector3::new(b.cos(), b.sin(), 0.0);
        let (u, x, _) = hand_axes(0.0, b);
        assert!((printed_x.dot(&u) - 1.0).abs() < 1e-12);
        assert!(x.dot(&u).abs() < 1e-12);
    }
}
