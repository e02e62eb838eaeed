//! Fuzz target: the 2-DOF arm file (Arm2Dof::from_toml_str). No panic; errors name the file; accepted values are finite.

#![no_main]

#[path = "check.rs"]
mod check;

use libfuzzer_sys::fuzz_target;
use pamkit::calib::arm::Arm2Dof;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let name = "fuzz/arm_2dof.toml";
    match Arm2Dof::from_toml_str(text, name) {
        Err(e) => check::names(&e, name),
        Ok(a) => check::finite(&a),
    }
});
