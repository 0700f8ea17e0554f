//! The measurement datagram the robot controller sends every cycle: 916 bytes, id 0x2006.
//!
//! Every field of FRI 1.x's `tFriMsrData` is decoded and encoded, not only the ones this
//! executive uses: the simulated controller peer sends the same bytes a KRC would, and a
//! recorded datagram can be inspected whole. Offsets are hardware.md's table.

use crate::error::DecodeError;
use crate::header::Header;
use crate::krl::KrlData;
use crate::modes::{ControlMode, FriState, Quality};
use crate::wire::{f32_at, f32s_at, put_f32, put_f32s, put_u16, put_u32, u16_at, u32_at};

/// Size of a measurement datagram (bytes).
pub const MEASUREMENT_SIZE: usize = 916;
/// `datagramId` of a measurement.
pub const MEASUREMENT_ID: u16 = 0x2006;

/// `intf`: the interface's time, state, link quality and statistics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interface {
    /// `timestamp` (s), the controller's clock.
    pub timestamp: f32,
    /// `state`: monitor or command mode.
    pub state: FriState,
    /// `quality` of the link as the controller rates it.
    pub quality: Quality,
    /// `desiredMsrSampleTime` (s): the measurement period (0.002 at 500 Hz).
    pub desired_msr_sample_time: f32,
    /// `desiredCmdSampleTime` (s): the command period.
    pub desired_cmd_sample_time: f32,
    /// `safetyLimits`: the factor the controller scales its velocity and acceleration checks by.
    pub safety_limits: f32,
    /// `stat.answerRate`: share of measurements answered.
    pub answer_rate: f32,
    /// `stat.latency` (s).
    pub latency: f32,
    /// `stat.jitter` (s).
    pub jitter: f32,
    /// `stat.missRate`: share of measurements not answered in time.
    pub miss_rate: f32,
    /// `stat.missCounter`: measurements not answered since FRI was opened.
    pub miss_counter: u32,
}

/// `robot`: drives, control mode, faults, temperatures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Robot {
    /// `power`: one bit per joint whose drive is on; all on is 0x7f.
    pub power: u16,
    /// `control`: the active control strategy.
    pub control: ControlMode,
    /// `error` flags.
    pub error: u16,
    /// `warning` flags.
    pub warning: u16,
    /// `temperature[7]` (°C).
    pub temperature: [f32; 7],
}

impl Robot {
    /// All seven drives on (`power == 0x7f`).
    pub fn drives_on(&self) -> bool {
        self.power & 0x7f == 0x7f
    }
}

/// One measurement datagram, every field.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// The header (`datagramId` 0x2006, `packetSize` 916 when encoded).
    pub header: Header,
    /// The KRL program's data.
    pub krl: KrlData,
    /// The interface block.
    pub intf: Interface,
    /// The robot block.
    pub robot: Robot,
    /// `msrJntPos[7]` (rad): measured joint positions.
    pub msr_jnt_pos: [f32; 7],
    /// `msrCartPos[12]`: the measured TCP frame, 3x4 row-major.
    pub msr_cart_pos: [f32; 12],
    /// `cmdJntPos[7]` (rad): the KRL program's commanded position.
    pub cmd_jnt_pos: [f32; 7],
    /// `cmdJntPosFriOffset[7]` (rad): what the remote adds to it.
    pub cmd_jnt_pos_fri_offset: [f32; 7],
    /// `cmdCartPos[12]`.
    pub cmd_cart_pos: [f32; 12],
    /// `cmdCartPosFriOffset[12]`.
    pub cmd_cart_pos_fri_offset: [f32; 12],
    /// `msrJntTrq[7]` (Nm): the joint torque sensors.
    pub msr_jnt_trq: [f32; 7],
    /// `estExtJntTrq[7]` (Nm): the estimated external joint torques.
    pub est_ext_jnt_trq: [f32; 7],
    /// `estExtTcpFT[6]`: Fx Fy Fz Tz Ty Tx at the TCP.
    pub est_ext_tcp_ft: [f32; 6],
    /// `jacobian[42]`: 6x7 row-major, rows X Y Z RZ RY RX.
    pub jacobian: [f32; 42],
    /// `massMatrix[49]`: 7x7.
    pub mass_matrix: [f32; 49],
    /// `gravity[7]` (Nm).
    pub gravity: [f32; 7],
}

impl Measurement {
    /// Decodes a datagram as received: exactly 916 bytes, `packetSize` 916, id 0x2006, and
    /// defined values in the enumerated fields.
    pub fn decode(bytes: &[u8]) -> Result<Self, DecodeError> {
        let b: &[u8; MEASUREMENT_SIZE] = bytes.try_into().map_err(|_| DecodeError::Length {
            datagram: "measurement",
            found: bytes.len(),
            expected: MEASUREMENT_SIZE,
        })?;
        let header = Header::checked(b, "measurement", MEASUREMENT_ID)?;
        Ok(Self {
            header,
            krl: KrlData::read(b),
            intf: Interface {
                timestamp: f32_at(b, 140),
                state: FriState::from_wire(u16_at(b, 144))?,
                quality: Quality::from_wire(u16_at(b, 146))?,
                desired_msr_sample_time: f32_at(b, 148),
                desired_cmd_sample_time: f32_at(b, 152),
                safety_limits: f32_at(b, 156),
                answer_rate: f32_at(b, 160),
                latency: f32_at(b, 164),
                jitter: f32_at(b, 168),
                miss_rate: f32_at(b, 172),
                miss_counter: u32_at(b, 176),
            },
            robot: Robot {
                power: u16_at(b, 180),
                control: ControlMode::from_wire(u16_at(b, 182))?,
                error: u16_at(b, 184),
                warning: u16_at(b, 186),
                temperature: f32s_at(b, 188),
            },
            msr_jnt_pos: f32s_at(b, 216),
            msr_cart_pos: f32s_at(b, 244),
            cmd_jnt_pos: f32s_at(b, 292),
            cmd_jnt_pos_fri_offset: f32s_at(b, 320),
            cmd_cart_pos: f32s_at(b, 348),
            cmd_cart_pos_fri_offset: f32s_at(b, 396),
            msr_jnt_trq: f32s_at(b, 444),
            est_ext_jnt_trq: f32s_at(b, 472),
            est_ext_tcp_ft: f32s_at(b, 500),
            jacobian: f32s_at(b, 524),
            mass_matrix: f32s_at(b, 692),
            gravity: f32s_at(b, 888),
        })
    }

    /// The 916 bytes, with `packetSize` and `datagramId` set whatever the header held.
    pub fn encode(&self) -> [u8; MEASUREMENT_SIZE] {
        let mut b = [0u8; MEASUREMENT_SIZE];
        Header {
            packet_size: MEASUREMENT_SIZE as u16,
            datagram_id: MEASUREMENT_ID,
            ..self.header
        }
        .write(&mut b);
        self.krl.write(&mut b);
        let i = &self.intf;
        put_f32(&mut b, 140, i.timestamp);
        put_u16(&mut b, 144, i.state.to_wire());
        put_u16(&mut b, 146, i.quality.to_wire());
        put_f32s(
            &mut b,
            148,
            &[
                i.desired_msr_sample_time,
                i.desired_cmd_sample_time,
                i.safety_limits,
                i.answer_rate,
                i.latency,
                i.jitter,
                i.miss_rate,
            ],
        );
        put_u32(&mut b, 176, i.miss_counter);
        let r = &self.robot;
        put_u16(&mut b, 180, r.power);
        put_u16(&mut b, 182, r.control.to_wire());
        put_u16(&mut b, 184, r.error);
        put_u16(&mut b, 186, r.warning);
        put_f32s(&mut b, 188, &r.temperature);
        put_f32s(&mut b, 216, &self.msr_jnt_pos);
        put_f32s(&mut b, 244, &self.msr_cart_pos);
        put_f32s(&mut b, 292, &self.cmd_jnt_pos);
        put_f32s(&mut b, 320, &self.cmd_jnt_pos_fri_offset);
        put_f32s(&mut b, 348, &self.cmd_cart_pos);
        put_f32s(&mut b, 396, &self.cmd_cart_pos_fri_offset);
        put_f32s(&mut b, 444, &self.msr_jnt_trq);
        put_f32s(&mut b, 472, &self.est_ext_jnt_trq);
        put_f32s(&mut b, 500, &self.est_ext_tcp_ft);
        put_f32s(&mut b, 524, &self.jacobian);
        put_f32s(&mut b, 692, &self.mass_matrix);
        put_f32s(&mut b, 888, &self.gravity);
        b
    }

    /// Why the values cannot be used although the datagram decoded: a non-finite joint
    /// position or torque, or a `safetyLimits` factor outside (0, 1].
    pub fn implausible(&self) -> Option<String> {
        for (name, values) in [
            ("msrJntPos", &self.msr_jnt_pos),
            ("cmdJntPos", &self.cmd_jnt_pos),
            ("cmdJntPosFriOffset", &self.cmd_jnt_pos_fri_offset),
            ("msrJntTrq", &self.msr_jnt_trq),
            ("estExtJntTrq", &self.est_ext_jnt_trq),
        ] {
            if let Some(j) = values.iter().position(|v| !v.is_finite()) {
                return Some(format!("measurement {name}[{j}] is {}", values[j]));
            }
        }
        let f = self.intf.safety_limits;
        if !(f > 0.0 && f <= 1.0) {
            return Some(format!("measurement safetyLimits {f} is outside (0, 1]"));
        }
        None
    }

    /// The position the controller is commanded to: `cmdJntPos + cmdJntPosFriOffset`, what the
    /// remote mirrors outside command mode.
    pub fn commanded_position(&self) -> [f32; 7] {
        std::array::from_fn(|j| self.cmd_jnt_pos[j] + self.cmd_jnt_pos_fri_offset[j])
    }

    /// A measurement with every number zero, in monitor mode: the starting point of a peer's
    /// datagram and of tests.
    pub fn zeroed() -> Self {
        Self {
            header: Header::default(),
            krl: KrlData::default(),
            intf: Interface {
                timestamp: 0.0,
                state: FriState::Monitor,
                quality: Quality::Perfect,
                desired_msr_sample_time: 0.002,
                desired_cmd_sample_time: 0.002,
                safety_limits: 1.0,
                answer_rate: 1.0,
                latency: 0.0,
                jitter: 0.0,
                miss_rate: 0.0,
                miss_counter: 0,
            },
            robot: Robot {
                power: 0x7f,
                control: ControlMode::JointImpedance,
                error: 0,
                warning: 0,
                temperature: [0.0; 7],
            },
            msr_jnt_pos: [0.0; 7],
            msr_cart_pos: [0.0; 12],
            cmd_jnt_pos: [0.0; 7],
            cmd_jnt_pos_fri_offset: [0.0; 7],
            cmd_cart_pos: [0.0; 12],
            cmd_cart_pos_fri_offset: [0.0; 12],
            msr_jnt_trq: [0.0; 7],
            est_ext_jnt_trq: [0.0; 7],
            est_ext_tcp_ft: [0.0; 6],
            jacobian: [0.0; 42],
            mass_matrix: [0.0; 49],
            gravity: [0.0; 7],
        }
    }
}
