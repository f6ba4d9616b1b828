//! The process keys of the experiment file and of `burnish removal` requests, with the units in the key
//! names (mm, um, kPa, MPa, rpm), and their conversion to the SI [`Tool`] and scheduling options.
//!
//! ```toml
//! [process]
//! footprint = "gaussian"       # "gaussian" | "hertz" | "flat"
//! sigma_mm = 2.0               # gaussian
//! peak_rate_um_s = 1.0
//! # cutoff_sigma = 4.0         # gaussian cut-off (at least 3.5)
//! # contact_radius_mm, peak_pressure_kpa       hertz, or force_n with tool_radius_mm,
//! # tool_modulus_mpa, tool_poisson, part_modulus_mpa, part_poisson
//! # radius_mm, and pressure_kpa or force_n     flat
//! # preston_m2_n = 1e-13       # hertz and flat
//! # spindle_rpm = 3000.0       # relative speed from a spindle; or relative_speed_mm_s; default: the feed
//! # resolution_mm = 0.2        # removal grid; default: tool radius / 20 (sigma / 10)
//! # target = "uniform"         # feed scheduling: with depth_um; or target_file = "error_map.json"
//! # feed_mm_s = [5.0, 100.0]   # feed bounds of the scheduler
//! ```

use serde::{Deserialize, Serialize};

use super::model::{
    Elastic, Footprint, GAUSSIAN_DEFAULT_CUTOFF_SIGMA, RelativeSpeed, RemovalModel, Tool,
};
use crate::error::{Error, Result};
use crate::math::Real;

/// Defines a struct with the tool keys (shared by [`ToolSpec`] and [`ProcessSection`], which TOML and
/// JSON read with unknown keys rejected, so the keys cannot come from a flattened member) and the
/// struct's own keys.
macro_rules! with_tool_keys {
    ($(#[$meta:meta])* $name:ident { $($(#[$fmeta:meta])* pub $field:ident : $ty:ty,)* }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct $name {
            /// `"gaussian"`, `"hertz"` or `"flat"`.
            pub footprint: String,
            /// Gaussian: standard deviation [mm].
            #[serde(skip_serializing_if = "Option::is_none")]
            pub sigma_mm: Option<Real>,
            /// Gaussian: peak removal rate [um/s].
            #[serde(skip_serializing_if = "Option::is_none")]
            pub peak_rate_um_s: Option<Real>,
            /// Gaussian: cut-off radius [sigma] (default 4, at least 3.5).
            #[serde(skip_serializing_if = "Option::is_none")]
            pub cutoff_sigma: Option<Real>,
            /// Hertz: contact radius [mm] (with `peak_pressure_kpa`).
            #[serde(skip_serializing_if = "Option::is_none")]
            pub contact_radius_mm: Option<Real>,
            /// Hertz: peak pressure [kPa].
            #[serde(skip_serializing_if = "Option::is_none")]
            pub peak_pressure_kpa: Option<Real>,
            /// Hertz or flat: normal force [N] (Hertz: with the tool radius and elastic constants).
            #[serde(skip_serializing_if = "Option::is_none")]
            pub force_n: Option<Real>,
            /// Hertz: radius of the spherical tool [mm].
            #[serde(skip_serializing_if = "Option::is_none")]
            pub tool_radius_mm: Option<Real>,
            /// Hertz: Young's modulus of the tool [MPa].
            #[serde(skip_serializing_if = "Option::is_none")]
            pub tool_modulus_mpa: Option<Real>,
            /// Hertz: Poisson's ratio of the tool [-].
            #[serde(skip_serializing_if = "Option::is_none")]
            pub tool_poisson: Option<Real>,
            /// Hertz: Young's modulus of the part [MPa].
            #[serde(skip_serializing_if = "Option::is_none")]
            pub part_modulus_mpa: Option<Real>,
            /// Hertz: Poisson's ratio of the part [-].
            #[serde(skip_serializing_if = "Option::is_none")]
            pub part_poisson: Option<Real>,
            /// Flat: disc radius [mm].
            #[serde(skip_serializing_if = "Option::is_none")]
            pub radius_mm: Option<Real>,
            /// Flat: uniform pressure [kPa] (or `force_n`).
            #[serde(skip_serializing_if = "Option::is_none")]
            pub pressure_kpa: Option<Real>,
            /// Preston coefficient [m²/N] (hertz and flat).
            #[serde(skip_serializing_if = "Option::is_none")]
            pub preston_m2_n: Option<Real>,
            /// Relative speed from a spindle turning the tool about its axis [rpm].
            #[serde(skip_serializing_if = "Option::is_none")]
            pub spindle_rpm: Option<Real>,
            /// A constant relative speed, independent of the feed [mm/s].
            #[serde(skip_serializing_if = "Option::is_none")]
            pub relative_speed_mm_s: Option<Real>,
            $($(#[$fmeta])* pub $field: $ty,)*
        }

        impl $name {
            /// The tool keys alone.
            pub fn tool_spec(&self) -> ToolSpec {
                ToolSpec {
                    footprint: self.footprint.clone(),
                    sigma_mm: self.sigma_mm,
                    peak_rate_um_s: self.peak_rate_um_s,
                    cutoff_sigma: self.cutoff_sigma,
                    contact_radius_mm: self.contact_radius_mm,
                    peak_pressure_kpa: self.peak_pressure_kpa,
                    force_n: self.force_n,
                    tool_radius_mm: self.tool_radius_mm,
                    tool_modulus_mpa: self.tool_modulus_mpa,
                    tool_poisson: self.tool_poisson,
                    part_modulus_mpa: self.part_modulus_mpa,
                    part_poisson: self.part_poisson,
                    radius_mm: self.radius_mm,
                    pressure_kpa: self.pressure_kpa,
                    preston_m2_n: self.preston_m2_n,
                    spindle_rpm: self.spindle_rpm,
                    relative_speed_mm_s: self.relative_speed_mm_s,
                }
            }
        }
    };
}

with_tool_keys!(
    /// The tool of a `burnish removal` request (`"tool": {...}`), units in the key names.
    ToolSpec {}
);

with_tool_keys!(
    /// `[process]` of the experiment file: the tool keys of [`ToolSpec`], the removal grid and the feed
    /// scheduling. The section is absent from the default experiment.
    ProcessSection {
        /// Removal grid spacing [mm]; default: the tool radius / 20 (sigma / 10 for the Gaussian).
        #[serde(skip_serializing_if = "Option::is_none")]
        pub resolution_mm: Option<Real>,
        /// Feed scheduling target: `"uniform"` (with `depth_um`); absent with `target_file`, or no
        /// scheduling.
        #[serde(skip_serializing_if = "Option::is_none")]
        pub target: Option<String>,
        /// Uniform target depth [um].
        #[serde(skip_serializing_if = "Option::is_none")]
        pub depth_um: Option<Real>,
        /// A measured error map on the removal grid (JSON `{"depth_um": [[nx] x ny]}`), relative to the
        /// experiment file; removed up to a constant.
        #[serde(skip_serializing_if = "Option::is_none")]
        pub target_file: Option<std::path::PathBuf>,
        /// Feed bounds of the scheduler `[min, max]` [mm/s].
        #[serde(
            skip_serializing_if = "Option::is_none",
            deserialize_with = "crate::exact::option::<_, 2>"
        )]
        pub feed_mm_s: Option<[Real; 2]>,
        /// Smoothness weight of the scheduler (relative, see [`super::ScheduleOptions::smoothness`]).
        #[serde(skip_serializing_if = "Option::is_none")]
        pub smoothness: Option<Real>,
        /// Scheduling passes (each re-simulates and corrects the last); default 1.
        #[serde(skip_serializing_if = "Option::is_none")]
        pub iterations: Option<usize>,
    }
);

impl ProcessSection {
    /// The removal grid spacing [m]: `resolution_mm`, or the tool radius / 20.
    ///
    /// # Errors
    /// [`Error::Config`] for a non-positive or non-finite `resolution_mm`, or a tool error.
    pub fn resolution(&self) -> Result<Real> {
        let tool = self.tool_spec().tool()?;
        match self.resolution_mm {
            Some(r) if r.is_finite() && r > 0.0 && r <= MAX_TOOL_RADIUS_MM => Ok(r * 1e-3),
            Some(r) if r > MAX_TOOL_RADIUS_MM => Err(Error::config(
                "process.resolution_mm",
                format!(
                    "{} mm is beyond {} mm, coarser than any tool",
                    crate::error::num(r),
                    crate::error::num(MAX_TOOL_RADIUS_MM)
                ),
            )),
            Some(r) => Err(Error::config(
                "process.resolution_mm",
                format!("must be positive and finite, got {}", crate::error::num(r)),
            )),
            None => Ok(default_resolution(&tool)),
        }
    }

    /// The feed-scheduling options, if the section asks for scheduling (`target` or `target_file`).
    ///
    /// # Errors
    /// [`Error::Config`] for an unknown `target`, a missing or non-positive `depth_um`, both `target`
    /// and `target_file`, or bad feed bounds.
    pub fn schedule_target(&self) -> Result<Option<ScheduleTarget>> {
        match (&self.target, &self.target_file) {
            (Some(_), Some(_)) => Err(Error::config(
                "process.target",
                "give either target = \"uniform\" or target_file, not both",
            )),
            (Some(t), None) if t == "uniform" => match self.depth_um {
                Some(d) if d.is_finite() && d > 0.0 && d <= MAX_DEPTH_UM => {
                    Ok(Some(ScheduleTarget::Uniform(d * 1e-6)))
                }
                Some(d) if d > MAX_DEPTH_UM => Err(Error::config(
                    "process.depth_um",
                    format!(
                        "{} um is beyond {} um, deeper than any polishing or grinding pass",
                        crate::error::num(d),
                        crate::error::num(MAX_DEPTH_UM)
                    ),
                )),
                other => Err(Error::config(
                    "process.depth_um",
                    match other {
                        Some(d) => format!(
                            "target = \"uniform\" needs a positive depth_um, got {}",
                            crate::error::num(d)
                        ),
                        None => "target = \"uniform\" needs a positive depth_um; none is given"
                            .to_string(),
                    },
                )),
            },
            (Some(t), None) => Err(Error::config(
                "process.target",
                format!("must be \"uniform\" (or use target_file), got \"{t}\""),
            )),
            (None, Some(f)) => Ok(Some(ScheduleTarget::File(f.clone()))),
            (None, None) => Ok(None),
        }
    }

    /// Feed bounds [m/s] from `feed_mm_s` (or `default` [m/s]).
    ///
    /// # Errors
    /// [`Error::Config`] unless `0 < min <= max`, both finite.
    pub fn feed_bounds(&self, default: [Real; 2]) -> Result<[Real; 2]> {
        match self.feed_mm_s {
            None => Ok(default),
            Some(b) => feed_bounds_m_s("process.feed_mm_s", b),
        }
    }
}

/// Largest tool or footprint radius a process key may give [mm] (a 10 m tool is beyond any polishing
/// or grinding cell; larger values are typing errors or overflow tests).
pub const MAX_TOOL_RADIUS_MM: Real = 1e4;

/// Smallest tool or footprint radius a process key may give [mm] (a micrometre).
pub const MIN_TOOL_RADIUS_MM: Real = 1e-3;

/// Largest feed a scheduler may use [mm/s] (100 m/s: beyond any arm's TCP speed).
pub const MAX_FEED_MM_S: Real = 1e5;

/// Largest uniform target depth [um] (100 mm: far beyond any polishing or grinding pass).
pub const MAX_DEPTH_UM: Real = 1e5;

/// What the experiment's scheduler aims for.
#[derive(Debug, Clone, PartialEq)]
pub enum ScheduleTarget {
    /// A uniform depth [m].
    Uniform(Real),
    /// A measured error map in a file (as written in the experiment file).
    File(std::path::PathBuf),
}

/// Feed bounds in mm/s from a request or file, checked, in m/s.
///
/// # Errors
/// [`Error::Config`] naming `key` unless `0 < min <= max`, both finite.
pub fn feed_bounds_m_s(key: &str, b: [Real; 2]) -> Result<[Real; 2]> {
    if b.iter().all(|v| v.is_finite() && *v > 0.0) && b[0] <= b[1] {
        if b[1] > MAX_FEED_MM_S {
            return Err(Error::config(
                key,
                format!(
                    "the largest feed, {} mm/s, is beyond {} mm/s, faster than any arm",
                    crate::error::num(b[1]),
                    crate::error::num(MAX_FEED_MM_S)
                ),
            ));
        }
        Ok([b[0] * 1e-3, b[1] * 1e-3])
    } else {
        Err(Error::config(
            key,
            format!(
                "must be [min, max] with 0 < min <= max, got [{}, {}]",
                crate::error::num(b[0]),
                crate::error::num(b[1])
            ),
        ))
    }
}

/// The default grid spacing of a tool [m]: its tool radius / 20, which is sigma / 10 for the Gaussian.
pub fn default_resolution(tool: &dyn RemovalModel) -> Real {
    tool.tool_radius() / 20.0
}

impl ToolSpec {
    /// Refuses values beyond any polishing or grinding tool (a 1e300 `sigma_mm` gave a 1x1 grid and a
    /// "coverage" of 1, a 1e300 `peak_rate_um_s` a removal of 1e299 um, with exit 0): each key has a
    /// ceiling in the unit of its name, far above real tools, so that only nonsense is refused.
    /// Signs and zeros are left to the footprint's own checks, which name the domain.
    fn check_magnitudes(&self) -> Result<()> {
        let keys = [
            ("sigma_mm", self.sigma_mm, MAX_TOOL_RADIUS_MM, "mm"),
            (
                "contact_radius_mm",
                self.contact_radius_mm,
                MAX_TOOL_RADIUS_MM,
                "mm",
            ),
            (
                "tool_radius_mm",
                self.tool_radius_mm,
                MAX_TOOL_RADIUS_MM,
                "mm",
            ),
            ("radius_mm", self.radius_mm, MAX_TOOL_RADIUS_MM, "mm"),
            ("cutoff_sigma", self.cutoff_sigma, 100.0, "sigma"),
            ("peak_rate_um_s", self.peak_rate_um_s, 1e6, "um/s"),
            ("peak_pressure_kpa", self.peak_pressure_kpa, 1e8, "kPa"),
            ("pressure_kpa", self.pressure_kpa, 1e8, "kPa"),
            ("force_n", self.force_n, 1e7, "N"),
            ("tool_modulus_mpa", self.tool_modulus_mpa, 1e7, "MPa"),
            ("part_modulus_mpa", self.part_modulus_mpa, 1e7, "MPa"),
            ("preston_m2_n", self.preston_m2_n, 1e-3, "m²/N"),
            ("spindle_rpm", self.spindle_rpm, 1e6, "rpm"),
            ("relative_speed_mm_s", self.relative_speed_mm_s, 1e6, "mm/s"),
        ];
        for (key, v, max, unit) in keys {
            // A radius below a micrometre would set a default resolution that no grid can hold; say
            // so here, by the key the user wrote, not by the resolution it was turned into.
            if let Some(v) = v
                && unit == "mm"
                && v > 0.0
                && v < MIN_TOOL_RADIUS_MM
            {
                return Err(Error::config(
                    key,
                    format!(
                        "{} mm is below {} mm, smaller than any tool",
                        crate::error::num(v),
                        crate::error::num(MIN_TOOL_RADIUS_MM)
                    ),
                ));
            }
            if let Some(v) = v
                && v.abs() > max
            {
                return Err(Error::config(
                    key,
                    format!(
                        "{} {unit} is beyond {} {unit}, more than any tool",
                        crate::error::num(v),
                        crate::error::num(max)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The SI tool.
    ///
    /// # Errors
    /// [`Error::Config`] naming the key of a missing, conflicting or out-of-domain value.
    pub fn tool(&self) -> Result<Tool> {
        self.check_magnitudes()?;
        let need = |key: &str, v: Option<Real>| {
            v.ok_or_else(|| {
                Error::config(key, format!("needed by footprint \"{}\"", self.footprint))
            })
        };
        let forbid = |keys: &[(&str, Option<Real>)]| -> Result<()> {
            match keys.iter().find(|(_, v)| v.is_some()) {
                Some((k, _)) => Err(Error::config(
                    *k,
                    format!("does not apply to footprint \"{}\"", self.footprint),
                )),
                None => Ok(()),
            }
        };
        let hertz_keys = [
            ("contact_radius_mm", self.contact_radius_mm),
            ("peak_pressure_kpa", self.peak_pressure_kpa),
            ("tool_radius_mm", self.tool_radius_mm),
            ("tool_modulus_mpa", self.tool_modulus_mpa),
            ("tool_poisson", self.tool_poisson),
            ("part_modulus_mpa", self.part_modulus_mpa),
            ("part_poisson", self.part_poisson),
        ];
        let gauss_keys = [
            ("sigma_mm", self.sigma_mm),
            ("peak_rate_um_s", self.peak_rate_um_s),
            ("cutoff_sigma", self.cutoff_sigma),
        ];
        let flat_keys = [
            ("radius_mm", self.radius_mm),
            ("pressure_kpa", self.pressure_kpa),
        ];
        let footprint = match self.footprint.as_str() {
            "gaussian" => {
                forbid(&hertz_keys)?;
                forbid(&flat_keys)?;
                forbid(&[("force_n", self.force_n)])?;
                Footprint::Gaussian {
                    sigma: need("sigma_mm", self.sigma_mm)? * 1e-3,
                    peak_rate: need("peak_rate_um_s", self.peak_rate_um_s)? * 1e-6,
                    cutoff_sigma: self.cutoff_sigma.unwrap_or(GAUSSIAN_DEFAULT_CUTOFF_SIGMA),
                }
            }
            "hertz" => {
                forbid(&gauss_keys)?;
                forbid(&flat_keys)?;
                match (self.contact_radius_mm, self.peak_pressure_kpa, self.force_n) {
                    (Some(a), Some(p0), None) => {
                        forbid(&hertz_keys[2..])?;
                        Footprint::Hertz {
                            contact_radius: a * 1e-3,
                            peak_pressure: p0 * 1e3,
                        }
                    }
                    (None, None, Some(f)) => Footprint::hertz_from_force(
                        f,
                        need("tool_radius_mm", self.tool_radius_mm)? * 1e-3,
                        Elastic {
                            modulus: need("tool_modulus_mpa", self.tool_modulus_mpa)? * 1e6,
                            poisson: need("tool_poisson", self.tool_poisson)?,
                        },
                        Elastic {
                            modulus: need("part_modulus_mpa", self.part_modulus_mpa)? * 1e6,
                            poisson: need("part_poisson", self.part_poisson)?,
                        },
                    )?,
                    _ => {
                        return Err(Error::config(
                            "footprint",
                            "hertz needs contact_radius_mm and peak_pressure_kpa, or force_n \
                             with tool_radius_mm, tool_modulus_mpa, tool_poisson, \
                             part_modulus_mpa and part_poisson",
                        ));
                    }
                }
            }
            "flat" => {
                forbid(&gauss_keys)?;
                forbid(&hertz_keys)?;
                let radius = need("radius_mm", self.radius_mm)? * 1e-3;
                let pressure = match (self.pressure_kpa, self.force_n) {
                    (Some(p), None) => p * 1e3,
                    (None, Some(f)) => {
                        if !(f.is_finite() && f > 0.0) {
                            return Err(Error::config(
                                "force_n",
                                format!(
                                    "must be positive and finite, got {}",
                                    crate::error::num(f)
                                ),
                            ));
                        }
                        f / (std::f64::consts::PI * radius * radius)
                    }
                    _ => {
                        return Err(Error::config(
                            "footprint",
                            "flat needs either pressure_kpa or force_n",
                        ));
                    }
                };
                Footprint::Flat { radius, pressure }
            }
            other => {
                return Err(Error::config(
                    "footprint",
                    format!("must be \"gaussian\", \"hertz\" or \"flat\", got \"{other}\""),
                ));
            }
        };
        let speed = match (self.spindle_rpm, self.relative_speed_mm_s) {
            (Some(_), Some(_)) => {
                return Err(Error::config(
                    "spindle_rpm",
                    "give either spindle_rpm or relative_speed_mm_s, not both",
                ));
            }
            (Some(rpm), None) => RelativeSpeed::Spindle(rpm * std::f64::consts::TAU / 60.0),
            (None, Some(v)) => RelativeSpeed::Fixed(v * 1e-3),
            (None, None) => RelativeSpeed::Feed,
        };
        Tool::new(footprint, speed, self.preston_m2_n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(text: &str) -> ToolSpec {
        toml::from_str(text).unwrap()
    }

    #[test]
    fn units_are_converted_to_si() {
        let t = spec("footprint = \"gaussian\"\nsigma_mm = 2.0\npeak_rate_um_s = 1.5")
            .tool()
            .unwrap();
        assert_eq!(
            *t.footprint(),
            Footprint::Gaussian {
                sigma: 2e-3,
                peak_rate: 1.5e-6,
                cutoff_sigma: GAUSSIAN_DEFAULT_CUTOFF_SIGMA
            }
        );
        let t = spec(
            "footprint = \"flat\"\nradius_mm = 10.0\nforce_n = 31.41592653589793\n\
             preston_m2_n = 1e-13\nspindle_rpm = 60.0",
        )
        .tool()
        .unwrap();
        let Footprint::Flat { radius, pressure } = *t.footprint() else {
            panic!()
        };
        assert_eq!(radius, 0.01);
        assert!((pressure - 1e5).abs() < 1e-9);
        let RelativeSpeed::Spindle(w) = t.relative_speed() else {
            panic!()
        };
        assert!((w - std::f64::consts::TAU).abs() < 1e-15);
    }

    #[test]
    fn conflicts_and_gaps_name_the_key() {
        let e = spec("footprint = \"gaussian\"\nsigma_mm = 2.0")
            .tool()
            .unwrap_err();
        assert!(e.to_string().starts_with("peak_rate_um_s"), "{e}");
        let e = spec("footprint = \"gaussian\"\nsigma_mm = 2.0\npeak_rate_um_s = 1\nradius_mm = 3")
            .tool()
            .unwrap_err();
        assert!(
            e.to_string().starts_with("radius_mm: does not apply"),
            "{e}"
        );
        let e = spec("footprint = \"disc\"").tool().unwrap_err();
        assert!(e.to_string().contains("\"disc\""), "{e}");
        let e = toml::from_str::<ProcessSection>("footprint = \"flat\"\nradius = 3")
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown field `radius`"), "{e}");
    }

    #[test]
    fn default_resolution_is_a_tenth_of_sigma() {
        let p: ProcessSection =
            toml::from_str("footprint = \"gaussian\"\nsigma_mm = 2.0\npeak_rate_um_s = 1").unwrap();
        assert!((p.resolution().unwrap() - 2e-4).abs() < 1e-18);
        assert_eq!(p.schedule_target().unwrap(), None);
    }

    #[test]
    fn a_bad_uniform_depth_is_shown_as_written() {
        // It printed Rust's `Some(0.0)` and `None`.
        let base =
            "footprint = \"gaussian\"\nsigma_mm = 2.0\npeak_rate_um_s = 1\ntarget = \"uniform\"\n";
        let p: ProcessSection = toml::from_str(&format!("{base}depth_um = 0.0")).unwrap();
        let e = p.schedule_target().unwrap_err().to_string();
        assert!(e.ends_with("needs a positive depth_um, got 0"), "{e}");
        let p: ProcessSection = toml::from_str(base).unwrap();
        let e = p.schedule_target().unwrap_err().to_string();
        assert!(e.ends_with("none is given"), "{e}");
    }
}
