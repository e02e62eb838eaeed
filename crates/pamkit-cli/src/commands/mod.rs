//! One module per top-level command.

pub mod calib;
pub mod cam;
pub mod camera;
pub mod compare;
pub mod demo;
pub mod design;
pub mod dynamics;
pub mod estimate;
pub mod flow;
pub mod identify;
pub mod inflate;
pub mod model;
pub mod muscle;
pub mod plan;
pub mod plan_land;
pub mod rig;
pub mod run;
pub mod simulate;
pub mod video;
pub mod video_kinematics;
pub mod video_synth;
