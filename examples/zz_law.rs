use camsim::oracle::law::{FiniteLaw, lugannani_rice_upper};
fn main() {
    let law = FiniteLaw::new([(0.6, 0.574301438), (0.2, 0.207537842), (0.1, 0.218160719)]).unwrap();
    let up = law.pushed_up(4.9e-4, &[1.0]);
    let n = 4096u32;
    let x = 0.4074704647064209f64;
    println!("up {:?} {:?}", up.values(), up.probs());
    println!(
        "upper exact-ish {}",
        up.sum_upper_tail(n, n as f64 * x, false)
    );
    println!("LR {}", lugannani_rice_upper(&up, n, n as f64 * x));
    println!("nominal {}", law.sum_upper_tail(n, n as f64 * x, false));
    let down = law.pushed_down(4.9e-4, &[1.0]);
    println!(
        "down {:?} {:?} lower {}",
        down.values(),
        down.probs(),
        down.sum_lower_tail(n, n as f64 * x, false)
    );
}
