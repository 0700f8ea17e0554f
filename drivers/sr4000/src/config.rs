//! What the robot's configuration says about the camera: where the vendor library is, how the
//! camera is reached, and the acquisition settings to apply when it is opened.
//!
//! The settings are the libMesaSR ones, kept in the library's own units (an integration-time
//! register value, an amplitude threshold in amplitude counts, the `ModulationFrq` enum) so that
//! what a robotics engineer reads in the MESA manual is what they write here; each type says how
//! its value maps to the C call. Everything optional that is `None` leaves the camera's own
//! (flash-stored) setting alone, because each SR4000 is calibrated for one modulation frequency
//! and a setting the operator did not ask for should not be changed behind their back.

use std::fmt;
use std::ops::BitOr;
use std::path::PathBuf;
use std::str::FromStr;
use std::time::Duration;

use crate::error::Sr4000Error;

/// The file name the dynamic loader searches for when no `library:` is configured; the MESA
/// Linux driver package installs it in `/usr/lib`.
pub const DEFAULT_LIBRARY: &str = "libmesasr.so";

/// How the camera is reached: the two `SR_Open*` calls of libMesaSR.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Address {
    /// `SR_OpenETH(&cam, ip)`: the camera's IP address as a dotted string, e.g. `192.168.1.42`.
    Ethernet(String),
    /// `SR_OpenUSB(&cam, serial)`: the last 8 hex digits of the printed serial number (e.g.
    /// `0x4000002f` for SN 00-00-40-00-00-2F); 0 opens the first camera found.
    Usb(u32),
}

impl FromStr for Address {
    type Err = Sr4000Error;

    /// `usb:0x4000002f` (or `usb:` with a decimal serial, `usb:0` for the first camera) selects
    /// USB; anything else is an Ethernet address handed to `SR_OpenETH` as written.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let s = s.trim();
        let invalid = |reason: &str| Sr4000Error::InvalidConfig {
            field: "address",
            reason: format!("{s:?}: {reason}"),
        };
        if let Some(serial) = s.strip_prefix("usb:") {
            let serial = serial.trim();
            let parsed = match serial
                .strip_prefix("0x")
                .or_else(|| serial.strip_prefix("0X"))
            {
                Some(hex) => u32::from_str_radix(hex, 16),
                None => serial.parse::<u32>(),
            };
            return parsed
                .map(Address::Usb)
                .map_err(|_| invalid("a USB serial is a 32-bit number, e.g. usb:0x4000002f"));
        }
        if s.is_empty() {
            return Err(invalid("empty address"));
        }
        if s.contains('\0') {
            return Err(invalid("an address cannot contain a NUL byte"));
        }
        Ok(Address::Ethernet(s.to_owned()))
    }
}

impl fmt::Display for Address {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Address::Ethernet(ip) => f.write_str(ip),
            Address::Usb(serial) => write!(f, "usb:{serial:#010x}"),
        }
    }
}

/// The `SR_SetMode` flags (`enum AcquireMode` in definesSR.h), OR-ed together.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct AcquireMode(pub i32);

impl AcquireMode {
    /// `AM_COR_FIX_PTRN`: fixed-pattern-noise correction; the header says it should always be on.
    pub const COR_FIX_PTRN: AcquireMode = AcquireMode(0x01);
    /// `AM_MEDIAN`: 3x3 median filter.
    pub const MEDIAN: AcquireMode = AcquireMode(0x04);
    /// `AM_CONV_GRAY`: amplitude multiplied by the squared distance (looks like a grey image).
    pub const CONV_GRAY: AcquireMode = AcquireMode(0x10);
    /// `AM_CONF_MAP`: compute the confidence map (image 2). The backend always adds it, because
    /// a [`RangeFrame`](rosie_drivers::RangeFrame) needs the confidence of every pixel.
    pub const CONF_MAP: AcquireMode = AcquireMode(0x100);
    /// `AM_SW_TRIGGER`: the light source is on only while a frame is requested.
    pub const SW_TRIGGER: AcquireMode = AcquireMode(0x400);
    /// `AM_DENOISE_ANF`: the 5x5 hardware adaptive neighbourhood filter.
    pub const DENOISE_ANF: AcquireMode = AcquireMode(0x800);
    /// The header's recommended SR4000 mode: `AM_COR_FIX_PTRN | AM_CONV_GRAY | AM_DENOISE_ANF`.
    pub const SR4000_DEFAULT: AcquireMode = AcquireMode(0x01 | 0x10 | 0x800);

    /// Whether every flag of `other` is set in `self`.
    pub fn contains(self, other: AcquireMode) -> bool {
        self.0 & other.0 == other.0
    }
}

impl BitOr for AcquireMode {
    type Output = AcquireMode;

    fn bitor(self, rhs: AcquireMode) -> AcquireMode {
        AcquireMode(self.0 | rhs.0)
    }
}

impl Default for AcquireMode {
    fn default() -> Self {
        AcquireMode::SR4000_DEFAULT
    }
}

/// The modulation frequencies the SR4000 supports (`enum ModulationFrq` in definesSR.h; the
/// discriminant is the C enum value passed to `SR_SetModulationFrequency`). A camera is
/// calibrated for one band (around 30 MHz or around 15 MHz); 29/31 and 14.5/15.5 MHz let two
/// cameras run side by side without interfering.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ModulationFrequency {
    /// `MF_30MHz` (1): 5 m unambiguous range, the common setting.
    Mhz30 = 1,
    /// `MF_15MHz` (6): 10 m.
    Mhz15 = 6,
    /// `MF_29MHz` (8): 5.17 m.
    Mhz29 = 8,
    /// `MF_31MHz` (9): 4.84 m.
    Mhz31 = 9,
    /// `MF_14_5MHz` (10): 10.34 m.
    Mhz14_5 = 10,
    /// `MF_15_5MHz` (11): 9.68 m.
    Mhz15_5 = 11,
}

impl ModulationFrequency {
    /// The value of the C enum.
    pub fn code(self) -> i32 {
        self as i32
    }

    /// The unambiguous range (m) that distance 0xFFFF stands for, as listed in definesSR.h.
    pub fn max_range(self) -> f64 {
        match self {
            ModulationFrequency::Mhz30 => 5.0,
            ModulationFrequency::Mhz15 => 10.0,
            ModulationFrequency::Mhz29 => 5.17,
            ModulationFrequency::Mhz31 => 4.84,
            ModulationFrequency::Mhz14_5 => 10.34,
            ModulationFrequency::Mhz15_5 => 9.68,
        }
    }
}

/// The four arguments of `SR_SetAutoExposure(cam, minIntTime, maxIntTime, percentOverPos,
/// desiredPos)`: the integration time is kept between the two bounds (register values, see
/// [`Sr4000Config::integration_time`]) so that `percent_over_pos` % of the pixels are brighter
/// than `desired_pos` on an 8-bit amplitude histogram.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AutoExposure {
    /// Shortest integration time allowed; 0xFF turns auto exposure off.
    pub min_int_time: u8,
    /// Longest integration time allowed.
    pub max_int_time: u8,
    /// Percentage (0-100) of the pixels that should be above `desired_pos`.
    pub percent_over_pos: u8,
    /// The amplitude (0-255 on the reduced histogram) aimed for.
    pub desired_pos: u8,
}

impl AutoExposure {
    /// The header's recommended values for the SR4000: 1, 150, 5, 70.
    pub const SR4000_RECOMMENDED: AutoExposure = AutoExposure {
        min_int_time: 1,
        max_int_time: 150,
        percent_over_pos: 5,
        desired_pos: 70,
    };
    /// Auto exposure off (`minIntTime = 0xff`), so a fixed integration time holds.
    pub const OFF: AutoExposure = AutoExposure {
        min_int_time: 0xFF,
        max_int_time: 0,
        percent_over_pos: 0,
        desired_pos: 0,
    };
}

/// Everything the backend needs to open and run the camera.
#[derive(Debug, Clone, PartialEq)]
pub struct Sr4000Config {
    /// `library:` the vendor library to load; `None` lets the dynamic loader search its path
    /// for [`DEFAULT_LIBRARY`].
    pub library: Option<PathBuf>,
    /// `address:` how the camera is reached.
    pub address: Address,
    /// `mode:` the `SR_SetMode` flags ([`AcquireMode::CONF_MAP`] is always added).
    pub mode: AcquireMode,
    /// `integration_time:` the register value (0-255): 0.3 ms + value x 0.1 ms on the SR4000.
    pub integration_time: Option<u8>,
    /// `modulation_frequency:` set at open; also sets the frame's `max_range`.
    pub modulation_frequency: Option<ModulationFrequency>,
    /// `amplitude_threshold:` the camera sets the distance of every pixel darker than this to 0
    /// (which the conversion then drops).
    pub amplitude_threshold: Option<u16>,
    /// `auto_exposure:` the auto-exposure parameters (or [`AutoExposure::OFF`]).
    pub auto_exposure: Option<AutoExposure>,
    /// `min_confidence:` pixels whose confidence (0..1) is below this are dropped; 0 keeps all.
    pub min_confidence: f32,
    /// `timeout:` wall-clock time a capture waits for its frame; also handed to the library
    /// (`SR_SetTimeout`) so a lost camera does not block the camera thread for longer.
    pub timeout: Duration,
    /// Wall-clock time allowed for loading the library, opening the camera and applying the
    /// settings, and for closing it on drop.
    pub open_timeout: Duration,
}

impl Sr4000Config {
    /// The defaults for a camera at `address`: library from the loader path, the SR4000 mode,
    /// the camera's own settings, every pixel kept, 1 s capture timeout, 10 s to open.
    pub fn new(address: Address) -> Self {
        Sr4000Config {
            library: None,
            address,
            mode: AcquireMode::SR4000_DEFAULT,
            integration_time: None,
            modulation_frequency: None,
            amplitude_threshold: None,
            auto_exposure: None,
            min_confidence: 0.0,
            timeout: Duration::from_secs(1),
            open_timeout: Duration::from_secs(10),
        }
    }

    /// The mode actually passed to `SR_SetMode`: the configured one plus `AM_CONF_MAP`.
    pub fn effective_mode(&self) -> AcquireMode {
        self.mode | AcquireMode::CONF_MAP
    }

    /// Checks what can be checked without the camera: a confidence threshold in 0..=1, non-zero
    /// timeouts that fit the library's `int` milliseconds.
    pub fn validate(&self) -> Result<(), Sr4000Error> {
        if !(0.0..=1.0).contains(&self.min_confidence) {
            return Err(Sr4000Error::InvalidConfig {
                field: "min_confidence",
                reason: format!("{} is not in 0..=1", self.min_confidence),
            });
        }
        for (field, t) in [
            ("timeout", self.timeout),
            ("open_timeout", self.open_timeout),
        ] {
            if t.is_zero() || i32::try_from(t.as_millis()).is_err() {
                return Err(Sr4000Error::InvalidConfig {
                    field,
                    reason: format!("{t:?} must be between 1 ms and {} ms", i32::MAX),
                });
            }
        }
        if let Address::Ethernet(ip) = &self.address
            && (ip.is_empty() || ip.contains('\0'))
        {
            return Err(Sr4000Error::InvalidConfig {
                field: "address",
                reason: format!("{ip:?} is not an address"),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn addresses_parse_as_ethernet_or_usb() {
        assert_eq!(
            "192.168.1.42".parse::<Address>().ok(),
            Some(Address::Ethernet("192.168.1.42".into()))
        );
        assert_eq!(
            "usb:0x4000002f".parse::<Address>().ok(),
            Some(Address::Usb(0x4000_002f))
        );
        assert_eq!("usb:0".parse::<Address>().ok(), Some(Address::Usb(0)));
        assert!("usb:zz".parse::<Address>().is_err());
        assert!("".parse::<Address>().is_err());
        assert_eq!(Address::Usb(0x4000_002f).to_string(), "usb:0x4000002f");
    }

    #[test]
    fn modes_and_frequencies_have_the_header_values() {
        assert_eq!(AcquireMode::SR4000_DEFAULT.0, 0x811);
        let config = Sr4000Config::new(Address::Usb(0));
        assert_eq!(config.effective_mode().0, 0x911);
        assert!(config.effective_mode().contains(AcquireMode::CONF_MAP));
        assert_eq!(ModulationFrequency::Mhz30.code(), 1);
        assert_eq!(ModulationFrequency::Mhz15.code(), 6);
        assert_eq!(ModulationFrequency::Mhz15_5.code(), 11);
    }

    #[test]
    fn validation_refuses_bad_thresholds_and_timeouts() {
        let mut config = Sr4000Config::new(Address::Usb(0));
        assert!(config.validate().is_ok());
        config.min_confidence = 1.5;
        assert!(config.validate().is_err());
        config.min_confidence = f32::NAN;
        assert!(config.validate().is_err());
        config.min_confidence = 0.5;
        config.timeout = Duration::ZERO;
        assert!(config.validate().is_err());
    }
}
