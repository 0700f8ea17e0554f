//! An arm cycle shared by the device and halting tests: joint 1 speeds up gently from the
//! commanded position (10 rad/s² up to 0.2 rad/s), every other joint held.

use rosie_drivers::arm_loop::CycleFlow;
use rosie_drivers::{Arm, ArmState, HandState, JointCommand};

/// The cycle; `seen` is given each measurement.
pub fn creep_joint_1(
    mut seen: impl FnMut(&ArmState) + Send,
) -> impl FnMut(&mut dyn Arm, Option<&HandState>) -> CycleFlow + Send {
    let mut speed = 0.0f64;
    move |arm: &mut dyn Arm, _: Option<&HandState>| {
        let state = arm.read().expect("measurement");
        seen(&state);
        speed = f64::min(speed + 10.0 * 0.002, 0.2);
        let mut q = state.q_commanded;
        q[0] += speed * 0.002;
        arm.write(&JointCommand::soft(q)).expect("within limits");
        CycleFlow::Continue
    }
}
