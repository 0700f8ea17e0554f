//! Which parameters and obstacles the search considers: the table rule (9) and the obstacle
//! relevance test (10)-(11).

use nalgebra::{Matrix3, Vector3};

use serde::{Deserialize, Serialize};

use super::hand_model::HandModel;

/// Table rule (9): an object whose centre is less than half a palm width above the table is
/// grasped from the top (alpha = pi/2 only).
///
/// **Deviation:** "half a palm width" is the palm's edge exactly at the table for a side grasp
/// centred on the object, and the palm is not the hand's lowest part: in our hand frame the
/// palm box sits 1.75 cm below the hand centre. A side grasp is allowed only where the whole
/// hand body (palm box and finger capsules, [`HandModel::body_below_centre`]) stays
/// [`HandModel::table_margin`] above the table, which the motion controller's table repeller
/// needs to let the hand arrive (issue 13); for the seed hand that is a centre 8.75 cm up, not
/// 5.5 cm.
pub fn top_only(mean: &Vector3<f64>, table_z: f64, hand: &HandModel) -> bool {
    mean.z - table_z < hand.body_below_centre + hand.table_margin
}

/// The second half of (9), "delta > z_table + fingerlength", in our coordinates: a top grasp
/// keeps the hand above the table. A point at hand z `z_i` sits at height `mu_z + delta - z_i`,
/// so delta must reach `z_table - mu_z + max z_i`.
///
/// **Deviation:** as in [`top_only`], `max z_i` is the hand body's lowest surface (the fingertip
/// capsules' radius included, [`HandModel::body_past_centre`]) and the hand keeps
/// [`HandModel::table_margin`] above the table: the paper's points are the fingertips' centres,
/// which would put the fingers' surfaces into the table.
pub fn top_delta_min(mean: &Vector3<f64>, table_z: f64, hand: &HandModel) -> f64 {
    table_z - mean.z + hand.body_past_centre + hand.table_margin
}

/// Obstacle relevance (10)-(11): obstacle `j` counts when it is tall enough to reach the hand,
/// `mu_z - mu_z^j < s_z^j`, and far enough not to be inside the grasp,
/// `sqrt((mu_x - mu_x^j)^2 + (mu_y - mu_y^j)^2) > fingerlength`. `s_z^j` is the obstacle's
/// vertical extent, taken as the standard deviation `sqrt(Sigma_j[z, z])` (eq. 4 names the
/// diagonal of Sigma; (8) and (10) compare it with lengths).
pub fn obstacle_relevant(
    target: &Vector3<f64>,
    obstacle: &Vector3<f64>,
    obstacle_cov: &Matrix3<f64>,
    hand: &HandModel,
) -> bool {
    let s_z = obstacle_cov[(2, 2)].max(0.0).sqrt();
    let tall = target.z - obstacle.z < s_z;
    let far = (target.xy() - obstacle.xy()).norm() > hand.finger_length;
    tall && far
}

/// Which obstacles the cost counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Relevance {
    /// Eq. (10)-(11) as printed ([`obstacle_relevant`]): tall enough, and farther than the
    /// finger length. It drops every neighbour nearer than 12.76 cm, the very ones a finger
    /// meets in clutter.
    Printed,
    /// Deviation (the default): tall enough (10), and near enough that a hand point can come
    /// near it ([`obstacle_can_touch`]). A neighbour inside the finger length is the one most
    /// likely to be hit, so it counts most, not least.
    #[default]
    CanTouch,
}

impl Relevance {
    /// Does obstacle `obstacle` (its mean and covariance) count for a grasp of `target`?
    pub fn counts(
        self,
        target: &Vector3<f64>,
        obstacle: &Vector3<f64>,
        obstacle_cov: &Matrix3<f64>,
        hand: &HandModel,
    ) -> bool {
        match self {
            Relevance::Printed => obstacle_relevant(target, obstacle, obstacle_cov, hand),
            Relevance::CanTouch => obstacle_can_touch(target, obstacle, obstacle_cov, hand),
        }
    }
}

/// The corrected relevance: the obstacle can reach up to the hand and is near enough to touch
/// it.
///
/// - Height: (10) compares the obstacle's height with the target's *centre*, but the hand
///   reaches below it: a side grasp's body hangs [`HandModel::body_below_centre`] (7.25 cm)
///   under the hand centre, a top grasp's fingertips up to [`HandModel::body_past_centre`] past
///   it. A can of peas beside a bottle's mid-height side grasp is "too low" by (10) and meets
///   the lower finger. The obstacle counts when its top (three vertical standard deviations
///   above its centre) reaches the lowest the hand can be.
/// - Distance: its centre within the hand's reach about the target (the finger length plus half
///   the palm's width) plus three of its own horizontal standard deviations.
///
/// Beyond either bound its density at every hand point is below exp(-4.5) of its peak: it cannot
/// change the cost.
pub fn obstacle_can_touch(
    target: &Vector3<f64>,
    obstacle: &Vector3<f64>,
    obstacle_cov: &Matrix3<f64>,
    hand: &HandModel,
) -> bool {
    let s_z = obstacle_cov[(2, 2)].max(0.0).sqrt();
    let lowest_hand = target.z - hand.body_below_centre.max(hand.body_past_centre);
    let tall = obstacle.z + 3.0 * s_z > lowest_hand;
    let spread = obstacle_cov[(0, 0)]
        .max(obstacle_cov[(1, 1)])
        .max(0.0)
        .sqrt();
    let reach = hand.finger_length + 0.5 * hand.palm_width + 3.0 * spread;
    let near = (target.xy() - obstacle.xy()).norm() < reach;
    tall && near
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn low_obstacles_and_obstacles_inside_the_grasp_do_not_count() {
        let h = HandModel::default();
        let t = Vector3::new(0.6, 0.0, 0.85);
        let cov = Matrix3::from_diagonal(&Vector3::new(4e-4, 4e-4, 1e-3));
        assert!(obstacle_relevant(
            &t,
            &Vector3::new(0.6, 0.2, 0.85),
            &cov,
            &h
        ));
        // Centre 10 cm lower than the target's, vertical sd 3 cm: cannot reach the hand.
        assert!(!obstacle_relevant(
            &t,
            &Vector3::new(0.6, 0.2, 0.75),
            &cov,
            &h
        ));
        // 5 cm beside the target: inside the grasp, as printed...
        assert!(!obstacle_relevant(
            &t,
            &Vector3::new(0.6, 0.05, 0.85),
            &cov,
            &h
        ));
        // ... and the first thing a finger meets, corrected.
        let near = Vector3::new(0.6, 0.05, 0.85);
        assert!(obstacle_can_touch(&t, &near, &cov, &h));
        assert!(Relevance::CanTouch.counts(&t, &near, &cov, &h));
        assert!(!Relevance::Printed.counts(&t, &near, &cov, &h));
        // Far off (40 cm): out of the hand's reach either way; low: under it.
        assert!(!obstacle_can_touch(
            &t,
            &Vector3::new(0.6, 0.4, 0.85),
            &cov,
            &h
        ));
        // Low by (10), its centre 10 cm under the target's with a vertical sd of 3 cm, but its
        // top reaches the fingers hanging below the hand centre: it counts.
        let low = Vector3::new(0.6, 0.05, 0.75);
        assert!(obstacle_can_touch(&t, &low, &cov, &h));
        // 3 sd above its centre below the hand's lowest reach: it cannot.
        let lowest = t.z - h.body_below_centre.max(h.body_past_centre);
        let under = Vector3::new(0.6, 0.05, lowest - 3.0 * cov[(2, 2)].sqrt() - 1e-3);
        assert!(!obstacle_can_touch(&t, &under, &cov, &h));
    }

    #[test]
    fn a_small_object_near_the_table_is_top_only() {
        let h = HandModel::default();
        assert!(top_only(&Vector3::new(0.6, 0.0, 0.77), 0.75, &h));
        assert!(!top_only(&Vector3::new(0.6, 0.0, 0.85), 0.75, &h));
        // 7 cm up: the paper's rule (half the 11 cm palm) allows a side grasp; ours does not,
        // the palm box's edge would be 2.5 mm from the table, not 1.5 cm.
        assert!(0.07 > h.palm_width / 2.0);
        assert!(top_only(&Vector3::new(0.6, 0.0, 0.82), 0.75, &h));
        // Just past the hand body's reach below its centre plus the margin: allowed.
        let edge = h.body_below_centre + h.table_margin;
        assert!(!top_only(
            &Vector3::new(0.6, 0.0, 0.75 + edge + 1e-6),
            0.75,
            &h
        ));
        assert!(top_only(
            &Vector3::new(0.6, 0.0, 0.75 + edge - 1e-6),
            0.75,
            &h
        ));
    }

    #[test]
    fn a_top_grasp_keeps_the_fingertips_surfaces_above_the_table_by_the_margin() {
        let h = HandModel::default();
        let mean = Vector3::new(0.6, 0.0, 0.77);
        let delta = top_delta_min(&mean, 0.75, &h);
        // The lowest surface of the hand, `body_past_centre` below the hand centre, which sits
        // `delta` above the object's centre, is `table_margin` over the table.
        let lowest = mean.z + delta - h.body_past_centre;
        assert!((lowest - (0.75 + h.table_margin)).abs() < 1e-12);
    }
}
