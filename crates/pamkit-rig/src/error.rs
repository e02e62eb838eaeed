//! What can go wrong between the host and the controller, in words a user can act on.

use pamkit_wire::{FaultReason, NackReason};

/// A run that could not start or did not finish.
#[derive(Debug, thiserror::Error)]
pub enum RigError {
    /// Reading or writing the port failed.
    #[error("{port}: {source}")]
    Io {
        /// The port.
        port: String,
        /// What failed.
        #[source]
        source: std::io::Error,
    },
    /// The controller did not answer in time.
    #[error("{port}: no reply to {what} within {ms} ms (is the controller connected and running pamkit firmware?)")]
    NoReply {
        /// The port.
        port: String,
        /// The request.
        what: &'static str,
        /// How long the host waited, ms.
        ms: u64,
    },
    /// The controller refused a request.
    #[error("the controller refused {what}: {}", describe_nack(reason))]
    Refused {
        /// The request.
        what: &'static str,
        /// Why.
        reason: NackReason,
    },
    /// The controller drives fewer valves than the robot has muscles.
    #[error("the controller drives {have} valve channel(s), the robot has {need} muscles")]
    Channels {
        /// Muscles of the robot.
        need: usize,
        /// Valve channels of the controller.
        have: usize,
    },
    /// The schedule cannot be sent.
    #[error("schedule: {0}")]
    Schedule(String),
    /// The controller sent something this protocol does not allow.
    #[error("protocol: {0}")]
    Protocol(String),
    /// The controller stopped the run.
    #[error("the controller vented every muscle: {}", describe_fault(reason))]
    Fault {
        /// Why.
        reason: FaultReason,
    },
}

/// A refusal in words.
pub fn describe_nack(reason: &NackReason) -> String {
    match *reason {
        NackReason::Version { supported } => {
            format!(
                "protocol version mismatch: the controller speaks version {supported}, this host {}",
                pamkit_wire::PROTOCOL_VERSION
            )
        }
        NackReason::State => "not allowed in the controller's current state (idle → uploaded → armed → running)".into(),
        NackReason::TooManyEvents { max } => format!("the schedule has more events than the controller stores ({max})"),
        NackReason::Chunk { expected } => {
            format!("schedule chunk out of order (the controller expected event {expected} next)")
        }
        NackReason::Incomplete { received } => {
            format!("the schedule is incomplete: the controller received {received} events")
        }
        NackReason::Crc { computed } => {
            format!("the schedule's CRC-32 does not match (the controller computed {computed:#010x}): corrupted upload")
        }
        NackReason::NotMonotone { index } => format!("event {index} is earlier than the one before it"),
        NackReason::TooLong { max_us } => {
            format!("the schedule runs past the controller's limit of {} ms", max_us / 1000)
        }
        NackReason::UnknownChannel { index, channel } => {
            format!("event {index} names valve channel {channel}, which the controller does not drive")
        }
        NackReason::SampleRate { max_hz } => format!("the sampling rate must be 1 to {max_hz} Hz"),
        NackReason::Empty => "the schedule is empty".into(),
        NackReason::Delay { max_us } => format!(
            "the fire delay is longer than the controller allows ({} ms)",
            max_us / 1000
        ),
        NackReason::Unexpected => "the message is one the controller sends, not one it takes".into(),
        NackReason::Corrupt => "a frame arrived corrupted (CRC or framing); the host resends".into(),
    }
}

/// A fault in words.
pub fn describe_fault(reason: &FaultReason) -> String {
    match *reason {
        FaultReason::HeartbeatLost => format!(
            "no heartbeat from the host for {} ms",
            pamkit_wire::HEARTBEAT_TIMEOUT_US / 1000
        ),
        FaultReason::OverPressure { sensor, pressure_pa } => format!(
            "sensor {sensor} read {:.1} kPa (gauge), above the controller's limit",
            f64::from(pressure_pa) * 1e-3
        ),
        FaultReason::Aborted => "aborted by the host".into(),
    }
}
