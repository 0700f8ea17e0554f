//! The real robot's backends, built from a robot description: the same [`Robot`] skills get
//! from the simulator, with every device behind its real protocol.
//!
//! The order is the safe one: the devices that only sense or move slowly first (camera, head,
//! hand), the arm last, because once FRI is in command mode every 2 ms measurement must be
//! answered: the arm's loop thread starts the moment the handshake ends. A device that cannot
//! be reached stops the build with an error that names it; nothing is half-started (what was
//! opened is closed as the partial build is dropped).

use std::net::UdpSocket;
use std::sync::Arc;

use rosie_drivers::arm_loop::{ArmLoop, LoopConfig, spawn_arm_loop};
use rosie_drivers::frames::RobotModel;
use rosie_drivers::{Hand, PanTilt, RangeCamera};
use rosie_skills::compute::Compute;
use rosie_skills::motion::{ArmTap, MotionConfig, motion_loop};
use rosie_skills::recording::RobotLog;
use rosie_skills::{ArmMotion, Robot};
use rosie_time::Clock;

use crate::robot_description::RobotDescription;

/// The robot on its real backends, and the arm's loop thread.
pub struct Hardware {
    /// The driver handles, as skills get them.
    pub robot: Arc<Robot>,
    /// The arm's 500 Hz loop over FRI.
    pub arm_loop: ArmLoop,
    /// The FRI link's counters.
    #[cfg(feature = "fri")]
    pub link: rosie_fri::LinkMonitor,
}

/// Why the robot could not be brought up.
#[derive(Debug, thiserror::Error)]
pub enum HardwareError {
    /// A device the mission needs is not in the description.
    #[error("robot description: no `{0}:` section (a mission needs every device)")]
    Missing(&'static str),
    /// This build has no backend for a device.
    #[cfg_attr(
        all(
            feature = "fri",
            feature = "hand-link",
            feature = "powercube",
            feature = "sr4000"
        ),
        allow(dead_code)
    )]
    #[error("{device}: rosie was built without the `{feature}` feature")]
    NotBuilt {
        /// The device.
        device: &'static str,
        /// The cargo feature that brings its backend.
        feature: &'static str,
    },
    /// A device did not come up.
    #[error("{device}: {reason}")]
    Device {
        /// The device.
        device: &'static str,
        /// What went wrong.
        reason: String,
    },
}

fn device(device: &'static str) -> impl Fn(String) -> HardwareError {
    move |reason| HardwareError::Device { device, reason }
}

/// The mission log's robot and arm channels, made before the devices are.
pub struct RobotChannels {
    arm: ArmTap,
    robot: RobotLog,
}

impl RobotChannels {
    /// The channels on `rec` for a robot of `model`.
    pub fn new(rec: &rosie_record::Recorder, model: &RobotModel) -> Result<Self, HardwareError> {
        let log = |e: rosie_record::RecordError| device("mission log")(e.to_string());
        Ok(Self {
            arm: ArmTap::new(rec).map_err(log)?,
            robot: RobotLog::new(rec, model).map_err(log)?,
        })
    }
}

/// What a build takes besides the description.
pub struct Sources {
    /// The run's clock.
    pub clock: Arc<dyn Clock>,
    /// Where perception and planning run.
    pub compute: Arc<dyn Compute>,
    /// The robot's model as it believes it.
    pub model: RobotModel,
    /// A camera to use instead of the description's (the simulator's, for the loopback run).
    pub camera: Option<Arc<dyn RangeCamera>>,
    /// The FRI socket, already bound (so a peer could be told its port first).
    pub arm_socket: Option<UdpSocket>,
    /// The mission log's channels.
    pub log: Option<RobotChannels>,
}

/// Opens the camera the description names.
pub fn camera(
    desc: &RobotDescription,
    clock: Arc<dyn Clock>,
) -> Result<Arc<dyn RangeCamera>, HardwareError> {
    let Some(c) = &desc.camera else {
        return Err(HardwareError::Missing("camera"));
    };
    #[cfg(feature = "sr4000")]
    {
        let config = sr4000_config(c).map_err(device("camera"))?;
        let cam = rosie_sr4000::Sr4000::open(config, clock)
            .map_err(|e| device("camera")(e.to_string()))?;
        Ok(Arc::new(cam))
    }
    #[cfg(not(feature = "sr4000"))]
    {
        let _ = (c, clock);
        Err(HardwareError::NotBuilt {
            device: "camera",
            feature: "sr4000",
        })
    }
}

/// The SR4000 settings of a `camera:` section.
#[cfg(feature = "sr4000")]
pub fn sr4000_config(
    c: &crate::robot_description::CameraDescription,
) -> Result<rosie_sr4000::Sr4000Config, String> {
    let address: rosie_sr4000::Address = c
        .address
        .parse()
        .map_err(|e| format!("camera.address `{}`: {e}", c.address))?;
    let mut config = rosie_sr4000::Sr4000Config::new(address);
    if let Some(l) = &c.library {
        config.library = Some(l.clone());
    }
    if let Some(t) = c.timeout {
        config.timeout = t;
    }
    if let Some(m) = c.min_confidence {
        config.min_confidence = m;
    }
    config.validate().map_err(|e| e.to_string())?;
    Ok(config)
}

/// Opens the pan-tilt head the description names.
pub fn pan_tilt(
    desc: &RobotDescription,
    clock: Arc<dyn Clock>,
) -> Result<Arc<dyn PanTilt>, HardwareError> {
    let Some(p) = &desc.pan_tilt else {
        return Err(HardwareError::Missing("pan_tilt"));
    };
    #[cfg(feature = "powercube")]
    {
        let config = powercube_config(p).map_err(device("pan-tilt"))?;
        let path = p.port.to_string_lossy();
        let head = rosie_powercube::PowerCubePanTilt::open_serial(&path, config, clock)
            .map_err(|e| device("pan-tilt")(format!("{}: {e}", p.port.display())))?;
        Ok(Arc::new(head))
    }
    #[cfg(not(feature = "powercube"))]
    {
        let _ = (p, clock);
        Err(HardwareError::NotBuilt {
            device: "pan-tilt",
            feature: "powercube",
        })
    }
}

/// The PowerCube settings of a `pan_tilt:` section.
#[cfg(feature = "powercube")]
pub fn powercube_config(
    p: &crate::robot_description::PanTiltDescription,
) -> Result<rosie_powercube::PowerCubeConfig, String> {
    use rosie_powercube::ModuleId;
    let mut config = rosie_powercube::PowerCubeConfig::default();
    let id = |v: u8, what: &str| ModuleId::new(v).map_err(|e| format!("pan_tilt.{what}: {e}"));
    if let Some(m) = p.pan_module {
        config.pan.module = id(m, "pan_module")?;
    }
    if let Some(m) = p.tilt_module {
        config.tilt.module = id(m, "tilt_module")?;
    }
    if let Some(t) = p.answer_timeout {
        config.answer_timeout = t;
    }
    config.validate().map_err(|e| e.to_string())?;
    Ok(config)
}

/// Opens the hand link the description names.
pub fn hand(
    desc: &RobotDescription,
    clock: Arc<dyn Clock>,
) -> Result<Arc<dyn Hand>, HardwareError> {
    let Some(h) = &desc.hand else {
        return Err(HardwareError::Missing("hand"));
    };
    #[cfg(feature = "hand-link")]
    {
        let config = hand_config(h).map_err(device("hand"))?;
        let hand = rosie_hand_link::UdpHand::open(config, clock)
            .map_err(|e| device("hand")(e.to_string()))?;
        Ok(Arc::new(hand))
    }
    #[cfg(not(feature = "hand-link"))]
    {
        let _ = (h, clock);
        Err(HardwareError::NotBuilt {
            device: "hand",
            feature: "hand-link",
        })
    }
}

/// The link settings of a `hand:` section.
#[cfg(feature = "hand-link")]
pub fn hand_config(
    h: &crate::robot_description::HandDescription,
) -> Result<rosie_hand_link::UdpHandConfig, String> {
    let mut config = rosie_hand_link::UdpHandConfig::new(h.controller);
    if let Some(b) = h.bind {
        config.bind = b;
    }
    if let Some(s) = h.staleness {
        config.staleness = s;
    }
    config.check().map_err(|e| e.to_string())?;
    Ok(config)
}

/// Brings the whole robot up: camera, head, hand, then the arm and its loop.
pub fn connect(desc: &RobotDescription, sources: Sources) -> Result<Hardware, HardwareError> {
    let Sources {
        clock,
        compute,
        model,
        camera: camera_override,
        arm_socket,
        log,
    } = sources;
    let camera = match camera_override {
        Some(c) => c,
        None => camera(desc, clock.clone())?,
    };
    let pan_tilt = pan_tilt(desc, clock.clone())?;
    let hand = hand(desc, clock.clone())?;
    let Some(arm) = &desc.arm else {
        return Err(HardwareError::Missing("arm"));
    };
    #[cfg(feature = "fri")]
    if arm.controller.is_none() {
        return Err(device("arm")(
            "name the controller: `arm.controller: HOST:PORT` (without it the first host to send \
             a measurement would be taken for the KRC)"
                .into(),
        ));
    }
    #[cfg(not(feature = "fri"))]
    {
        let _ = (arm, arm_socket, compute, model, log, camera, pan_tilt, hand);
        Err(HardwareError::NotBuilt {
            device: "arm",
            feature: "fri",
        })
    }
    #[cfg(feature = "fri")]
    {
        let (handle, mut driver) = motion_loop(model.arm.clone(), MotionConfig::for_robot(&model))
            .map_err(|e| device("arm")(e.to_string()))?;
        let robot_log = log.map(|channels| {
            driver.record_to(channels.arm);
            channels.robot
        });
        let socket = match arm_socket {
            Some(s) => s,
            None => rosie_fri::FriArm::bind(arm).map_err(|e| device("arm")(e.to_string()))?,
        };
        let fri =
            rosie_fri::FriArm::connect_on(socket, arm.clone(), model.arm.clone(), clock.clone())
                .map_err(|e| device("arm")(e.to_string()))?;
        let link = fri.link();
        let arm_loop = spawn_arm_loop(
            fri,
            Some(hand.clone()),
            driver,
            LoopConfig {
                name: "fri-loop".into(),
                ..LoopConfig::default()
            },
        )
        .map_err(|e| device("arm")(e.to_string()))?;
        let robot = Robot {
            arm: ArmMotion::new(handle),
            hand,
            pan_tilt,
            camera,
            model,
            clock,
            compute,
            log: robot_log,
        };
        Ok(Hardware {
            robot: Arc::new(robot),
            arm_loop,
            link,
        })
    }
}
