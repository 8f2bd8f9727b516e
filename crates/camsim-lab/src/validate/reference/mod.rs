//! Checks of the stored reference artefacts that need no Python (`data/mitsuba/`,
//! `validation/coc_table.csv`), all read under a data root (a checkout of this repository):
//!
//! - [`manifest`]: every stored file matches its sha256 in `data/mitsuba/manifest.json`;
//! - [`coc_table`]: the CoC equivalence table re-derived from camsim's optics, with Student-t
//!   tolerances from the measurements' batch spread;
//! - [`render`]: camsim's render of each reference scene against the stored Mitsuba render,
//!   judged per pixel by [`RenderPair`](camsim::oracle::pair::RenderPair).
//!
//! Used by the `mitsuba` group of `camsim validate` and by `tests/mitsuba_*.rs`.

pub mod coc_table;
pub mod manifest;
pub mod render;

pub use coc_table::{
    COC_TABLE, CocRow, FormulaVerdict, coc_formulas_px, critical_t, judge_formula, parse_coc_csv,
    read_coc_table,
};
pub use manifest::{MANIFEST, check_manifest};
pub use render::{
    COMPARE_SEED, COMPARE_SPP, REFERENCE_SCENES, compare_scene_with_reference,
    compare_with_reference,
};
