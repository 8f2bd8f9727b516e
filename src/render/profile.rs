//! Where a render's time goes: wall and process CPU seconds per phase, so that a benchmark can
//! compare the sample loop alone with another renderer's render call (Mitsuba's `mi.render`
//! excludes scene loading and its BVH build, and writes no auxiliary channels).

use std::time::Instant;

/// Wall and process CPU seconds of each phase of one [`super::render_profiled`] call.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RenderProfile {
    /// Thread pool, camera and scene set-up (BVH build), seconds wall.
    pub setup_wall_s: f64,
    /// The same, process CPU seconds (every thread).
    pub setup_cpu_s: f64,
    /// The sample loop over every pixel (mean and variance), seconds wall.
    pub samples_wall_s: f64,
    /// The same, process CPU seconds.
    pub samples_cpu_s: f64,
    /// Auxiliary channels (one f64 chief ray per pixel), seconds wall.
    pub aux_wall_s: f64,
    /// The same, process CPU seconds.
    pub aux_cpu_s: f64,
    /// The whole call, seconds wall (the phases plus assembling the image).
    pub total_wall_s: f64,
    /// The same, process CPU seconds.
    pub total_cpu_s: f64,
}

/// CPU seconds used so far by every thread of this process (`CLOCK_PROCESS_CPUTIME_ID`); NaN
/// where the clock is not available.
#[must_use]
pub fn process_cpu_s() -> f64 {
    #[cfg(unix)]
    {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: `ts` is a valid, writable timespec.
        let rc = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &raw mut ts) };
        if rc == 0 {
            return ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9;
        }
        f64::NAN
    }
    #[cfg(not(unix))]
    {
        f64::NAN
    }
}

/// A wall and CPU stopwatch.
#[derive(Clone, Copy)]
pub(super) struct Stopwatch {
    wall: Instant,
    cpu_s: f64,
}

impl Stopwatch {
    pub(super) fn start() -> Self {
        Self {
            wall: Instant::now(),
            cpu_s: process_cpu_s(),
        }
    }
    /// (wall s, CPU s) since the start.
    pub(super) fn lap(&self) -> (f64, f64) {
        (
            self.wall.elapsed().as_secs_f64(),
            process_cpu_s() - self.cpu_s,
        )
    }
}
