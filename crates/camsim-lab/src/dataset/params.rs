//! Parameters: where a value goes in an item's scene, and how a random value is drawn.
//!
//! A parameter is a JSON path into the scene file (`camera.f_number`, `render.spp`,
//! `camera.aperture`, `objects[1].velocity_m_per_s`; the names of `docs/scene-format.md`), or one
//! of the derived parameters in [`DERIVED`]. Setting a path replaces the value there; the scene is
//! then parsed and validated as any scene file is, so a misspelt name is an unknown field.

use super::spec::Distribution;
use camsim::sampling::rng::{CamsimRng, u64_to_unit_f64};
use rand::Rng;
use serde_json::{Map, Value};

/// Parameters that are not scene fields: `shutter_angle_deg` sets the shutter's `close_s` to
/// `open_s + angle/360 / frame_rate_fps` (angle in `(0, 360]` degrees; needs a shutter).
pub const DERIVED: [&str; 1] = ["shutter_angle_deg"];

/// One step of a scene path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Segment {
    /// An object key.
    Key(String),
    /// An array index.
    Index(usize),
}

/// Where a parameter's value goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Param {
    /// A JSON path into the scene file.
    Path(Vec<Segment>),
    /// `shutter_angle_deg` (see [`DERIVED`]).
    ShutterAngleDeg,
}

/// The scene file's top-level keys (a path must start with one).
const SCENE_KEYS: [&str; 5] = ["camera", "background", "objects", "lights", "render"];

impl Param {
    /// Parse a parameter name: `a.b[2].c` or a derived name.
    pub fn parse(name: &str) -> Result<Self, String> {
        if name == "shutter_angle_deg" {
            return Ok(Param::ShutterAngleDeg);
        }
        let segs = parse_path(name)?;
        match segs.first() {
            Some(Segment::Key(k)) if SCENE_KEYS.contains(&k.as_str()) => Ok(Param::Path(segs)),
            _ => Err(format!(
                "unknown parameter `{name}`: a parameter is a JSON path into the scene file \
                 starting with one of {} (e.g. `camera.{name}`), or one of: {}",
                SCENE_KEYS.join(", "),
                DERIVED.join(", ")
            )),
        }
    }
}

fn parse_path(name: &str) -> Result<Vec<Segment>, String> {
    let bad = || format!("`{name}` is not a path like `camera.f_number` or `objects[1].emission`");
    let mut segs = Vec::new();
    for part in name.split('.') {
        let (key, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(bad());
        }
        segs.push(Segment::Key(key.to_owned()));
        while let Some(r) = rest.strip_prefix('[') {
            let (num, after) = r.split_once(']').ok_or_else(bad)?;
            segs.push(Segment::Index(num.parse().map_err(|_| bad())?));
            rest = after;
        }
        if !rest.is_empty() {
            return Err(bad());
        }
    }
    Ok(segs)
}

/// Set `value` at `param` in the scene JSON `scene`.
pub fn apply(scene: &mut Value, param: &Param, value: &Value, fps: f64) -> Result<(), String> {
    match param {
        Param::Path(segs) => set_path(scene, segs, value.clone()),
        Param::ShutterAngleDeg => {
            let angle = value
                .as_f64()
                .filter(|a| a.is_finite() && *a > 0.0 && *a <= 360.0)
                .ok_or_else(|| format!("must be a number of degrees in (0, 360], got {value}"))?;
            let shutter = scene
                .pointer_mut("/camera/shutter")
                .and_then(Value::as_object_mut)
                .ok_or("needs a shutter in the scene (camera.shutter with open_s)")?;
            let open = shutter
                .get("open_s")
                .and_then(Value::as_f64)
                .ok_or("needs camera.shutter.open_s")?;
            shutter.insert("close_s".into(), Value::from(open + angle / 360.0 / fps));
            Ok(())
        }
    }
}

fn set_path(root: &mut Value, segs: &[Segment], value: Value) -> Result<(), String> {
    let mut cur = root;
    let mut at = String::new();
    for (i, seg) in segs.iter().enumerate() {
        let last = i + 1 == segs.len();
        match seg {
            Segment::Key(k) => {
                if cur.is_null() {
                    *cur = Value::Object(Map::new());
                }
                let Value::Object(m) = cur else {
                    return Err(format!("`{at}` is not an object, cannot set `{k}` in it"));
                };
                if last {
                    m.insert(k.clone(), value);
                    return Ok(());
                }
                at = super::spec::join(&at, k);
                cur = m.entry(k.clone()).or_insert(Value::Null);
            }
            Segment::Index(n) => {
                let Value::Array(a) = cur else {
                    return Err(format!("`{at}` is not an array"));
                };
                let len = a.len();
                let Some(slot) = a.get_mut(*n) else {
                    return Err(format!("`{at}` has {len} entries, no index {n}"));
                };
                if last {
                    *slot = value;
                    return Ok(());
                }
                at = format!("{at}[{n}]");
                cur = slot;
            }
        }
    }
    Ok(())
}

/// Check a distribution's own ranges; `Err((sub-path, message))`, sub-path relative to it.
pub fn check_distribution(d: &Distribution) -> Result<(), (String, String)> {
    let e = |p: &str, m: String| Err((p.to_owned(), m));
    match d {
        Distribution::Uniform([lo, hi]) => match (lo, hi) {
            (Value::Number(_), Value::Number(_)) => {
                let (a, b) = (
                    lo.as_f64().unwrap_or(f64::NAN),
                    hi.as_f64().unwrap_or(f64::NAN),
                );
                if a <= b {
                    Ok(())
                } else {
                    e("uniform", format!("needs lo ≤ hi, got [{a}, {b}]"))
                }
            }
            (Value::Array(a), Value::Array(b)) => {
                if a.is_empty() || a.len() != b.len() {
                    return e(
                        "uniform",
                        format!(
                            "lo and hi must be arrays of equal, non-zero length, got {} and {}",
                            a.len(),
                            b.len()
                        ),
                    );
                }
                for (i, (x, y)) in a.iter().zip(b).enumerate() {
                    match (x.as_f64(), y.as_f64()) {
                        (Some(x), Some(y)) if x <= y => {}
                        (Some(x), Some(y)) => {
                            return e(
                                "uniform",
                                format!("component {i}: needs lo ≤ hi, got [{x}, {y}]"),
                            );
                        }
                        _ => return e("uniform", format!("component {i} is not a number")),
                    }
                }
                Ok(())
            }
            _ => e(
                "uniform",
                "needs [lo, hi] as two numbers or two arrays of numbers".into(),
            ),
        },
        Distribution::LogUniform([a, b]) => {
            if a.is_finite() && b.is_finite() && *a > 0.0 && a <= b {
                Ok(())
            } else {
                e(
                    "log_uniform",
                    format!("needs finite 0 < lo ≤ hi, got [{a}, {b}]"),
                )
            }
        }
        Distribution::IntUniform([a, b]) => {
            if a <= b {
                Ok(())
            } else {
                e("int_uniform", format!("needs lo ≤ hi, got [{a}, {b}]"))
            }
        }
        Distribution::Choice(v) => {
            if v.is_empty() {
                e(
                    "choice",
                    "an empty choice has nothing to draw; give at least one value".into(),
                )
            } else {
                Ok(())
            }
        }
    }
}

/// The values a distribution can reach at its extremes (each is checked against the scene):
/// `(sub-path, value)`.
#[must_use]
pub fn extreme_values(d: &Distribution) -> Vec<(String, Value)> {
    match d {
        Distribution::Uniform([lo, hi]) => {
            vec![
                ("uniform[0]".into(), lo.clone()),
                ("uniform[1]".into(), hi.clone()),
            ]
        }
        Distribution::LogUniform([a, b]) => vec![
            ("log_uniform[0]".into(), Value::from(*a)),
            ("log_uniform[1]".into(), Value::from(*b)),
        ],
        Distribution::IntUniform([a, b]) => vec![
            ("int_uniform[0]".into(), Value::from(*a)),
            ("int_uniform[1]".into(), Value::from(*b)),
        ],
        Distribution::Choice(v) => v
            .iter()
            .enumerate()
            .map(|(i, x)| (format!("choice[{i}]"), x.clone()))
            .collect(),
    }
}

/// A uniform f64 in `[0, 1)`.
pub fn unit(rng: &mut CamsimRng) -> f64 {
    u64_to_unit_f64(rng.next_u64())
}

/// `lo + u·(hi − lo)`, exactly `lo` when `lo == hi`.
pub fn uniform(rng: &mut CamsimRng, lo: f64, hi: f64) -> f64 {
    let u = unit(rng);
    if lo == hi { lo } else { lo + u * (hi - lo) }
}

/// `exp(uniform(ln lo, ln hi))`, exactly `lo` when `lo == hi`.
pub fn log_uniform(rng: &mut CamsimRng, lo: f64, hi: f64) -> f64 {
    let u = unit(rng);
    if lo == hi {
        lo
    } else {
        (lo.ln() + u * (hi.ln() - lo.ln())).exp()
    }
}

/// An integer uniform on `0..n` (`n ≥ 1`), unbiased by rejection (portable: no rand range code).
pub fn below(rng: &mut CamsimRng, n: u64) -> u64 {
    debug_assert!(n >= 1);
    // Accept x < zone, the largest multiple of n that fits, so every residue is equally likely.
    let zone = u64::MAX - (u64::MAX % n + 1) % n;
    loop {
        let x = rng.next_u64();
        if x <= zone {
            return x % n;
        }
    }
}

/// Draw one value of a checked distribution.
pub fn draw(d: &Distribution, rng: &mut CamsimRng) -> Value {
    match d {
        Distribution::Uniform([lo, hi]) => match (lo, hi) {
            (Value::Array(a), Value::Array(b)) => Value::Array(
                a.iter()
                    .zip(b)
                    .map(|(x, y)| {
                        Value::from(uniform(
                            rng,
                            x.as_f64().unwrap_or(0.0),
                            y.as_f64().unwrap_or(0.0),
                        ))
                    })
                    .collect(),
            ),
            _ => Value::from(uniform(
                rng,
                lo.as_f64().unwrap_or(0.0),
                hi.as_f64().unwrap_or(0.0),
            )),
        },
        Distribution::LogUniform([a, b]) => Value::from(log_uniform(rng, *a, *b)),
        Distribution::IntUniform([a, b]) => {
            let span = (*b as i128 - *a as i128 + 1) as u64;
            // span = 0 means the whole i64 range (2^64 values).
            let k = if span == 0 {
                rng.next_u64()
            } else {
                below(rng, span)
            };
            Value::from((*a as i128 + k as i128) as i64)
        }
        Distribution::Choice(v) => v[below(rng, v.len() as u64) as usize].clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use camsim::sampling::rng::keyed_rng;
    use serde_json::json;

    #[test]
    fn paths_parse_and_set() {
        let p = Param::parse("objects[1].velocity_m_per_s").unwrap();
        let mut v = json!({"objects": [{"a": 1}, {"b": 2}]});
        apply(&mut v, &p, &json!([1, 0, 0]), 24.0).unwrap();
        assert_eq!(
            v,
            json!({"objects": [{"a": 1}, {"b": 2, "velocity_m_per_s": [1, 0, 0]}]})
        );
        let p = Param::parse("objects[5].center").unwrap();
        let e = apply(&mut v, &p, &json!(0), 24.0).unwrap_err();
        assert!(e.contains("has 2 entries, no index 5"), "{e}");
        assert!(
            Param::parse("focal_length_mm")
                .unwrap_err()
                .contains("camera.focal_length_mm")
        );
        assert!(Param::parse("camera..x").is_err());
        assert!(Param::parse("objects[x]").is_err());
    }

    #[test]
    fn shutter_angle_sets_close_from_open_and_frame_rate() {
        let mut v = json!({"camera": {"shutter": {"open_s": 0.01, "close_s": 0.02}}});
        apply(&mut v, &Param::ShutterAngleDeg, &json!(180.0), 25.0).unwrap();
        assert_eq!(v["camera"]["shutter"]["close_s"], json!(0.01 + 0.5 / 25.0));
        assert!(apply(&mut v, &Param::ShutterAngleDeg, &json!(361), 25.0).is_err());
        let mut none = json!({"camera": {}});
        assert!(apply(&mut none, &Param::ShutterAngleDeg, &json!(90), 25.0).is_err());
    }

    #[test]
    fn draws_are_value_stable_and_in_range() {
        // Pinned: a change here changes every stored dataset (value-breaking).
        let mut rng = keyed_rng(7, &[1, 2]);
        let a = uniform(&mut rng, 1.0, 2.0);
        let mut again = keyed_rng(7, &[1, 2]);
        assert_eq!(a.to_bits(), uniform(&mut again, 1.0, 2.0).to_bits());
        for _ in 0..1000 {
            let x = log_uniform(&mut rng, 0.5, 2.0);
            assert!((0.5..2.0).contains(&x));
            let k = below(&mut rng, 3);
            assert!(k < 3);
            let n = draw(&Distribution::IntUniform([-2, 2]), &mut rng)
                .as_i64()
                .unwrap();
            assert!((-2..=2).contains(&n));
        }
        assert_eq!(uniform(&mut rng, 3.0, 3.0), 3.0);
        assert_eq!(log_uniform(&mut rng, 3.0, 3.0), 3.0);
    }

    #[test]
    fn int_draws_reach_every_value_about_equally() {
        // 3 values × 30 000 draws: each count within 5σ of 10 000 (σ ≈ 82).
        let mut rng = keyed_rng(1, &[]);
        let mut c = [0u32; 3];
        for _ in 0..30_000 {
            c[below(&mut rng, 3) as usize] += 1;
        }
        for n in c {
            assert!((n as f64 - 10_000.0).abs() < 5.0 * 81.65, "{c:?}");
        }
    }

    #[test]
    fn distributions_check_their_ranges() {
        assert!(check_distribution(&Distribution::LogUniform([0.0, 1.0])).is_err());
        assert!(check_distribution(&Distribution::Choice(vec![])).is_err());
        assert!(check_distribution(&Distribution::Uniform([json!(2), json!(1)])).is_err());
        assert!(check_distribution(&Distribution::Uniform([json!([0, 0]), json!([1])])).is_err());
        assert!(check_distribution(&Distribution::Uniform([json!([0, 0]), json!([1, 2])])).is_ok());
    }
}
