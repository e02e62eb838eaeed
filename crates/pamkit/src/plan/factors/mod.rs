//! Planner factors built on the [`super::graph`] core (thesis §5.1.2–5.1.4).

pub mod rigid;
