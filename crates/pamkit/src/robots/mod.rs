//! Robots built into pamkit, embedded so every command runs with no files.

pub mod jumping;
