//! `Perceive`: one camera frame to the table plane and one Gaussian per object (the seed's
//! step 2), the camera placed by the frame tree at the head's and the arm's measured joints.
//!
//! The perception pipeline runs on the robot's compute executor, so the tick is never held for
//! the milliseconds a frame takes. A result perception itself flags as probably wrong (a tilted
//! table: a wrong camera pose) is passed on with its warnings, and logged; one with no object on
//! the table fails, so a tree can look again.

use std::sync::Arc;
use std::time::Duration;

use rosie_drivers::frames::FrameId;
use rosie_executive::{
    ActionFuture, ActionHandle, AsyncAction, Category, NodeError, NodeKind, Output, PortSpec,
    Status, TickCtx,
};

use crate::Robot;
use crate::compute::{WorkKind, compute};
use crate::perception::{ObjectGaussian, PerceptionConfig, perceive};

use super::arm_legs::{hand_joints, measured_joints};
use super::values::TableView;

pub(crate) fn kind() -> NodeKind {
    NodeKind::new(
        "Perceive",
        Category::Action,
        "Takes a camera frame and finds the table plane and one Gaussian per object on it (robot \
         base frame). Fails when no object is found.",
    )
    .port(PortSpec::output::<TableView>("view", "The table plane and the objects").required())
    .port(PortSpec::output::<Vec<ObjectGaussian>>(
        "objects",
        "The objects alone",
    ))
    .async_action(|cfg| {
        Ok(Perceive {
            robot: cfg.resource::<Robot>()?,
            view: cfg.output("view")?,
            objects: cfg.output("objects")?,
        })
    })
}

struct Perceive {
    robot: Arc<Robot>,
    view: Output<TableView>,
    objects: Output<Vec<ObjectGaussian>>,
}

impl AsyncAction for Perceive {
    fn start(
        &mut self,
        _ctx: &mut TickCtx<'_>,
        halt: ActionHandle,
    ) -> Result<ActionFuture, NodeError> {
        let robot = self.robot.clone();
        let (view_port, objects_port) = (self.view, self.objects);
        Ok(Box::pin(async move {
            let frame = tokio::select! {
                biased;
                _ = halt.halted() => return Err(NodeError::failed("halted while taking a frame")),
                f = robot.camera.capture() => f.map_err(|e| NodeError::failed(format!("camera: {e}")))?,
            };
            let head = robot
                .pan_tilt
                .state()
                .map_err(|e| NodeError::failed(format!("pan-tilt: {e}")))?;
            if head.moving {
                return Err(NodeError::failed(
                    "the head was still moving when the frame was taken",
                ));
            }
            let q = measured_joints(&robot).await?;
            let hand = hand_joints(&robot)?;
            let camera_in_robot_base = robot
                .model
                .frame_tree(&q, &hand, head.pan, head.tilt)
                .frame_in(FrameId::Camera, FrameId::RobotBase)
                .map_err(|e| NodeError::failed(format!("camera frame: {e:?}")))?;
            let stamp = frame.stamp;
            let (frame, seen) = compute(&*robot.compute, WorkKind::Perception, move || {
                let seen = perceive(&frame, &camera_in_robot_base, &PerceptionConfig::default());
                (frame, seen)
            })
            .await
            .map_err(|e| NodeError::failed(e.to_string()))?;
            let seen = seen.map_err(|e| NodeError::failed(format!("perception: {e}")))?;
            if let Some(log) = &robot.log {
                log.perception(
                    &frame,
                    &camera_in_robot_base,
                    &seen.plane.plane,
                    &seen.objects,
                );
            }
            for w in &seen.warnings {
                tracing::warn!("Perceive: {w}");
            }
            let view = TableView {
                plane: seen.plane,
                objects: seen.objects,
                camera_in_robot_base,
                warnings: seen.warnings,
                stamp: stamp.as_secs_f64(),
            };
            tracing::info!(
                "Perceive: table top at {:.3} m ({:.1} deg tilt), {} object(s){}",
                view.table_z_under(&nalgebra::Vector3::new(0.7, 0.0, 0.0)),
                view.plane.tilt.to_degrees(),
                view.objects.len(),
                describe(&view.objects)
            );
            let found = !view.objects.is_empty();
            halt.set(objects_port, view.objects.clone());
            halt.set(view_port, view);
            if found {
                Ok(Status::Success)
            } else {
                Err(NodeError::failed("Perceive: no object on the table"))
            }
        }))
    }

    fn halt_bound(&self) -> Duration {
        Duration::from_secs(1)
    }
}

/// `: #0 at (0.62, -0.05, 0.81) m, 1234 points; #1 ...`
fn describe(objects: &[ObjectGaussian]) -> String {
    let mut s = String::new();
    for (k, o) in objects.iter().enumerate() {
        s.push_str(if k == 0 { ": " } else { "; " });
        s.push_str(&format!(
            "#{k} at ({:.2}, {:.2}, {:.2}) m, {} points",
            o.mean.x, o.mean.y, o.mean.z, o.count
        ));
    }
    s
}
