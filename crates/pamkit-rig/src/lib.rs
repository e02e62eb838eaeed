//! Running a plan on the real robot (thesis §5.2, with the schedule on the microcontroller's
//! own timer): the host's side of the valve-controller protocol, the pressure log it records,
//! and an emulator that plays the controller with the pamkit simulator as its plant.

#![forbid(unsafe_code)]
#![deny(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

pub mod channels;
pub mod emulator;
pub mod error;
pub mod filter;
pub mod host;
pub mod plant;
pub mod record;

pub use channels::{ChannelMap, schedule_events};
pub use error::{RigError, describe_fault, describe_nack};
pub use host::{ControllerInfo, LinkStats, Progress, Session};
pub use record::{RunRecord, RunStatus, Switch};
