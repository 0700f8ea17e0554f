//! How a [`UdpHand`](crate::UdpHand) reaches its controller. Plain data with defaults that suit
//! a controller streaming at 500 Hz on a local network, so a robot configuration names only the
//! controller's address.

use std::net::{IpAddr, Ipv4Addr, Ipv6Addr, SocketAddr};
use std::time::Duration;

use rosie_drivers::HandLimits;

use crate::link_error::LinkError;

/// The configuration of a [`UdpHand`](crate::UdpHand).
#[derive(Debug, Clone, PartialEq)]
pub struct UdpHandConfig {
    /// Where the hand controller receives commands (and sends state datagrams from: datagrams
    /// from any other address are counted as foreign and ignored).
    pub controller: SocketAddr,
    /// The local address to bind; port 0 picks a free one.
    pub bind: SocketAddr,
    /// How long (wall time) the latest reading stays good: with no state datagram for longer,
    /// `state()` and `move_to` fail. 100 ms by default: fifty missed datagrams at 500 Hz.
    pub staleness: Duration,
    /// The hand's limits, which commands are validated against before they are sent.
    pub limits: HandLimits,
    /// How long (wall time) a command may go unacknowledged before it is sent again (UDP loses
    /// datagrams), and how often a ping is sent while no readings come. 20 ms by default: ten
    /// controller cycles, well above a local round trip.
    pub resend_interval: Duration,
}

impl UdpHandConfig {
    /// The default [`UdpHandConfig::staleness`].
    pub const DEFAULT_STALENESS: Duration = Duration::from_millis(100);
    /// The default [`UdpHandConfig::resend_interval`].
    pub const DEFAULT_RESEND_INTERVAL: Duration = Duration::from_millis(20);

    /// The defaults for a controller at `controller`: any local address of the same family and
    /// a free port, the DLR-HIT hand's limits.
    pub fn new(controller: SocketAddr) -> Self {
        let any: IpAddr = match controller {
            SocketAddr::V4(_) => Ipv4Addr::UNSPECIFIED.into(),
            SocketAddr::V6(_) => Ipv6Addr::UNSPECIFIED.into(),
        };
        Self {
            controller,
            bind: SocketAddr::new(any, 0),
            staleness: Self::DEFAULT_STALENESS,
            limits: HandLimits::default(),
            resend_interval: Self::DEFAULT_RESEND_INTERVAL,
        }
    }

    /// Whether the intervals can work: both must be non-zero.
    pub fn check(&self) -> Result<(), LinkError> {
        for (name, d) in [
            ("staleness", self.staleness),
            ("resend interval", self.resend_interval),
        ] {
            if d.is_zero() {
                return Err(LinkError::Config {
                    reason: format!("{name} is zero"),
                });
            }
        }
        Ok(())
    }
}
