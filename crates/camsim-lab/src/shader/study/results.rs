//! Every shader study run once: the rows [`super::report`] writes its tables, figures of
//! error against cost and summary from. The side-by-side figures and error heat maps of each
//! scene are written while its case is in memory.

use super::dof::{
    AccumulationRow, BokehRow, DofCase, GatherRow, accumulation_rows, bokeh_rows, gather_rows,
    study_kernels,
};
use super::motion::{MotionCase, MotionRow, TaaRate, TaaRow, motion_rows, taa_rows};
use super::report::{StudySize, heat, to_f32, write_panels};
use super::scenes::{DOF_SCENES, MOTION_SCENES, load};
use crate::shader::grain::properties::{
    GrainCheckSize, PropertyCheck, boolean_grain_checks, seed_grain_checks,
};
use crate::shader::hash::HashKind;
use crate::shader::hash::quality::BatterySize;
use crate::shader::hash::table::{HashTable, hash_table, parse_dieharder, with_dieharder};
use crate::shader::post::kernel::KernelKind;
use crate::shader::post::{DofMethod, MotionMethod, MotionSettings};
use crate::shader::taa::{History, Jitter, temporal_accumulate};
use std::path::Path;

/// The rows of every study.
#[derive(Debug, Clone)]
pub struct StudyResults {
    /// The GPU hash quality table (dieharder columns filled where reports exist).
    pub hash: HashTable,
    /// The film grain property checks (model and twin rows).
    pub grain: Vec<PropertyCheck>,
    /// Post-process DoF gathers against the oracle, every scene, method and kernel.
    pub gathers: Vec<GatherRow>,
    /// Bokeh shape of one highlight (`highlights` scene).
    pub bokeh: Vec<BokehRow>,
    /// Accumulation DoF against passes (`depth_edge` scene).
    pub accumulation: Vec<AccumulationRow>,
    /// Velocity-buffer motion blur against the exact time integral.
    pub motion: Vec<MotionRow>,
    /// TAA-style hybrid errors against frames.
    pub taa: Vec<TaaRow>,
    /// Fitted TAA convergence rates.
    pub taa_rates: Vec<TaaRate>,
    /// The pass and frame counts the accumulation and TAA studies ran, ascending.
    pub counts: Vec<usize>,
}

/// What a study size means for the DoF and motion studies.
struct Plan {
    downscale: u32,
    counts: Vec<usize>,
    seeds: u32,
}

impl Plan {
    fn of(size: StudySize) -> Self {
        if size == StudySize::Full {
            Self {
                downscale: 1,
                counts: vec![1, 2, 4, 8, 16, 32, 64, 128, 256],
                seeds: 8,
            }
        } else {
            Self {
                downscale: 2,
                counts: vec![1, 2, 4, 8, 16, 32, 64],
                seeds: 4,
            }
        }
    }
}

/// Run every study; `out` holds any dieharder reports (`out/dieharder/<hash>.txt`), `figs` gets
/// the per-scene figures, `data_dir` is the repository's `data/`.
pub fn run_studies(
    out: &Path,
    figs: &Path,
    data_dir: &Path,
    size: StudySize,
    done: &dyn Fn(&str),
) -> Result<StudyResults, String> {
    let plan = Plan::of(size);
    let dof = dof_study(data_dir, figs, &plan)?;
    done("depth of field");
    let motion = motion_study(data_dir, figs, &plan)?;
    done("motion blur");
    let hash = hash_study(out, size);
    done("hash table");
    let grain = grain_study();
    done("grain");
    Ok(StudyResults {
        hash,
        grain,
        gathers: dof.gathers,
        bokeh: dof.bokeh,
        accumulation: dof.accumulation,
        motion: motion.rows,
        taa: motion.taa,
        taa_rates: motion.rates,
        counts: plan.counts,
    })
}

fn hash_study(out: &Path, size: StudySize) -> HashTable {
    let battery = if size == StudySize::Full {
        BatterySize::FULL
    } else {
        BatterySize::REDUCED
    };
    let mut table: HashTable = hash_table(battery, 1e-4, 1);
    let dh_dir = out.join("dieharder");
    let dh: Vec<(String, (u32, u32, u32))> = HashKind::ALL
        .iter()
        .filter_map(|h| {
            std::fs::read_to_string(dh_dir.join(format!("{}.txt", h.name())))
                .ok()
                .map(|t| (h.name().to_owned(), parse_dieharder(&t)))
        })
        .collect();
    with_dieharder(&mut table, &dh);
    table
}

fn grain_study() -> Vec<PropertyCheck> {
    let mut grain = seed_grain_checks(GrainCheckSize::STANDARD);
    grain.extend(boolean_grain_checks(GrainCheckSize::STANDARD));
    grain
}

struct DofResults {
    gathers: Vec<GatherRow>,
    bokeh: Vec<BokehRow>,
    accumulation: Vec<AccumulationRow>,
}

fn dof_study(data_dir: &Path, figs: &Path, plan: &Plan) -> Result<DofResults, String> {
    let kernels = study_kernels();
    let mut r = DofResults {
        gathers: Vec::new(),
        bokeh: Vec::new(),
        accumulation: Vec::new(),
    };
    for name in DOF_SCENES {
        let case = DofCase::new(load(data_dir, name, plan.downscale)?);
        r.gathers.extend(gather_rows(&case, &kernels));
        if name == "highlights" {
            r.bokeh = bokeh_rows(
                &case,
                &[
                    KernelKind::Seed16,
                    KernelKind::Disk16,
                    KernelKind::Poisson(64),
                    KernelKind::Polygon(64),
                ],
            );
        }
        if name == "depth_edge" {
            r.accumulation = accumulation_rows(&case, &plan.counts, plan.seeds);
        }
        dof_figures(figs, name, &case)?;
    }
    Ok(r)
}

/// `dof_<scene>.png` (input | naive seed16 | naive disk16 | depth-aware disk16 | scatter-gather
/// disk16 | exact) and one error heat map per method shown.
fn dof_figures(figs: &Path, name: &str, case: &DofCase) -> Result<(), String> {
    let (w, h) = (case.pinhole.width, case.pinhole.height);
    let mut panels = vec![("input: pinhole frame".to_owned(), case.frame.rgb.clone())];
    for (k, m) in [
        (KernelKind::Seed16, DofMethod::Naive),
        (KernelKind::Disk16, DofMethod::Naive),
        (KernelKind::Disk16, DofMethod::DepthAware),
        (KernelKind::Disk16, DofMethod::ScatterGather),
    ] {
        let (img, _) = case.gather(k, m, 1.0);
        let method = format!("{} {}", m.name(), k.name());
        let file = format!("dof_{name}_{}_{}_error.png", k.name(), m.name());
        let title = format!("Gather DoF on {name}: {method} − exact");
        heat(&figs.join(file), &title, (w, h), &img, &case.truth, 0.25)?;
        panels.push((method, img));
    }
    panels.push(("exact (oracle)".into(), to_f32(&case.truth)));
    let title = format!("Gather DoF on {name}: input, methods, exact");
    write_panels(&figs.join(format!("dof_{name}.png")), &title, w, h, &panels)
}

struct MotionResults {
    rows: Vec<MotionRow>,
    taa: Vec<TaaRow>,
    rates: Vec<TaaRate>,
}

fn motion_study(data_dir: &Path, figs: &Path, plan: &Plan) -> Result<MotionResults, String> {
    let mut r = MotionResults {
        rows: Vec::new(),
        taa: Vec::new(),
        rates: Vec::new(),
    };
    for name in MOTION_SCENES {
        let case = MotionCase::new(load(data_dir, name, plan.downscale)?);
        r.rows.extend(motion_rows(&case, &[5, 9, 15, 31]));
        let (tr, ra) = taa_rows(&case, &plan.counts, 4 * plan.seeds, 8);
        r.taa.extend(tr);
        r.rates.extend(ra);
        motion_figures(figs, name, &case)?;
    }
    Ok(r)
}

/// `motion_<scene>.png` (input | seed | McGuire | TAA 16 frames | exact) and one error heat map
/// per velocity-buffer method shown.
fn motion_figures(figs: &Path, name: &str, case: &MotionCase) -> Result<(), String> {
    let (w, h) = (case.pinhole.width, case.pinhole.height);
    let mut panels = vec![(
        "input: mid-shutter frame".to_owned(),
        case.frame.rgb.clone(),
    )];
    for m in [MotionMethod::Seed, MotionMethod::McGuire] {
        let (img, _) = case.blur(&MotionSettings::new(m));
        let file = format!("motion_{name}_{}_error.png", m.name());
        let title = format!("Velocity-buffer blur on {name}: {} − exact", m.name());
        heat(&figs.join(file), &title, (w, h), &img, &case.truth, 0.25)?;
        panels.push((format!("{} (S = 15)", m.name()), img));
    }
    let taa = temporal_accumulate(&case.scene.layered, Jitter::Golden, History::Uniform, &[16]);
    panels.push(("TAA, 16 frames (golden)".into(), to_f32(&taa[0])));
    panels.push(("exact time integral".into(), to_f32(&case.truth)));
    let title = format!("Motion blur on {name}: input, methods, exact");
    write_panels(
        &figs.join(format!("motion_{name}.png")),
        &title,
        w,
        h,
        &panels,
    )
}
