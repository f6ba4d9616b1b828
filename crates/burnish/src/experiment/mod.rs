//! The experiment, end to end, as a library: the configuration ([`Config`], TOML or any serde
//! format, units in the key names), its checked setup ([`Setup`]), the run ([`run`]: nodes, every
//! interpolation method sampled and measured, energy, the sensitivity study, the workspace cloud),
//! and the typed result ([`Plan`]) whose [`Summary`] is `summary.json`.
//!
//! The CLI (`burnish plan`), the report and exports (`burnish-report`) and the Python package
//! (`burnish.plan`) all render from a [`Plan`]; nothing reads the summary back.
//!
//! ```
//! use burnish::experiment::{Config, run, NoProgress};
//! let plan = run(Config::paper(), &NoProgress)?;
//! let summary = plan.summary();
//! assert_eq!(summary.nodes.count, 71);
//! assert!((summary.duration_s - 30.0).abs() < 1e-12);
//! assert!(plan.violating_methods().is_empty());
//! # Ok::<(), burnish::Error>(())
//! ```

pub mod bounds;
pub mod config;
pub mod findings;
mod methods;
mod run;
pub mod schedule;
pub mod summary;

pub use config::{Config, EnergyPlan, ProcessSetup, ScheduleRequest, Setup};
pub use methods::{
    BuiltMethod, DEFAULT_LIMIT_CHECK_PERIOD_S, DEFAULT_SAMPLE_PERIOD_S, MethodKind, MethodOptions,
    MethodResult, Setting, build_method, compare, measure,
};
pub use run::{NoProgress, Plan, Progress, StageTimes, WorkspaceCheck, run, run_setup};
pub use summary::Summary;
