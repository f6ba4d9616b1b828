//! Bounds on every count a configuration implies, checked before anything is allocated, so that no
//! setting can make a run abort or exhaust memory (robustness-defects.md D4, D5). What they allow
//! runs within 8 GiB: the largest `plan` they admit, five methods of [`MAX_SAMPLES`] samples each
//! with torques, energy, every export and the report, peaks at 3.7 GB resident and writes 4 GB (measured with
//! `/usr/bin/time -v` on the default helix at 0.03 mm/s, 2000 s; README, "Limits").

use crate::error::{Error, Result, approx, num};
use crate::math::Real;

/// Largest number of nodes along a path.
pub const MAX_NODES: usize = 1_000_000;
/// Largest number of samples of one trajectory (at the sampling period, ends included): 2000 s at
/// the default 4 ms.
pub const MAX_SAMPLES: usize = 500_001;
/// Largest number of points of one trajectory's dense limit check (at the limit-check period).
pub const MAX_LIMIT_CHECKS: usize = 20_000_000;
/// Largest number of frames of the report's 3D animation.
pub const MAX_ANIMATION_FRAMES: usize = 100_000;
/// Largest number of joint targets in one RAPID module or URScript program (the `servoj` lines).
pub const MAX_RAPID_TARGETS: usize = 250_000;
/// Most feed-scheduling passes (`[process] iterations`): each re-simulates the whole path.
pub const MAX_SCHEDULE_PASSES: usize = 20;
/// Largest Monte Carlo workspace cloud embedded in the report (`report.workspace_samples`).
pub const MAX_REPORT_WORKSPACE_SAMPLES: usize = 1_000_000;
/// Largest Monte Carlo workspace cloud of `burnish workspace --samples`.
pub const MAX_WORKSPACE_SAMPLES: usize = 10_000_000;
/// Shortest sampling and limit-check period [ms].
pub const MIN_PERIOD_MS: Real = 0.01;
/// Shortest motion [s]: below it the node spacing is too fine for the interpolators' collocation
/// systems to be meaningful (robustness-defects.md D19).
pub const MIN_DURATION_S: Real = 1e-3;
/// Largest distance from the robot base of a frame origin given in millimetres [mm] (100 m: beyond
/// any industrial arm).
pub const MAX_DISTANCE_MM: Real = 1e5;
/// Longest motion [s] (about 11.6 days); the sample bounds usually bind first.
pub const MAX_DURATION_S: Real = 1e6;

/// The number of samples of a period over a duration, ends included (as
/// [`crate::trajectory::sample_times`] makes them, to within one).
pub fn count(duration_s: Real, period_s: Real) -> Real {
    (duration_s / period_s * (1.0 - 1e-12)).ceil() + 1.0
}

/// Checks that `duration_s / period_s` samples stay within `max`; `key` is the period's key (in ms),
/// `what` names the count in the message.
///
/// # Errors
/// [`Error::Config`] naming the key, its value in ms, the count and the bound.
pub fn check_count(
    key: &str,
    duration_s: Real,
    period_s: Real,
    max: usize,
    what: &str,
) -> Result<()> {
    let n = count(duration_s, period_s);
    if n.is_finite() && n <= max as Real {
        return Ok(());
    }
    Err(Error::config(
        key,
        format!(
            "{} ms over a {} s motion gives {} {what}; at most {max} (raise the period or shorten the motion)",
            num(period_s * 1e3),
            approx(duration_s),
            approx(n),
        ),
    ))
}
