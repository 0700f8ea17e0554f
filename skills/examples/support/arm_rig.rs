//! The motion controller on a simulated arm, as the examples and their tests drive it: the
//! controller's cycle stepped by the simulation (the hand's measured joints passed on for the
//! finger capsules), its handle for goals, and a preview of the same configuration.

use rosie_drivers::arm_loop::{ArmLoop, CycleFlow};
use rosie_drivers::frames::RobotModel;
use rosie_drivers::{Arm, HandState};
use rosie_sim::Simulation;
use rosie_skills::motion::{MotionConfig, MotionError, MotionHandle, MotionPreview, motion_loop};

/// The controller for `believed`, configured as `config`, running on `sim`'s arm while the
/// returned loop lives.
pub fn drive(
    sim: &Simulation,
    believed: &RobotModel,
    config: MotionConfig,
) -> Result<(MotionPreview, MotionHandle, ArmLoop), MotionError> {
    let preview = MotionPreview::new(believed.arm.clone(), config.clone())?;
    let (handle, mut driver) = motion_loop(believed.arm.clone(), config)?;
    let arm_loop = sim.run_arm_cycle(move |arm: &mut dyn Arm, hand: Option<&HandState>| {
        if let Some(h) = hand {
            driver.set_hand(&h.joints);
        }
        let _ = driver.run_once(arm);
        CycleFlow::Continue
    });
    Ok((preview, handle, arm_loop))
}
