//! `camsim hash`: the GPU hash functions, their quality table, and the byte stream for
//! `dieharder`.
//!
//! ```text
//! camsim hash eval --hash pcg3d --x 10 --y 20 --frame 3      # the float a shader gets
//! camsim hash table --out DIR [--size full|reduced] [--dieharder DIR]
//! camsim hash stream --hash pcg3d [--width-px 1920 --height-px 1080] [--bytes N] | dieharder -g 200 -a
//! ```

use super::shader_util::write_text;
use super::{CliError, EXIT_FAIL, EXIT_OK, check_range};
use camsim_lab::shader::hash::quality::BatterySize;
use camsim_lab::shader::hash::stream::{StreamLayout, write_stream};
use camsim_lab::shader::hash::table::{hash_table, parse_dieharder, with_dieharder};
use camsim_lab::shader::hash::{HashKind, WINNER};
use clap::{Args, Subcommand, ValueEnum};
use std::path::PathBuf;

/// Arguments of `camsim hash`.
#[derive(Debug, Args)]
pub struct HashArgs {
    #[command(subcommand)]
    command: HashCommand,
}

#[derive(Debug, Subcommand)]
enum HashCommand {
    /// Print the hash value (float in [0, 1), and the 32-bit integer for integer hashes) of a key.
    Eval(EvalArgs),
    /// Run the quality battery on every hash and power twin; write the table.
    Table(TableArgs),
    /// Write a hash's 24-bit outputs as raw bytes to stdout (for `dieharder -g 200`).
    Stream(StreamArgs),
}

fn parse_hash(name: &str) -> Result<HashKind, String> {
    HashKind::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = HashKind::ALL.iter().map(|h| h.name()).collect();
        format!("unknown hash `{name}`; one of {}", names.join(", "))
    })
}

#[derive(Debug, Args)]
struct EvalArgs {
    /// Hash name: sin, sin-fast, pcg, pcg3d, pcg4d, xxhash32, wang, iqint3, hugo-elias.
    #[arg(long, value_parser = parse_hash)]
    hash: HashKind,
    /// Pixel column (any u32).
    #[arg(long)]
    x: u32,
    /// Pixel row (any u32).
    #[arg(long)]
    y: u32,
    /// Frame or sample index (any u32). Default 0.
    #[arg(long, default_value_t = 0)]
    frame: u32,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum SizeArg {
    /// 2048² keys per test, 2¹⁵ avalanche keys (about a minute per hash on 2 cores).
    Full,
    /// 512² keys, 2¹² avalanche keys (what the unit tests run).
    Reduced,
}

#[derive(Debug, Args)]
struct TableArgs {
    /// Battery size. Default full.
    #[arg(long, value_enum, default_value_t = SizeArg::Full)]
    size: SizeArg,
    /// Output folder for hash_table.md, .csv and .json (required: the committed table is in
    /// validation/shader, which a default would overwrite).
    #[arg(long)]
    out: PathBuf,
    /// Family-wise significance level, Šidák-split over every test; in (0, 0.05]. Default 1e-4.
    #[arg(long, default_value_t = 1e-4)]
    alpha: f64,
    /// Seed of the avalanche keys (any u64). Default 1.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Folder of `dieharder` outputs, one `<hash>.txt` per hash (validation/shader/dieharder.sh
    /// writes them); their PASSED/WEAK/FAILED counts join the table.
    #[arg(long)]
    dieharder: Option<PathBuf>,
}

#[derive(Debug, Args)]
struct StreamArgs {
    /// Hash name (as for `eval`).
    #[arg(long, value_parser = parse_hash)]
    hash: HashKind,
    /// Pixels per row of the raster the keys walk, 1..=65536. Default 1920.
    #[arg(long, default_value_t = 1920)]
    width_px: u32,
    /// Rows per frame, 1..=65536. Default 1080.
    #[arg(long, default_value_t = 1080)]
    height_px: u32,
    /// First frame (any u32). Default 0.
    #[arg(long, default_value_t = 0)]
    first_frame: u32,
    /// Stop after this many bytes; default: until the reader closes the pipe.
    #[arg(long)]
    bytes: Option<u64>,
}

/// Run `camsim hash`.
pub fn run(args: &HashArgs) -> Result<i32, CliError> {
    match &args.command {
        HashCommand::Eval(a) => {
            let k = [a.x, a.y, a.frame];
            let u = a.hash.unit(k);
            match a.hash.u32_of(k) {
                Some(h) => println!("{u:.9} {h}"),
                None => println!("{u:.9}"),
            }
            Ok(EXIT_OK)
        }
        HashCommand::Table(a) => table(a),
        HashCommand::Stream(a) => {
            for (flag, v) in [("--width-px", a.width_px), ("--height-px", a.height_px)] {
                if !(1..=65536).contains(&v) {
                    return Err(CliError::BadInput(format!(
                        "{flag} must be an integer in [1, 65536], got {v}"
                    )));
                }
            }
            let layout = StreamLayout {
                width: a.width_px,
                height: a.height_px,
                first_frame: a.first_frame,
            };
            let stdout = std::io::stdout();
            let mut lock = stdout.lock();
            write_stream(&a.hash, layout, a.bytes, &mut lock)
                .map_err(|e| CliError::Runtime(format!("writing the stream: {e}")))?;
            Ok(EXIT_OK)
        }
    }
}

fn table(a: &TableArgs) -> Result<i32, CliError> {
    let alpha = check_range("--alpha", a.alpha, f64::MIN_POSITIVE, 0.05)?;
    let size = match a.size {
        SizeArg::Full => BatterySize::FULL,
        SizeArg::Reduced => BatterySize::REDUCED,
    };
    let mut t = hash_table(size, alpha, a.seed);
    if let Some(dir) = &a.dieharder {
        let mut results = Vec::new();
        for h in HashKind::ALL {
            let path = dir.join(format!("{}.txt", h.name()));
            if let Ok(text) = std::fs::read_to_string(&path) {
                results.push((h.name().to_owned(), parse_dieharder(&text)));
            }
        }
        if results.is_empty() {
            return Err(CliError::BadInput(format!(
                "--dieharder {}: no <hash>.txt files found",
                dir.display()
            )));
        }
        with_dieharder(&mut t, &results);
    }
    let md = format!(
        "# GPU hash quality table\n\nRegenerate: `camsim hash table --out {}{}`.\n\n{}",
        a.out.display(),
        a.dieharder
            .as_ref()
            .map_or(String::new(), |d| format!(" --dieharder {}", d.display())),
        t.markdown()
    );
    write_text(&a.out.join("hash_table.md"), &md)?;
    write_text(&a.out.join("hash_table.csv"), &t.csv())?;
    let json = serde_json::to_string_pretty(&t).map_err(|e| CliError::Runtime(e.to_string()))?;
    write_text(&a.out.join("hash_table.json"), &json)?;
    print!("{}", t.markdown());
    // The suite's own check: the winner is fit for everything, every twin is caught.
    let winner_ok = t
        .rows
        .iter()
        .any(|r| r.name == WINNER.name() && r.fitness.sampling);
    let twins_caught = t
        .rows
        .iter()
        .filter(|r| r.twin)
        .all(|r| !r.rejected.is_empty());
    Ok(if winner_ok && twins_caught {
        EXIT_OK
    } else {
        EXIT_FAIL
    })
}
