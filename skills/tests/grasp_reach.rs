//! The planner's reachability filter on the real arm model: grasps the arm cannot take are
//! dropped, and the joints it returns do put the palm where the grasp wants it.

use nalgebra::{Matrix3, Vector3};
use rosie_drivers::frames::FrameId;
use rosie_drivers::frames::RobotModel;
use rosie_skills::ArmReachability;
use rosie_skills::grasp::{GraspConfig, GraspError, GraspPlanner};
use rosie_skills::perception::ObjectGaussian;

const TABLE: f64 = 0.75;

fn can_at(x: f64, y: f64) -> ObjectGaussian {
    let (r, h) = (0.035, 0.11);
    ObjectGaussian {
        mean: Vector3::new(x, y, TABLE + h / 2.0),
        covariance: Matrix3::from_diagonal(&Vector3::new(r * r / 4.0, r * r / 4.0, h * h / 12.0)),
        count: 400,
        frame: FrameId::RobotBase,
        touches_border: false,
        occluded: false,
        visible_fraction: 1.0,
        extent: None,
    }
}

#[test]
fn a_can_in_front_of_the_arm_is_grasped_with_joints_that_reach_the_palm_pose() {
    let model = RobotModel::default();
    let reach = ArmReachability::new(&model).unwrap();
    let plan = GraspPlanner::new(GraspConfig::default())
        .plan(&can_at(0.6, -0.1), &[], &[], TABLE, &reach)
        .unwrap();
    let q = plan
        .chosen
        .joints
        .expect("the chosen grasp carries its joints");
    let palm = model.robot_base_in_world.inverse()
        * model.arm_base_in_world()
        * model.arm.forward(&q)
        * model.palm_in_flange;
    let err = (palm.translation.vector - plan.chosen.palm_in_robot_base.translation.vector).norm();
    assert!(err < 0.005, "palm {err} m from the grasp's pose");
    let angle = palm
        .rotation
        .angle_to(&plan.chosen.palm_in_robot_base.rotation);
    assert!(
        angle < 2f64.to_radians(),
        "palm {angle} rad off the grasp's orientation"
    );
}

#[test]
fn a_can_out_of_the_arms_reach_has_no_grasp() {
    let reach = ArmReachability::new(&RobotModel::default()).unwrap();
    let result =
        GraspPlanner::new(GraspConfig::default()).plan(&can_at(2.5, 0.0), &[], &[], TABLE, &reach);
    assert!(
        matches!(result, Err(GraspError::Unreachable { .. })),
        "{result:?}"
    );
}
