//! The error studies of `papers/shader-techniques.md`: every technique against exact answers on
//! layered scenes (`data/scenes/shader_*.json`), with RMSE and max error split into edge and
//! interior regions, tables in `validation/shader/`, PNG side-by-sides and error heat maps.

mod cost;
pub mod dof;
pub mod metrics;
pub mod motion;
pub mod plot;
pub mod report;
pub mod results;
pub mod scenes;
mod summary;
