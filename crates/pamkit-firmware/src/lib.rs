//! The valve controller's firmware core (thesis §5.2's microcontroller, with the schedule on
//! its own timer instead of a PC timer loop): a board port implements [`Timer`], [`Valves`]
//! and [`Adc`], feeds [`Controller::handle`] every decoded frame and calls
//! [`Controller::poll`] at [`Controller::next_deadline_us`] (or in a loop), and sends what
//! [`Controller::pop_outgoing`] returns.
//!
//! Safety: every muscle is vented at start-up, when heartbeats stop for
//! [`pamkit_wire::HEARTBEAT_TIMEOUT_US`], when a sensor reads above the configured limit, on
//! Abort and when a run ends. A schedule is fired only once armed and valid, and the state
//! machine moves only idle → uploaded → armed → running → done or fault.

#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing,
        clippy::unreachable,
        clippy::todo,
        clippy::unimplemented
    )
)]

#[cfg(test)]
extern crate std;

pub mod controller;
pub mod fir;
pub mod hal;
pub mod outbox;

pub use controller::{Config, Controller, State};
pub use fir::{FIR_CUTOFF_HZ, FIR_TAPS, Fir, lowpass_taps};
pub use hal::{Adc, Timer, Valves};
