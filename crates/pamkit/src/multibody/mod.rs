//! Rigid multibody dynamics in screw-theory form (thesis §4.4, Lynch & Park ch. 8).
//!
//! Every algorithm is `algo(&Model, &mut Workspace, ...)`: the model is immutable,
//! results land in the preallocated [`Workspace`], and nothing allocates.

pub mod contact;
pub mod crba;
pub mod forward;
pub mod friction;
pub mod kinematics;
pub mod model;
pub mod rnea;
pub mod stance;
pub mod workspace;

pub use contact::*;
pub use crba::*;
pub use forward::*;
pub use friction::*;
pub use kinematics::*;
pub use model::*;
pub use rnea::*;
pub use stance::*;
pub use workspace::*;
