//! Compares two EXR files channel by channel, bit for bit, and prints one line per channel:
//! `same`, or how many samples differ and the largest absolute difference. Exit status 0 when
//! every channel of A is bitwise equal in B (B may carry extra channels), 1 otherwise, 2 on a
//! read error. `validation/identity/check.sh` uses it to show that a refactor left every render
//! and oracle image unchanged.
//!
//! `cargo run --release --example exr_diff -- A.exr B.exr`

use camsim::io::read_exr;
use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [a, b] = args.as_slice() else {
        eprintln!("usage: exr_diff A.exr B.exr");
        return ExitCode::from(2);
    };
    let (a, b) = match (read_exr(Path::new(a)), read_exr(Path::new(b))) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    if (a.width, a.height) != (b.width, b.height) {
        println!("size {}x{} vs {}x{}", a.width, a.height, b.width, b.height);
        return ExitCode::from(1);
    }
    let mut all_same = true;
    for (name, xs) in &a.channels {
        let Some(ys) = b.channels.get(name) else {
            println!("{name}: missing in B");
            all_same = false;
            continue;
        };
        let differing: Vec<f32> = xs
            .iter()
            .zip(ys)
            .filter(|(x, y)| x.to_bits() != y.to_bits())
            .map(|(x, y)| (x - y).abs())
            .collect();
        if differing.is_empty() {
            println!("{name}: same");
        } else {
            all_same = false;
            let max = differing.iter().copied().fold(0.0f32, f32::max);
            println!(
                "{name}: {} of {} differ, max |diff| {max:e}",
                differing.len(),
                xs.len()
            );
        }
    }
    if all_same {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}
