//! Tool models: the footprint of the contact (its tool influence function) and Preston's law.
//!
//! Preston's law gives the removal rate at a point of the contact as `dh/dt = k_p p v` [m/s], with
//! `k_p` the Preston coefficient [m²/N], `p` the contact pressure [Pa] and `v` the speed of the tool
//! surface relative to the part [m/s]. A footprint is either a pressure field that Preston's law turns
//! into a rate ([`Footprint::Hertz`], [`Footprint::Flat`]), or a measured removal-rate field
//! ([`Footprint::Gaussian`], the usual model of a calibrated tool influence function).
//!
//! [`RemovalModel`] is the seam the removal simulation ([`super::simulate`]) and the feed scheduler
//! ([`super::schedule`]) consume; [`Tool`] is the built-in implementation.

use crate::error::{Error, Result};
use crate::math::Real;

/// The default cut-off radius of the Gaussian footprint, in standard deviations. The issue asks for at
/// least 3.5 sigma; at 4 sigma the part of the rate left out is exp(-8) = 3.4e-4 of the peak, and the
/// raster ripple at a line spacing of 2 sigma moves by less than 0.02 points.
pub const GAUSSIAN_DEFAULT_CUTOFF_SIGMA: Real = 4.0;
/// The smallest accepted Gaussian cut-off [sigma]: the "evaluated out to at least 3.5 sigma".
pub const GAUSSIAN_MIN_CUTOFF_SIGMA: Real = 3.5;

/// Where and how the tool meets the surface during one sub-step, in the contact frame: `e1`, `e2` span
/// the tangent plane and `e3` is the outward surface normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Velocity of the contact centre along the surface, `(e1, e2)` components [m/s].
    pub feed: [Real; 2],
    /// Unit tool axis in the contact frame, pointing from the tool into the part (so `axis[2] < 0`);
    /// `[0, 0, -1]` for a tool normal to the surface.
    pub axis: [Real; 3],
}

impl Contact {
    /// A tool normal to the surface moving at `feed` [m/s].
    pub fn normal(feed: [Real; 2]) -> Contact {
        Contact {
            feed,
            axis: [0.0, 0.0, -1.0],
        }
    }
}

/// A separable isotropic Gaussian rate `peak exp(-(u² + v²) / 2 sigma²)` cut off outside the square
/// `|u|, |v| <= radius`: the simulation evaluates it as a product of one-dimensional factors (two `exp`
/// per axis per sub-step).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussianKernel {
    /// Peak removal rate [m/s].
    pub peak_rate: Real,
    /// Standard deviation [m].
    pub sigma: Real,
    /// Half-width of the square support [m] (it contains the disc of this radius).
    pub radius: Real,
}

/// A model of material removal at a tool contact: the seam between the removal simulation and the
/// physics of a tool. Implementations must be cheap to evaluate: the simulation calls
/// [`RemovalModel::rate`] once per grid point covered by the footprint per sub-step.
pub trait RemovalModel: Send + Sync {
    /// Removal rate [m/s] (depth per time) at the offset `(u, v)` [m] from the contact centre in the
    /// tangent plane (contact frame of `contact`); zero outside the support.
    fn rate(&self, u: Real, v: Real, contact: &Contact) -> Real;

    /// Radius of the support: the rate is zero farther than this from the contact centre [m].
    fn support_radius(&self) -> Real;

    /// The tool radius that bounds the uniformity region (the covered area minus this at its boundary)
    /// [m].
    fn tool_radius(&self) -> Real;

    /// True if the rate field depends on [`Contact`] (feed or tilt); the simulation then builds the
    /// contact of every sub-step.
    fn depends_on_contact(&self) -> bool;

    /// True if the rate does not depend on the feed speed, so that the removed depth is proportional to
    /// the dwell time and a feed can be scheduled for a target (Preston's law with the relative speed
    /// taken from the feed removes the same depth at any feed).
    fn feed_independent(&self) -> bool;

    /// The separable Gaussian form of the rate, where the model has one (the fast path of the
    /// simulation).
    fn gaussian(&self) -> Option<GaussianKernel> {
        None
    }
}

/// The shape of the contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Footprint {
    /// A measured tool influence function: `peak_rate exp(-r² / 2 sigma²)` for `|u|, |v| <= cutoff
    /// sigma` in the contact frame. The square contains the disc of radius `cutoff sigma`, so the
    /// footprint is evaluated at least that far in every direction, and keeps the rate separable (the
    /// fast path of the simulation); its corners add at most `exp(-cutoff²/2)` of the peak.
    Gaussian {
        /// Standard deviation [m].
        sigma: Real,
        /// Peak removal rate [m/s].
        peak_rate: Real,
        /// Cut-off radius in standard deviations (at least [`GAUSSIAN_MIN_CUTOFF_SIGMA`]).
        cutoff_sigma: Real,
    },
    /// A sphere pressed on a flat (Hertz; Johnson, *Contact Mechanics*, 1985, Sec. 4.2):
    /// `p(r) = p0 sqrt(1 - r² / a²)` for `r <= a`.
    Hertz {
        /// Contact radius `a` [m].
        contact_radius: Real,
        /// Peak pressure `p0` [Pa].
        peak_pressure: Real,
    },
    /// A flat disc in full contact under uniform pressure.
    Flat {
        /// Disc radius [m].
        radius: Real,
        /// Pressure [Pa].
        pressure: Real,
    },
}

/// Elastic constants of one body [Pa, -].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Elastic {
    /// Young's modulus [Pa].
    pub modulus: Real,
    /// Poisson's ratio [-].
    pub poisson: Real,
}

impl Footprint {
    /// The Hertz contact of a sphere of radius `sphere_radius` [m] pressed with `force` [N] on a flat,
    /// from the elastic constants of tool and part (Johnson 1985, Eq. 4.22-4.23):
    /// `1/E* = (1 - nu1²)/E1 + (1 - nu2²)/E2`, `a = (3 F R / 4 E*)^(1/3)`, `p0 = 3 F / (2 pi a²)`.
    ///
    /// # Errors
    /// [`Error::Config`] for a non-positive or non-finite force, radius or modulus, or a Poisson ratio
    /// outside [0, 0.5].
    pub fn hertz_from_force(
        force: Real,
        sphere_radius: Real,
        tool: Elastic,
        part: Elastic,
    ) -> Result<Footprint> {
        positive("force_n", force)?;
        positive("tool_radius_mm", sphere_radius)?;
        for (key, e) in [("tool", tool), ("part", part)] {
            positive(&format!("{key}_modulus_mpa"), e.modulus)?;
            if !(0.0..=0.5).contains(&e.poisson) {
                return Err(Error::config(
                    format!("{key}_poisson"),
                    format!("must lie in [0, 0.5], got {}", e.poisson),
                ));
            }
        }
        let e_star = 1.0
            / ((1.0 - tool.poisson * tool.poisson) / tool.modulus
                + (1.0 - part.poisson * part.poisson) / part.modulus);
        let a = (3.0 * force * sphere_radius / (4.0 * e_star)).cbrt();
        let p0 = 3.0 * force / (2.0 * std::f64::consts::PI * a * a);
        Ok(Footprint::Hertz {
            contact_radius: a,
            peak_pressure: p0,
        })
    }

    /// Checks the parameters.
    ///
    /// # Errors
    /// [`Error::Config`] naming the key (`sigma_mm`, ...) of a non-positive or non-finite value.
    pub fn validate(&self) -> Result<()> {
        match *self {
            Footprint::Gaussian {
                sigma,
                peak_rate,
                cutoff_sigma,
            } => {
                positive("sigma_mm", sigma)?;
                positive("peak_rate_um_s", peak_rate)?;
                if !(cutoff_sigma >= GAUSSIAN_MIN_CUTOFF_SIGMA && cutoff_sigma.is_finite()) {
                    return Err(Error::config(
                        "cutoff_sigma",
                        format!("must be at least {GAUSSIAN_MIN_CUTOFF_SIGMA}, got {cutoff_sigma}"),
                    ));
                }
                Ok(())
            }
            Footprint::Hertz {
                contact_radius,
                peak_pressure,
            } => {
                positive("contact_radius_mm", contact_radius)?;
                positive("peak_pressure_kpa", peak_pressure)
            }
            Footprint::Flat { radius, pressure } => {
                positive("radius_mm", radius)?;
                positive("pressure_kpa", pressure)
            }
        }
    }

    /// Radius of the support [m] (for the Gaussian, the half-diagonal of its square).
    pub fn support_radius(&self) -> Real {
        match *self {
            Footprint::Gaussian {
                sigma,
                cutoff_sigma,
                ..
            } => sigma * cutoff_sigma * std::f64::consts::SQRT_2,
            Footprint::Hertz { contact_radius, .. } => contact_radius,
            Footprint::Flat { radius, .. } => radius,
        }
    }

    /// The nominal tool radius [m]: the contact radius, the disc radius, and for the Gaussian its
    /// 1/e² radius `2 sigma` (the beam-radius convention of optics).
    pub fn tool_radius(&self) -> Real {
        match *self {
            Footprint::Gaussian { sigma, .. } => 2.0 * sigma,
            _ => self.support_radius(),
        }
    }
}

/// Where the relative speed of Preston's law comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RelativeSpeed {
    /// The feed: the tool is dragged over the part without spinning, `v = |feed|`.
    Feed,
    /// A constant relative speed independent of the feed (a belt, an oscillating pad) [m/s].
    Fixed(Real),
    /// A spindle turning the tool about its axis at `omega` [rad/s] (positive: right-handed about the
    /// axis as it points into the part): `v(r) = |feed + omega axis x r|`, its part in the tangent
    /// plane, with `r` the offset from the contact centre, where the axis meets the surface.
    Spindle(Real),
}

/// The built-in removal model: a footprint, the source of the relative speed and Preston's coefficient.
///
/// For [`Footprint::Gaussian`] the rate is the footprint itself (a calibrated removal rate) and neither
/// the relative speed nor the Preston coefficient enter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tool {
    footprint: Footprint,
    speed: RelativeSpeed,
    preston: Real,
}

impl Tool {
    /// A Gaussian tool influence function with `sigma` [m], `peak_rate` [m/s], cut off at
    /// [`GAUSSIAN_DEFAULT_CUTOFF_SIGMA`].
    ///
    /// # Errors
    /// [`Error::Config`] for a non-positive or non-finite value.
    pub fn gaussian(sigma: Real, peak_rate: Real) -> Result<Tool> {
        Tool::new(
            Footprint::Gaussian {
                sigma,
                peak_rate,
                cutoff_sigma: GAUSSIAN_DEFAULT_CUTOFF_SIGMA,
            },
            RelativeSpeed::Feed,
            None,
        )
    }

    /// A tool from its footprint, relative speed and Preston coefficient [m²/N] (needed by the pressure
    /// footprints, ignored by the Gaussian).
    ///
    /// # Errors
    /// [`Error::Config`] for an invalid footprint, a missing or non-positive Preston coefficient of a
    /// pressure footprint, a non-finite spindle speed or a non-positive fixed speed, and for a Gaussian
    /// footprint with a spindle or fixed relative speed (a measured rate already contains its speed).
    pub fn new(footprint: Footprint, speed: RelativeSpeed, preston: Option<Real>) -> Result<Tool> {
        footprint.validate()?;
        match speed {
            RelativeSpeed::Feed => {}
            RelativeSpeed::Fixed(v) => positive("relative_speed_mm_s", v)?,
            RelativeSpeed::Spindle(w) => {
                if !w.is_finite() {
                    return Err(Error::config("spindle_rpm", format!("is not finite ({w})")));
                }
            }
        }
        let preston = match (footprint, preston) {
            (Footprint::Gaussian { .. }, _) => {
                if speed != RelativeSpeed::Feed {
                    return Err(Error::config(
                        "footprint",
                        "the gaussian footprint is a measured removal rate: spindle_rpm and \
                         relative_speed_mm_s apply to hertz and flat only",
                    ));
                }
                preston.unwrap_or(0.0)
            }
            (_, Some(k)) => {
                positive("preston_m2_n", k)?;
                k
            }
            (_, None) => {
                return Err(Error::config(
                    "preston_m2_n",
                    "the hertz and flat footprints need a Preston coefficient [m²/N]",
                ));
            }
        };
        Ok(Tool {
            footprint,
            speed,
            preston,
        })
    }

    /// The footprint.
    pub fn footprint(&self) -> &Footprint {
        &self.footprint
    }

    /// The source of the relative speed.
    pub fn relative_speed(&self) -> RelativeSpeed {
        self.speed
    }

    /// Preston's coefficient [m²/N] (0 for a Gaussian footprint given without one).
    pub fn preston(&self) -> Real {
        self.preston
    }

    /// Relative speed [m/s] at the offset `(u, v)` [m].
    #[inline]
    fn speed_at(&self, u: Real, v: Real, c: &Contact) -> Real {
        match self.speed {
            RelativeSpeed::Feed => c.feed[0].hypot(c.feed[1]),
            RelativeSpeed::Fixed(s) => s,
            RelativeSpeed::Spindle(w) => {
                // omega axis x (u, v, 0), tangential part: (-a3 v, a3 u) times omega.
                let a3 = c.axis[2];
                let vx = c.feed[0] - w * a3 * v;
                let vy = c.feed[1] + w * a3 * u;
                vx.hypot(vy)
            }
        }
    }
}

impl RemovalModel for Tool {
    #[inline]
    fn rate(&self, u: Real, v: Real, contact: &Contact) -> Real {
        let r2 = u * u + v * v;
        match self.footprint {
            Footprint::Gaussian {
                sigma,
                peak_rate,
                cutoff_sigma,
            } => {
                let rc = cutoff_sigma * sigma;
                if u.abs() > rc || v.abs() > rc {
                    0.0
                } else {
                    peak_rate * (-0.5 * r2 / (sigma * sigma)).exp()
                }
            }
            Footprint::Hertz {
                contact_radius: a,
                peak_pressure,
            } => {
                let x = 1.0 - r2 / (a * a);
                if x <= 0.0 {
                    0.0
                } else {
                    self.preston * peak_pressure * x.sqrt() * self.speed_at(u, v, contact)
                }
            }
            Footprint::Flat { radius, pressure } => {
                if r2 > radius * radius {
                    0.0
                } else {
                    self.preston * pressure * self.speed_at(u, v, contact)
                }
            }
        }
    }

    fn support_radius(&self) -> Real {
        self.footprint.support_radius()
    }

    fn tool_radius(&self) -> Real {
        self.footprint.tool_radius()
    }

    fn depends_on_contact(&self) -> bool {
        !matches!(self.footprint, Footprint::Gaussian { .. })
            && !matches!(self.speed, RelativeSpeed::Fixed(_))
    }

    fn feed_independent(&self) -> bool {
        matches!(self.footprint, Footprint::Gaussian { .. })
            || matches!(self.speed, RelativeSpeed::Fixed(_))
    }

    fn gaussian(&self) -> Option<GaussianKernel> {
        match self.footprint {
            Footprint::Gaussian {
                sigma,
                peak_rate,
                cutoff_sigma,
            } => Some(GaussianKernel {
                peak_rate,
                sigma,
                radius: sigma * cutoff_sigma,
            }),
            _ => None,
        }
    }
}

/// `v` (SI) positive and finite; the error shows it in the unit of the key's name (`sigma_mm = -1`
/// says "got -1", not the -0.001 m it was converted to).
fn positive(key: &str, v: Real) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        let scale = if key.ends_with("_um_s") {
            1e6
        } else if key.ends_with("_mm") || key.ends_with("_mm_s") {
            1e3
        } else if key.ends_with("_kpa") {
            1e-3
        } else if key.ends_with("_mpa") {
            1e-6
        } else {
            1.0
        };
        Err(Error::config(
            key,
            format!("must be positive and finite, got {}", v * scale),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hertz_from_force_meets_the_load() {
        // The pressure integrates to the force: F = 2/3 pi a² p0.
        let f = 12.0;
        let e = Elastic {
            modulus: 5e6,
            poisson: 0.45,
        };
        let part = Elastic {
            modulus: 200e9,
            poisson: 0.3,
        };
        let Footprint::Hertz {
            contact_radius: a,
            peak_pressure: p0,
        } = Footprint::hertz_from_force(f, 0.01, e, part).unwrap()
        else {
            panic!("not hertz")
        };
        let load = 2.0 / 3.0 * std::f64::consts::PI * a * a * p0;
        assert!((load - f).abs() < 1e-12 * f);
        let e_star = 1.0 / ((1.0 - 0.45f64.powi(2)) / 5e6 + (1.0 - 0.09) / 200e9);
        assert!((a.powi(3) - 3.0 * f * 0.01 / (4.0 * e_star)).abs() < 1e-12 * a.powi(3));
    }

    #[test]
    fn bad_parameters_name_their_key() {
        let e = Tool::new(
            Footprint::Hertz {
                contact_radius: 1e-3,
                peak_pressure: 1e4,
            },
            RelativeSpeed::Feed,
            None,
        )
        .unwrap_err();
        assert!(e.to_string().starts_with("preston_m2_n"), "{e}");
        let e = Tool::gaussian(-1.0, 1.0).unwrap_err();
        assert!(e.to_string().starts_with("sigma_mm"), "{e}");
        let e = Tool::gaussian(1e-3, Real::NAN).unwrap_err();
        assert!(e.to_string().starts_with("peak_rate_um_s"), "{e}");
    }

    #[test]
    fn spindle_speed_is_omega_r_without_feed() {
        let t = Tool::new(
            Footprint::Flat {
                radius: 0.01,
                pressure: 1e4,
            },
            RelativeSpeed::Spindle(100.0),
            Some(1e-13),
        )
        .unwrap();
        let c = Contact::normal([0.0, 0.0]);
        let r = t.rate(0.003, 0.004, &c);
        assert!((r - 1e-13 * 1e4 * 100.0 * 0.005).abs() < 1e-20);
        assert_eq!(t.rate(0.02, 0.0, &c), 0.0);
    }
}
