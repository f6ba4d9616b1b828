//! Time laws: how the path parameter `s` advances with time, `s(t)`, `sd(t)`, `sdd(t)`.
//!
//! The paper moves at a constant 2 mm/s along the helix axis (Section 3). Burnish also offers a
//! constant TCP speed and a total duration, each with a constant-rate or a smooth rest-to-rest profile.

use crate::error::{Error, Result};
use crate::math::Real;
use crate::path::Path;

/// How fast the parameter advances.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeLaw {
    /// Constant speed along the workpiece z axis [m/s] (the paper's 2 mm/s).
    AxialSpeed(Real),
    /// Constant TCP speed along the path [m/s].
    TcpSpeed(Real),
    /// A total duration [s].
    Duration(Real),
}

/// The shape of `s(t)` over the motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Profile {
    /// `s` grows linearly: constant rate from the first node to the last (the paper's choice; the arm
    /// is already moving at the first node and still moving at the last).
    Constant,
    /// A quintic rest-to-rest profile `s = L (10 tau³ - 15 tau⁴ + 6 tau⁵)`: zero rate and acceleration at
    /// both ends, with the same duration as the constant profile (so the given speed is the mean).
    Smooth,
}

/// Path parameter and its time derivatives at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathTime {
    /// Parameter [m].
    pub s: Real,
    /// Rate [m/s].
    pub sd: Real,
    /// Acceleration [m/s²].
    pub sdd: Real,
}

/// A time law applied to a path of known length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    length: Real,
    duration: Real,
    profile: Profile,
}

impl TimeLaw {
    /// The timing of this law on `path` with the given profile.
    ///
    /// # Errors
    /// [`Error::Config`] for a non-positive or non-finite speed or duration, and for
    /// [`TimeLaw::AxialSpeed`] on a path that does not advance along its axis at a constant rate.
    pub fn timing(&self, path: &dyn Path, profile: Profile) -> Result<Timing> {
        let length = path.length();
        let positive = |key: &str, v: Real| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(Error::config(
                    key,
                    format!("must be finite and positive, got {v}"),
                ))
            }
        };
        let duration = match *self {
            TimeLaw::AxialSpeed(v) => {
                let v = positive("timing.speed_mm_s", v)?;
                match path.axial_rate() {
                    Some(rate) if rate.abs() > 1e-12 => length * rate.abs() / v,
                    _ => {
                        return Err(Error::config(
                            "timing.law",
                            format!(
                                "\"axial-speed\" needs a path that advances along its workpiece z axis at a constant rate; {} does not (use \"tcp-speed\" or \"duration\")",
                                path.describe()
                            ),
                        ));
                    }
                }
            }
            TimeLaw::TcpSpeed(v) => length / positive("timing.speed_mm_s", v)?,
            TimeLaw::Duration(t) => positive("timing.duration_s", t)?,
        };
        Ok(Timing {
            length,
            duration,
            profile,
        })
    }
}

impl Timing {
    /// Total duration [s].
    pub fn duration(&self) -> Real {
        self.duration
    }

    /// The profile.
    pub fn profile(&self) -> Profile {
        self.profile
    }

    /// `s`, `sd`, `sdd` at time `t` [s] (clamped to `[0, duration]`).
    #[inline]
    pub fn at(&self, t: Real) -> PathTime {
        let (l, big_t) = (self.length, self.duration);
        let tau = (t / big_t).clamp(0.0, 1.0);
        match self.profile {
            Profile::Constant => PathTime {
                s: l * tau,
                sd: l / big_t,
                sdd: 0.0,
            },
            Profile::Smooth => {
                let t2 = tau * tau;
                PathTime {
                    s: l * t2 * tau * (10.0 + tau * (-15.0 + 6.0 * tau)),
                    sd: l / big_t * t2 * (30.0 + tau * (-60.0 + 30.0 * tau)),
                    sdd: l / (big_t * big_t) * tau * (60.0 + tau * (-180.0 + 120.0 * tau)),
                }
            }
        }
    }

    /// The time [s] at which the parameter reaches `s` [m] (inverse of [`Timing::at`]).
    pub fn time_at(&self, s: Real) -> Real {
        let x = (s / self.length).clamp(0.0, 1.0);
        // The ends exactly: the smooth profile is flat there, so bisection could not find them.
        if x == 0.0 {
            return 0.0;
        }
        if x == 1.0 {
            return self.duration;
        }
        match self.profile {
            Profile::Constant => x * self.duration,
            Profile::Smooth => {
                // The smooth profile is monotone on [0, 1]: bisection to full precision, then done.
                let (mut lo, mut hi) = (0.0, 1.0);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    let f = mid * mid * mid * (10.0 + mid * (-15.0 + 6.0 * mid));
                    if f < x {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                0.5 * (lo + hi) * self.duration
            }
        }
    }
}
