//! The analyses at one assembled pose on the model's parts (model, graph, layout, the
//! pose's linear model): the assembly margin t*, the minimum assembly energy E* with the
//! closure wrenches and link stresses, the certified maximum pose errors, each pose's
//! statuses, the several end effectors and the worst robot of a geometric-error box.
//!
//! This layer sits below the sweep, which runs it at every grid pose, and below the
//! `analysis` facade, which gives the same calls on a `Robot` and a `Pose` (the facade is
//! the path to use; `analysis::parts` and the others re-export these modules).

pub mod cache;
pub mod effectors;
pub mod parts;
pub mod status;
pub mod worst;
pub mod wrench;
