//! `LookAt`: point the pan-tilt head, and wait until it is there.

use std::sync::Arc;

use rosie_executive::{
    ActionFuture, ActionHandle, AsyncAction, Category, Input, NodeError, NodeKind, PortSpec,
    Status, TickCtx,
};

use crate::Robot;

pub(crate) fn kind() -> NodeKind {
    NodeKind::new(
        "LookAt",
        Category::Action,
        "Turns the pan-tilt head to pan and tilt (rad) and waits until it is there.",
    )
    .port(
        PortSpec::input::<f64>("pan", "Pan (rad), positive turns the head left")
            .default(0.0.into()),
    )
    .port(PortSpec::input::<f64>("tilt", "Tilt (rad), positive looks down").default(0.85.into()))
    .port(PortSpec::input::<f64>("speed", "Joint speed (rad/s)").default(0.5.into()))
    .port(
        PortSpec::input::<f64>(
            "timeout",
            "Longest wait for the head (s); a head that does not get there (or stops \
             answering) fails the skill",
        )
        .default(10.0.into()),
    )
    .async_action(|cfg| {
        Ok(LookAt {
            robot: cfg.resource::<Robot>()?,
            pan: cfg.input("pan")?,
            tilt: cfg.input("tilt")?,
            speed: cfg.input("speed")?,
            timeout: cfg.input("timeout")?,
        })
    })
}

struct LookAt {
    robot: Arc<Robot>,
    pan: Input<f64>,
    tilt: Input<f64>,
    speed: Input<f64>,
    timeout: Input<f64>,
}

impl AsyncAction for LookAt {
    fn start(
        &mut self,
        ctx: &mut TickCtx<'_>,
        halt: ActionHandle,
    ) -> Result<ActionFuture, NodeError> {
        let (pan, tilt, speed, timeout) = (
            ctx.get(&self.pan)?,
            ctx.get(&self.tilt)?,
            ctx.get(&self.speed)?,
            ctx.get(&self.timeout)?,
        );
        let timeout = std::time::Duration::try_from_secs_f64(timeout)
            .ok()
            .filter(|t| !t.is_zero())
            .ok_or_else(|| {
                NodeError::failed(format!(
                    "LookAt: timeout {timeout} s must be a positive time"
                ))
            })?;
        self.robot
            .pan_tilt
            .limits()
            .check(pan, tilt, speed)
            .map_err(|e| NodeError::failed(format!("LookAt: {e}")))?;
        let robot = self.robot.clone();
        Ok(Box::pin(async move {
            let head = robot.pan_tilt.move_to(pan, tilt, speed);
            let deadline = robot
                .clock
                .sleep_until(robot.clock.now().saturating_add(timeout));
            let state = tokio::select! {
                biased;
                _ = halt.halted() => return Err(NodeError::failed("halted while turning the head")),
                r = head => r.map_err(|e| NodeError::failed(format!("turning the head: {e}")))?,
                _ = deadline => {
                    return Err(NodeError::failed(format!(
                        "turning the head: not there after {:.1} s",
                        timeout.as_secs_f64()
                    )));
                }
            };
            tracing::info!(
                "LookAt: head at pan {:.2} rad, tilt {:.2} rad",
                state.pan,
                state.tilt
            );
            Ok(Status::Success)
        }))
    }
}
