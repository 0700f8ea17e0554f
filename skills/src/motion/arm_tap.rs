//! The arm's 500 Hz channels in a mission log, fed from inside the arm's cycle: what the arm
//! measured and was commanded, and what the fingers felt against the touch watch's threshold.
//!
//! The cycle must not block or allocate: each sample is a plain array record moved into the
//! channel's preallocated lock-free queue (`rosie_record::Channel::log`), encoded later on the
//! writer thread. A writer that falls behind costs dropped samples, counted in the log, never a
//! late cycle.

use std::time::Duration;

use rosie_drivers::{ArmState, HandState, JointCommand};
use rosie_record::{Channel, Json, RecordError, Recorder, Schema};
use serde::Serialize;
use serde_json::json;

use super::touch_guard::TouchWatch;

/// `/arm/state`: one cycle of the arm.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct ArmSample {
    /// Measured joint positions (rad).
    pub q: [f64; 7],
    /// The joint positions sent this cycle (rad).
    pub q_command: [f64; 7],
    /// The controller's estimate of external joint torques (Nm).
    pub torque_external: [f64; 7],
    /// Whether the controller accepted commands.
    pub commanding: bool,
}

/// `/hand/torques`: the fingers at this cycle, and the touch watch when a goal has one.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct FingerSample {
    /// Per finger (thumb, fore, middle, ring): abduction, base and middle joint torques (Nm).
    pub raw: [[f64; 3]; 4],
    /// The watch's filtered torques (`None` without a watch).
    pub filtered: Option<[[f64; 3]; 4]>,
    /// The watch's baseline, the torques when the goal began.
    pub baseline: Option<[[f64; 3]; 4]>,
    /// The change from the baseline that counts as a touch (Nm).
    pub threshold: Option<f64>,
    /// Whether the watch has latched a touch.
    pub touched: bool,
}

/// The two channels, as the motion loop holds them.
#[derive(Debug, Clone)]
pub struct ArmTap {
    state: Channel<Json<ArmSample>>,
    fingers: Channel<Json<FingerSample>>,
}

/// 16 s of 500 Hz samples per channel: a writer stalled that long drops, the arm never waits.
const CAPACITY: usize = 8192;

fn joints_schema() -> serde_json::Value {
    json!({ "type": "array", "items": { "type": "number" }, "minItems": 7, "maxItems": 7 })
}

fn fingers_schema() -> serde_json::Value {
    json!({ "type": ["array", "null"], "items": { "type": "array", "items": { "type": "number" } } })
}

impl ArmTap {
    /// The channels on `recorder`.
    pub fn new(recorder: &Recorder) -> Result<Self, RecordError> {
        let state = recorder.channel_with_capacity(
            "/arm/state",
            Schema::json(
                "rosie.ArmState",
                &json!({
                    "type": "object",
                    "properties": {
                        "q": joints_schema(),
                        "q_command": joints_schema(),
                        "torque_external": joints_schema(),
                        "commanding": { "type": "boolean" }
                    }
                }),
            ),
            CAPACITY,
        )?;
        let fingers = recorder.channel_with_capacity(
            "/hand/torques",
            Schema::json(
                "rosie.FingerTorques",
                &json!({
                    "type": "object",
                    "properties": {
                        "raw": fingers_schema(),
                        "filtered": fingers_schema(),
                        "baseline": fingers_schema(),
                        "threshold": { "type": ["number", "null"] },
                        "touched": { "type": "boolean" }
                    }
                }),
            ),
            CAPACITY,
        )?;
        Ok(Self { state, fingers })
    }

    /// Record one cycle (no allocation, no lock).
    pub(crate) fn cycle(
        &self,
        state: &ArmState,
        command: &JointCommand,
        hand: Option<&HandState>,
        watch: Option<&TouchWatch>,
    ) {
        let at: Duration = state.stamp;
        self.state.log(
            at,
            ArmSample {
                q: state.q.into(),
                q_command: command.q.into(),
                torque_external: state.torque_external.into(),
                commanding: state.commanding,
            },
        );
        if let Some(h) = hand {
            self.fingers.log(
                at,
                FingerSample {
                    raw: h.torques,
                    filtered: watch.map(TouchWatch::filtered),
                    baseline: watch.and_then(TouchWatch::baseline),
                    threshold: watch.map(TouchWatch::threshold),
                    touched: watch.is_some_and(|w| w.touch().is_some()),
                },
            );
        }
    }
}
