//! `robot.yaml`: the real robot, device by device, as `--robot` and `rosie check-hardware` read
//! it.
//!
//! ```yaml
//! arm:                       # KUKA LWR-4 over FRI 1.x
//!   bind: 0.0.0.0:49938      # where the controller's measurements arrive
//!   controller: 192.168.0.20:49937   # the KRC (check-hardware: optional, it says who sent)
//!   silence_timeout: 100ms
//! hand:                      # DLR-HIT hand controller over UDP (rosie's own layout)
//!   controller: 192.168.0.30:50020
//! pan_tilt:                  # PW-070: two PowerCube modules on RS-232
//!   port: /dev/ttyS0
//!   pan_module: 12
//!   tilt_module: 11
//! camera:                    # SR4000 through libmesasr
//!   address: 192.168.1.42    # or usb:0x4000002f
//! ```
//!
//! Each section is optional for `check-hardware` (it checks what is named) and required for a
//! mission. Durations are written as `100ms`, `2s`. Unknown keys are errors, with the line, so a
//! misspelt setting is never silently a default.

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::time::Duration;

use serde::Deserialize;

/// The robot's devices.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RobotDescription {
    /// The arm (FRI settings, as `rosie_fri::FriConfig` spells them).
    #[cfg(feature = "fri")]
    pub arm: Option<rosie_fri::FriConfig>,
    /// The arm, in a build without FRI: kept so the file still reads.
    #[cfg(not(feature = "fri"))]
    pub arm: Option<serde_json::Value>,
    /// The hand link.
    pub hand: Option<HandDescription>,
    /// The pan-tilt head.
    pub pan_tilt: Option<PanTiltDescription>,
    /// The camera.
    pub camera: Option<CameraDescription>,
}

/// `hand:`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandDescription {
    /// The hand controller's address.
    pub controller: SocketAddr,
    /// Local address (default: any, a free port).
    pub bind: Option<SocketAddr>,
    /// How long the latest reading stays good.
    #[serde(default, with = "humantime_serde")]
    pub staleness: Option<Duration>,
}

/// `pan_tilt:`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PanTiltDescription {
    /// The serial port the modules are on.
    pub port: PathBuf,
    /// The pan module's bus id (default 12).
    pub pan_module: Option<u8>,
    /// The tilt module's bus id (default 11).
    pub tilt_module: Option<u8>,
    /// How long a module may take to answer.
    #[serde(default, with = "humantime_serde")]
    pub answer_timeout: Option<Duration>,
}

/// `camera:`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraDescription {
    /// IP address, or `usb:<serial>`.
    pub address: String,
    /// Path of libmesasr (default: `libmesasr.so` on the loader path).
    pub library: Option<PathBuf>,
    /// How long a frame may take (default 1 s).
    #[serde(default, with = "humantime_serde")]
    pub timeout: Option<Duration>,
    /// Pixels below this confidence (0-1) are dropped (default 0: keep all).
    pub min_confidence: Option<f32>,
}

/// Why a robot file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum DescriptionError {
    /// The file could not be read or parsed.
    #[error("{file}:{line}:{column}: {message}")]
    Syntax {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong.
        message: String,
    },
}

impl RobotDescription {
    /// Reads and checks `path`.
    pub fn load(path: &Path) -> Result<Self, DescriptionError> {
        let file = path.display().to_string();
        let limit = rosie_yaml::Limits::default().max_file_bytes;
        let text = rosie_yaml::read_file(path, limit).map_err(|e| DescriptionError::Syntax {
            file: file.clone(),
            line: 1,
            column: 1,
            message: e.to_string(),
        })?;
        Self::parse(&text, &file)
    }

    /// Parses `text` (named `file` in errors).
    pub fn parse(text: &str, file: &str) -> Result<Self, DescriptionError> {
        let d: Self = rosie_yaml::from_str(text, &rosie_yaml::Limits::default()).map_err(|e| {
            DescriptionError::Syntax {
                file: file.to_string(),
                line: e.line as usize,
                column: e.column as usize,
                message: e.message,
            }
        })?;
        #[cfg(feature = "fri")]
        if let Some(arm) = &d.arm
            && let Err(message) = arm.check()
        {
            return Err(DescriptionError::Syntax {
                file: file.to_string(),
                line: 1,
                column: 1,
                message: format!("arm: {message}"),
            });
        }
        Ok(d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ROBOT: &str = "arm:\n  bind: 0.0.0.0:49938\n  silence_timeout: 100ms\n\
        hand:\n  controller: 192.168.0.30:50020\n\
        pan_tilt:\n  port: /dev/ttyS0\n  pan_module: 12\n\
        camera:\n  address: 192.168.1.42\n  timeout: 1s\n";

    #[test]
    fn the_documented_example_reads() {
        let d = RobotDescription::parse(ROBOT, "robot.yaml").unwrap();
        assert_eq!(d.pan_tilt.unwrap().pan_module, Some(12));
        assert_eq!(d.camera.unwrap().timeout, Some(Duration::from_secs(1)));
        #[cfg(feature = "fri")]
        assert_eq!(d.arm.unwrap().silence_timeout, Duration::from_millis(100));
    }

    #[test]
    fn a_bad_value_is_named_with_its_line() {
        let e = RobotDescription::parse("hand:\n  controller: nowhere\n", "r.yaml").unwrap_err();
        assert!(e.to_string().starts_with("r.yaml:2:"), "{e}");
        #[cfg(feature = "fri")]
        {
            let e =
                RobotDescription::parse("arm:\n  max_lost_in_a_row: 0\n", "r.yaml").unwrap_err();
            assert!(e.to_string().contains("max_lost_in_a_row"), "{e}");
        }
    }

    proptest::proptest! {
        /// What a user types: any robot.yaml with characters replaced, cut or repeated is read
        /// or refused, never a panic.
        #[test]
        fn mutated_descriptions_never_panic(
            at in 0usize..ROBOT.len(),
            with in proptest::char::any(),
            cut in 0usize..ROBOT.len(),
            repeat in 0usize..40,
        ) {
            let mut text: String = ROBOT.chars().take(at).collect();
            text.push(with);
            text.extend(ROBOT.chars().skip(at + 1));
            let _ = RobotDescription::parse(&text, "fuzz.yaml");
            let _ = RobotDescription::parse(&ROBOT[..ROBOT.floor_char_boundary(cut)], "fuzz.yaml");
            let _ = RobotDescription::parse(&ROBOT.repeat(repeat), "fuzz.yaml");
        }
    }
}
