//! Fuzz target: the study file (StudyFile::parse with the thesis set-up). No panic; errors name the file; accepted values are finite.

#![no_main]

#[path = "check.rs"]
mod check;

use libfuzzer_sys::fuzz_target;
use pamkit::design::StudySetup;
use pamkit::design::studies::study_file::StudyFile;
use pamkit::model::Robot;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    static SETUP: std::sync::OnceLock<StudySetup> = std::sync::OnceLock::new();
    let setup = SETUP.get_or_init(|| StudySetup::thesis(&Robot::jumping_robot().expect("the built-in robot")));
    let name = "fuzz/study.toml";
    match StudyFile::parse(text, name, setup) {
        Err(e) => check::names(&e, name),
        Ok(f) => check::finite(&f),
    }
});
