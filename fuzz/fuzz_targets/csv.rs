//! Fuzz target: the bench-data CSV (DataTable::parse, then the arm-log reader ArmLog::from_table). No panic; errors name the file; accepted values are finite.

#![no_main]

#[path = "check.rs"]
mod check;

use libfuzzer_sys::fuzz_target;
use pamkit::calib::arm::Arm2Dof;
use pamkit::calib::estimate::ArmLog;
use pamkit::calib::table::DataTable;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let name = "fuzz/bench.csv";
    match DataTable::parse(text, name) {
        Err(e) => check::names(&e, name),
        Ok(t) => {
            check::finite(&t.columns);
            match ArmLog::from_table(&t, &Arm2Dof::thesis()) {
                Err(e) => check::names(&e, name),
                Ok(log) => assert_eq!(log.len(), t.rows()),
            }
        }
    }
});
