//! Known answers of the grasp pose optimiser (issue 4, "Must show"): what the method must choose
//! for shapes whose right grasp is not in doubt.

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Vector3};
use rosie_drivers::JointVector;
use rosie_drivers::frames::FrameId;
use rosie_skills::grasp::{
    AnyPose, Candidate, Contact, GraspConfig, GraspError, GraspPlanner, Reachability, Relevance,
    SearchMode, hand_point,
};
use rosie_skills::perception::ObjectGaussian;

const TABLE: f64 = 0.75;

fn object(mean: Vector3<f64>, sd: Vector3<f64>, yaw: f64) -> ObjectGaussian {
    let r = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw);
    let cov = r.matrix() * Matrix3::from_diagonal(&sd.component_mul(&sd)) * r.matrix().transpose();
    ObjectGaussian {
        mean,
        covariance: cov,
        count: 500,
        frame: FrameId::RobotBase,
        touches_border: false,
        occluded: false,
        visible_fraction: 1.0,
        extent: None,
    }
}

/// A solid upright cylinder standing on the table.
fn cylinder(x: f64, y: f64, radius: f64, height: f64) -> ObjectGaussian {
    let sd = Vector3::new(radius / 2.0, radius / 2.0, height / 12f64.sqrt());
    object(Vector3::new(x, y, TABLE + height / 2.0), sd, 0.0)
}

/// A solid box lying on the table, turned by `yaw`.
fn boxed(x: f64, y: f64, size: [f64; 3], yaw: f64) -> ObjectGaussian {
    let sd = Vector3::from(size) / 12f64.sqrt();
    object(Vector3::new(x, y, TABLE + size[2] / 2.0), sd, yaw)
}

fn planner() -> GraspPlanner {
    GraspPlanner::default()
}

/// The enclosure reward (60 x the density of the hand centre under the target) outweighs the
/// collision sums by two orders, so the hand comes in along the axis where the target's
/// Gaussian reaches farthest: a cylinder taller than it is wide from the top (the fingers close
/// across its diameter at mid-height), one wider than it is tall from the side.
#[test]
fn an_upright_cylinder_is_grasped_as_its_size_dictates() {
    // A tall bottle, 7 cm across and 25 cm tall.
    let bottle = cylinder(0.6, 0.0, 0.035, 0.25);
    let p = planner().plan(&bottle, &[], &[], TABLE, &AnyPose).unwrap();
    assert!(p.chosen.params.is_top(), "{:?}", p.chosen);
    assert!(!p.top_only);
    // A box deeper (along the approach) than it is tall, 8 cm wide: from the side. Its centre is
    // 9 cm up, past the table rule's 8.75 cm (the hand's body 1.5 cm above the table,
    // `relevance::top_only`).
    let long = boxed(0.6, 0.0, [0.24, 0.08, 0.18], 0.0);
    let p = planner().plan(&long, &[], &[], TABLE, &AnyPose).unwrap();
    assert!(!p.top_only);
    assert!(p.chosen.params.is_side(), "{:?}", p.chosen);
    // The side grasp comes from the robot's side (the planning frame's +y is -x of the base).
    assert!(p.chosen.hand_centre.x < long.mean.x);
}

/// Deviation (issue 14): nothing in eq. (13) keeps the planner from grasping an object the hand
/// cannot open around. A pot 24 cm across is wider than the open hand (11.6 cm between the tips)
/// across every closing axis: no grasp, and the error says how wide it is and what the hand
/// takes.
#[test]
fn an_object_wider_than_the_opening_gets_no_grasp() {
    let pot = cylinder(0.6, 0.0, 0.12, 0.18);
    match planner().plan(&pot, &[], &[], TABLE, &AnyPose) {
        Err(GraspError::TooWide { width, opening }) => {
            assert!(width > 0.2 && opening < 0.116, "{width} {opening}");
        }
        other => panic!("{other:?}"),
    }
    // The same pot 9 cm across fits.
    let narrow = cylinder(0.6, 0.0, 0.045, 0.18);
    assert!(planner().plan(&narrow, &[], &[], TABLE, &AnyPose).is_ok());
}

#[test]
fn a_flat_box_is_pinched_across_its_smallest_horizontal_extent() {
    for yaw in [0.0, 0.5, 1.2, -0.8] {
        // The peppermint tea box of Table I, 16 x 7 x 6 cm, lying.
        let b = boxed(0.6, 0.05, [0.16, 0.07, 0.06], yaw);
        let p = planner().plan(&b, &[], &[], TABLE, &AnyPose).unwrap();
        let short = Vector3::new(-yaw.sin(), yaw.cos(), 0.0);
        // The hand's x axis runs from the thumb to the fingers: the closing direction.
        let closing = p.chosen.palm_in_robot_base.rotation * Vector3::x();
        assert!(
            closing.dot(&short).abs() > 0.95,
            "yaw {yaw}: {:?}",
            p.chosen.params
        );
        {
            let mode = SearchMode::Global;
            let g = GraspPlanner::new(GraspConfig {
                mode,
                ..Default::default()
            })
            .plan(&b, &[], &[], TABLE, &AnyPose)
            .unwrap();
            let closing = g.chosen.palm_in_robot_base.rotation * Vector3::x();
            assert!(closing.dot(&short).abs() > 0.95, "global, yaw {yaw}");
            assert!(g.chosen.terms.total <= p.chosen.terms.total + 1e-9);
        }
    }
}

#[test]
fn a_small_object_near_the_table_is_grasped_from_the_top_above_the_table() {
    // The tape roll, 5 cm across and 4 cm tall: its centre is 2 cm above the table.
    let tape = cylinder(0.6, -0.1, 0.025, 0.04);
    let p = planner().plan(&tape, &[], &[], TABLE, &AnyPose).unwrap();
    assert!(p.top_only);
    assert!(p.candidates.iter().all(|c| c.params.is_top()));
    let hand = &planner().config.hand;
    for h in &hand.points {
        let q = hand_point(h, &p.chosen.params, &tape.mean);
        assert!(q.z >= TABLE - 1e-9, "hand point {h:?} at {}", q.z);
    }
}

/// The green teapot of Table I (22 x 17 x 12 cm) as a box, its 22 cm face turned toward the
/// target: `toward` is the horizontal unit direction from the target to it.
fn teapot_beside(
    target: &ObjectGaussian,
    toward: &Vector3<f64>,
    half: f64,
    gap: f64,
) -> ObjectGaussian {
    let d = toward * (half + 0.085 + gap);
    boxed(
        target.mean.x + d.x,
        target.mean.y + d.y,
        [0.17, 0.22, 0.12],
        toward.y.atan2(toward.x),
    )
}

/// The iced-tea carton of Table I (10 x 10 x 27 cm) standing beside the target.
fn iced_tea_beside(
    target: &ObjectGaussian,
    toward: &Vector3<f64>,
    half: f64,
    gap: f64,
) -> ObjectGaussian {
    let d = toward * (half + 0.05 + gap);
    boxed(
        target.mean.x + d.x,
        target.mean.y + d.y,
        [0.10, 0.10, 0.27],
        toward.y.atan2(toward.x),
    )
}

/// A target's footprint on the table, for placing a neighbour at a given gap from its surface.
enum Footprint {
    Round(f64),
    /// Width and depth (m), turned by a yaw.
    Box([f64; 2], f64),
}

/// The free grasp's closing axis (thumb to fingers) in the table plane, and the target's
/// half-width along it.
fn fingers_side(footprint: &Footprint, c: &Candidate) -> (Vector3<f64>, f64) {
    let x = c.palm_in_robot_base.rotation * Vector3::x();
    let d = Vector3::new(x.x, x.y, 0.0).normalize();
    let half = match footprint {
        Footprint::Round(r) => *r,
        Footprint::Box([w, depth], yaw) => {
            let (s, c) = yaw.sin_cos();
            (d.x * c + d.y * s).abs() * w / 2.0 + (-d.x * s + d.y * c).abs() * depth / 2.0
        }
    };
    (d, half)
}

/// Angle (rad, 0..pi/2) between a grasp's closing axis and the horizontal direction `d`.
fn closing_angle(c: &Candidate, d: &Vector3<f64>) -> f64 {
    let x = c.palm_in_robot_base.rotation * Vector3::x();
    Vector3::new(x.x, x.y, 0.0)
        .normalize()
        .dot(d)
        .abs()
        .clamp(0.0, 1.0)
        .acos()
}

/// Horizontal distance from the obstacle's centre to the nearest hand point.
fn nearest_hand_point(c: &Candidate, o: &ObjectGaussian) -> f64 {
    let hand = planner().config.hand;
    hand.points
        .iter()
        .map(|h| {
            ((c.palm_in_robot_base * Point3::from(h + hand.centre_in_palm)).coords - o.mean)
                .xy()
                .norm()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Issue 4: "an obstacle beside the target turns beta away from it", with the DEFAULT
/// configuration (enclosure weight 60, the seed's) and neighbours at the project's clutter gaps
/// (3-5 cm between surfaces) on the side where the free grasp's fingers (or thumb) would go.
///
/// Why only top grasps and only these neighbours (cost terms measured at the default weights):
/// - The enclosure reward is 60 x the target's density at the hand centre, with delta starting at
///   the smallest standard deviation: 1.2e5 (the assam tea box) to 3.4e5 (the can of peas). It
///   changes by 1e4-1e5 between approach directions (top against side, and over beta for a side
///   grasp: 80.7e3 to 104e3 for the assam box), while a neighbour 3-5 cm away adds at most ~250 to
///   the collision sum at the chosen grasp (up to ~9e3 at the worst side grasp). So a neighbour can
///   never change alpha, nor the beta of an elongated target's side grasp (a round one's turns:
///   `a_side_grasp_turns_away_from_a_neighbour`); every Table-I target here is grasped from the
///   top anyway (the enclosure prefers the axis where the target reaches farthest, or the table
///   rule).
/// - For a top grasp the approach is vertical, the reward does not depend on beta, and beta is
///   decided by the collision sums alone (target 18-830, neighbour 0-300): there a neighbour
///   turns the hand. A round or thin target (the can, the shower gel, the cup) costs nothing to
///   turn (target term 56.1, 38.0 and 18.4 at both betas), so the fingers swing 75-90 deg off
///   the line to the neighbour (its term at the turned grasp 0.1-27) and the nearest hand point
///   ends 4-6 cm farther from the neighbour's centre. An elongated target does not turn: see
///   the next test.
/// - Eq. (11) counts a neighbour only when its centre is farther than fingerlength (12.76 cm for
///   the DLR-HIT pinch) from the target's: another can of peas, an assam box or the iced-tea
///   carton 3-4 cm away (centres 9.5-12.5 cm apart) are "inside the grasp" and ignored. So the
///   neighbours here are the big ones of Table I: the teapot (3-5 cm) and the iced tea (5 cm).
#[test]
fn an_obstacle_beside_the_target_turns_beta_away_from_it() {
    for (target, footprint) in [
        // The can of peas, 7 cm across, 11 cm tall.
        (cylinder(0.6, 0.0, 0.035, 0.11), Footprint::Round(0.035)),
        // The shower gel, 17 x 8 x 3 cm, standing (8 wide, 3 deep), turned a little.
        (
            boxed(0.6, 0.05, [0.08, 0.03, 0.17], -0.4),
            Footprint::Box([0.08, 0.03], -0.4),
        ),
        // The white porcelain cup, 6 x 6 x 4 cm (top only by the table rule).
        (cylinder(0.62, -0.05, 0.03, 0.04), Footprint::Round(0.03)),
    ] {
        let free = planner().plan(&target, &[], &[], TABLE, &AnyPose).unwrap();
        assert!(free.chosen.params.is_top(), "{:?}", free.chosen.params);
        let (fingers, half) = fingers_side(&footprint, &free.chosen);
        let mut scenes = Vec::new();
        for gap in [0.03, 0.04, 0.05] {
            scenes.push((fingers, teapot_beside(&target, &fingers, half, gap)));
            scenes.push((-fingers, teapot_beside(&target, &-fingers, half, gap)));
        }
        scenes.push((fingers, iced_tea_beside(&target, &fingers, half, 0.05)));
        for (toward, other) in &scenes {
            let p = planner()
                .plan(&target, std::slice::from_ref(other), &[], TABLE, &AnyPose)
                .unwrap();
            let what = format!(
                "target at {:?}, neighbour at {:?}: beta {:+.3} -> {:+.3}",
                target.mean.xy(),
                other.mean.xy(),
                free.chosen.params.beta,
                p.chosen.params.beta
            );
            assert_eq!(p.relevant_obstacles, [0], "{what}");
            assert!(p.chosen.params.is_top(), "{what}");
            // The free grasp's fingers point at the neighbour; the new one's are turned at
            // least 60 deg away from it (75-90 deg on the seed's 15 deg grid).
            assert!(closing_angle(&free.chosen, toward) < 1e-6, "{what}");
            let turned = closing_angle(&p.chosen, toward);
            assert!(
                turned > 60f64.to_radians(),
                "{what}: turned {:.0} deg",
                turned.to_degrees()
            );
            // And the hand keeps farther from the neighbour than the free grasp would.
            assert!(
                nearest_hand_point(&p.chosen, other)
                    > nearest_hand_point(&free.chosen, other) + 0.03,
                "{what}"
            );
            // Removing the neighbour brings the free grasp back.
            let back = planner().plan(&target, &[], &[], TABLE, &AnyPose).unwrap();
            assert_eq!(back.chosen.params, free.chosen.params);
        }
        // (11) as printed: the iced tea 3 cm away (centres 11-12 cm apart, under fingerlength)
        // is "inside the grasp" and does not count: the grasp stays the free one.
        let near = iced_tea_beside(&target, &fingers, half, 0.03);
        let fingerlength = planner().config.hand.finger_length;
        assert!((near.mean - target.mean).xy().norm() < fingerlength);
        let printed = GraspPlanner::new(GraspConfig {
            relevance: Relevance::Printed,
            ..Default::default()
        });
        let q = printed
            .plan(&target, std::slice::from_ref(&near), &[], TABLE, &AnyPose)
            .unwrap();
        assert!(q.relevant_obstacles.is_empty());
        assert_eq!(q.chosen.params, free.chosen.params);
        // Corrected (the default): it is the neighbour a finger meets first, it counts, and the
        // hand turns away from it.
        let c = planner()
            .plan(&target, std::slice::from_ref(&near), &[], TABLE, &AnyPose)
            .unwrap();
        assert_eq!(c.relevant_obstacles, [0]);
        assert!(
            nearest_hand_point(&c.chosen, &near) > nearest_hand_point(&free.chosen, &near) + 0.02,
            "{:?} -> {:?}",
            free.chosen.params,
            c.chosen.params
        );
    }
}

/// What the method does with an elongated target (the assam tea box, 7 x 10 x 17 cm, standing)
/// when the teapot stands 3-5 cm beside it on the fingers' side: its top grasp does NOT turn its
/// closing axis off the box's 7 cm width, which costs more target collision than the neighbour
/// adds. The cheaper pose of the same axis is the hand turned half a turn, so the single thumb,
/// not the two fingers, faces the neighbour. The global search finds it, and so does the
/// first-minimum search, which descends from both start betas on the whole turn (the closing
/// axis across the smallest extension, thumb on either side).
#[test]
fn an_elongated_target_keeps_its_closing_axis_beside_an_obstacle() {
    let assam = boxed(0.6, 0.0, [0.07, 0.10, 0.17], 0.0);
    let free = planner().plan(&assam, &[], &[], TABLE, &AnyPose).unwrap();
    assert!(free.chosen.params.is_top());
    let (fingers, half) = fingers_side(&Footprint::Box([0.07, 0.10], 0.0), &free.chosen);
    let global = GraspPlanner::new(GraspConfig {
        mode: SearchMode::Global,
        ..Default::default()
    });
    let hand = planner().config.hand;
    for gap in [0.03, 0.05] {
        let pot = teapot_beside(&assam, &fingers, half, gap);
        let p = planner()
            .plan(&assam, std::slice::from_ref(&pot), &[], TABLE, &AnyPose)
            .unwrap();
        assert_eq!(p.relevant_obstacles, [0]);
        // The seed's half-turn grid keeps the free pose; its twin, half a turn about the
        // approach, which the planner also offers, is the same closing axis with the thumb on
        // the neighbour's side: cheaper, and chosen.
        assert_eq!(p.chosen.params.delta, free.chosen.params.delta);
        assert!(closing_angle(&p.chosen, &fingers) < 1e-6);
        assert!(p.chosen.terms.obstacle_collision > 10.0);
        let g = global
            .plan(&assam, std::slice::from_ref(&pot), &[], TABLE, &AnyPose)
            .unwrap();
        assert!(g.chosen.params.is_top());
        assert!(
            closing_angle(&g.chosen, &fingers) < 5f64.to_radians(),
            "{:?}",
            g.chosen.params
        );
        // The thumb tip (P3) now sits on the neighbour's side, the fingertips (P6, P9) away.
        let at = |c: &Candidate, i: usize| {
            (c.palm_in_robot_base * Point3::from(hand.points[i] + hand.centre_in_palm)).coords
        };
        let side = |c: &Candidate, i: usize| (at(c, i) - assam.mean).dot(&fingers);
        assert!(side(&g.chosen, 3) > 0.0 && side(&g.chosen, 6) < 0.0 && side(&g.chosen, 9) < 0.0);
        assert!(side(&p.chosen, 3) > 0.0 && side(&p.chosen, 6) < 0.0 && side(&p.chosen, 9) < 0.0);
    }
}

#[test]
fn a_contact_point_moves_the_next_grasp_away_from_it() {
    let hand = planner().config.hand.clone();
    for target in [
        cylinder(0.6, 0.0, 0.035, 0.25),
        boxed(0.6, 0.0, [0.16, 0.07, 0.06], 0.3),
    ] {
        let first = planner().plan(&target, &[], &[], TABLE, &AnyPose).unwrap();
        // The fore fingertip hit something.
        let tip = first.chosen.palm_in_robot_base
            * nalgebra::Point3::from(hand.points[6] + hand.centre_in_palm);
        let contact = Contact { point: tip.coords };
        let next = planner()
            .plan(&target, &[], &[contact], TABLE, &AnyPose)
            .unwrap();
        let nearest = |palm: &Isometry3<f64>| {
            hand.points
                .iter()
                .map(|h| (palm * nalgebra::Point3::from(h + hand.centre_in_palm) - tip).norm())
                .fold(f64::INFINITY, f64::min)
        };
        assert!(nearest(&first.chosen.palm_in_robot_base) < 1e-9);
        assert!(
            nearest(&next.chosen.palm_in_robot_base) > 0.02,
            "the next grasp still comes within {:.3} m of the contact",
            nearest(&next.chosen.palm_in_robot_base)
        );
    }
}

struct NoTop;
impl Reachability for NoTop {
    fn reach(&self, palm: &Isometry3<f64>) -> Option<JointVector> {
        // Out of reach with the palm facing down.
        ((palm.rotation * Vector3::z()).z > -0.9).then(JointVector::zeros)
    }
}

struct Nothing;
impl Reachability for Nothing {
    fn reach(&self, _palm: &Isometry3<f64>) -> Option<JointVector> {
        None
    }
}

#[test]
fn reachability_filters_the_ranked_candidates() {
    let bottle = cylinder(0.6, 0.0, 0.035, 0.25);
    let p = planner().plan(&bottle, &[], &[], TABLE, &NoTop).unwrap();
    assert!(p.chosen.params.is_side());
    assert_eq!(p.chosen.reachable, Some(true));
    assert!(p.candidates.iter().any(|c| c.reachable == Some(false)));
    // Ranked by cost.
    assert!(
        p.candidates
            .windows(2)
            .take(1)
            .all(|w| w[0].terms.total <= w[1].terms.total)
    );
    let e = planner()
        .plan(&bottle, &[], &[], TABLE, &Nothing)
        .unwrap_err();
    assert!(matches!(e, GraspError::Unreachable { checked, .. } if checked > 1));
}

#[test]
fn bad_input_is_an_error() {
    let mut b = cylinder(0.6, 0.0, 0.035, 0.25);
    b.mean.x = f64::NAN;
    assert!(planner().plan(&b, &[], &[], TABLE, &AnyPose).is_err());
    let ok = cylinder(0.6, 0.0, 0.035, 0.25);
    assert!(planner().plan(&ok, &[], &[], f64::NAN, &AnyPose).is_err());
    let bad = GraspPlanner::new(GraspConfig {
        beta_steps: 0,
        ..Default::default()
    });
    assert!(matches!(
        bad.plan(&ok, &[], &[], TABLE, &AnyPose),
        Err(GraspError::BadConfig { .. })
    ));
}

/// Deviation (issue 14): the table rule (9) bounds alpha and delta from the object's centre, but
/// the palm's centre sits 1.75 cm off the hand centre, and objects centred 5.5-7.25 cm above the
/// table got side grasps with the palm's edge inside it. Every candidate the planner ranks, for
/// objects centred from 2 to 12 cm up, keeps every hand point above the table top.
#[test]
fn no_candidate_puts_a_hand_point_below_the_table_top() {
    let hand = planner().config.hand.clone();
    for (k, height) in [0.04, 0.11, 0.125, 0.13, 0.145, 0.16, 0.24]
        .into_iter()
        .enumerate()
    {
        let object = boxed(0.6, 0.02, [0.07, 0.05, height], 0.3 * k as f64);
        for mode in [SearchMode::FirstLocalMinimum, SearchMode::Global] {
            let p = GraspPlanner::new(GraspConfig {
                mode,
                ..Default::default()
            })
            .plan(&object, &[], &[], TABLE, &AnyPose)
            .unwrap();
            for c in &p.candidates {
                for h in &hand.points {
                    let z = (c.palm_in_robot_base * Point3::from(h + hand.centre_in_palm)).z;
                    assert!(
                        z >= TABLE,
                        "{height} m tall, {mode:?}: {:?} puts {h:?} at {z}",
                        c.params
                    );
                }
            }
        }
    }
}

/// The seed's grid stops at the end of its half turn; ours wraps (issue 14). Beside the teapot
/// at 3 cm, the assam box's free top grasp (beta = -pi/2: the descent's start, and the first
/// step of the seed's grid) is not a local minimum on the whole turn: 15 deg further on, past
/// the seed grid's end, costs less, and the descent goes there instead of stopping at the edge.
#[test]
fn the_beta_descent_wraps_past_the_half_turn() {
    use std::f64::consts::{FRAC_PI_2, TAU};
    let assam = boxed(0.6, 0.0, [0.07, 0.10, 0.17], 0.0);
    let free = planner().plan(&assam, &[], &[], TABLE, &AnyPose).unwrap();
    let start = free.chosen.params.beta;
    assert!((start + FRAC_PI_2).abs() < 1e-9, "{start}");
    let (fingers, half) = fingers_side(&Footprint::Box([0.07, 0.10], 0.0), &free.chosen);
    let pot = teapot_beside(&assam, &fingers, half, 0.03);
    // With every pose reachable the candidates are the descents' minima and their twins.
    let p = planner()
        .plan(&assam, std::slice::from_ref(&pot), &[], TABLE, &AnyPose)
        .unwrap();
    let at = |beta: f64| {
        p.candidates.iter().find(|c| {
            let turn = (c.params.beta - beta).rem_euclid(TAU);
            turn.min(TAU - turn) < 1e-9
        })
    };
    let edge = at(start).expect("the start's pose, as a twin");
    let past = at(start - 15f64.to_radians()).expect("a minimum past the grid's end");
    assert!(
        !(-FRAC_PI_2..FRAC_PI_2).contains(&past.params.beta),
        "{:?}",
        past.params
    );
    assert!(past.terms.total < edge.terms.total, "{past:?} {edge:?}");
}

/// Issue 14: a side grasp turns away from a neighbour 3-10 cm off. The bottle (7 cm across,
/// 25 cm tall) with its top grasp out of reach (a shelf above it, say) is grasped from the side;
/// a neighbour on the free grasp's fingers' side, the teapot or a can of peas, turns the closing
/// axis (the enclosure reward of a round target does not depend on beta, so the neighbour's term
/// decides), and every hand point ends farther from it. The can's centre is 7 cm below the
/// bottle's: eq. (10) as printed calls it too low to reach the hand, but a side grasp's body
/// hangs 7.25 cm below the hand centre, and the corrected relevance counts it.
#[test]
fn a_side_grasp_turns_away_from_a_neighbour() {
    let bottle = cylinder(0.6, 0.0, 0.035, 0.25);
    let free = planner().plan(&bottle, &[], &[], TABLE, &NoTop).unwrap();
    assert!(free.chosen.params.is_side(), "{:?}", free.chosen.params);
    let (fingers, half) = fingers_side(&Footprint::Round(0.035), &free.chosen);
    let printed = GraspPlanner::new(GraspConfig {
        relevance: Relevance::Printed,
        ..Default::default()
    });
    for gap in [0.03, 0.05, 0.07, 0.10] {
        for toward in [fingers, -fingers] {
            let d = toward * (half + 0.035 + gap);
            let can = cylinder(bottle.mean.x + d.x, bottle.mean.y + d.y, 0.035, 0.11);
            let pot = teapot_beside(&bottle, &toward, half, gap);
            for other in [can.clone(), pot] {
                let p = planner()
                    .plan(&bottle, std::slice::from_ref(&other), &[], TABLE, &NoTop)
                    .unwrap();
                let what = format!(
                    "gap {gap}, neighbour at {:?}: {:?}",
                    other.mean, p.chosen.params
                );
                assert_eq!(p.relevant_obstacles, [0], "{what}");
                assert!(p.chosen.params.is_side(), "{what}");
                let turned = closing_angle(&p.chosen, &toward);
                assert!(
                    turned > 40f64.to_radians(),
                    "{what}: turned {:.0} deg",
                    turned.to_degrees()
                );
                assert!(
                    nearest_hand_point(&p.chosen, &other)
                        > nearest_hand_point(&free.chosen, &other) + 0.03,
                    "{what}"
                );
            }
            let q = printed
                .plan(&bottle, std::slice::from_ref(&can), &[], TABLE, &NoTop)
                .unwrap();
            assert!(q.relevant_obstacles.is_empty(), "{:?}", can.mean);
        }
    }
}
