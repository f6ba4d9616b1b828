//! The polishing process: material removal on the part, its uniformity, and feed scheduling for a
//! target removal (issue 13).
//!
//! - [`model`]: tool models behind the [`RemovalModel`] seam: Preston's law `dh/dt = k_p p v` with the
//!   footprints Gaussian (a measured tool influence function), Hertz (a sphere on a flat) and flat (a
//!   disc), and the relative speed from the feed, a fixed speed or a spindle.
//! - [`config`]: the `[process]` keys (mm, um, kPa, rpm in the key names) and their SI conversion.
//! - [`surface`]: a plane grid, a point surface (mesh vertices with normals), the timed TCP samples.
//! - [`simulate`]: depth = time integral of the removal rate along the executed TCP trajectory.
//! - [`metrics`]: uniformity over the covered area minus a tool radius: mean, PV, RMS, ripple, coverage.
//! - [`schedule`]: the feed along a path that makes the removal match a target (bounded least
//!   squares with smoothness), and the feed profile along `s` as the upper bound for timing.
//! - [`plan`]: the removal of a planned motion: the surface of a plan (mesh vertices or a grid
//!   around the contacts), each method's removal from its joint samples, the feed along any tool path.
//! - [`lsq`]: bounded, smoothed least squares on an operator known through its products.
//! - [`raster`]: a boustrophedon raster on the plane grid, the path the JSON tool schedules.
//! - [`request`]: the `burnish removal` request and response.
//!
//! Depths are in metres inside, like everything else; the request and summary keys say `_um`.

pub mod config;
pub mod lsq;
pub mod metrics;
pub mod model;
pub mod plan;
pub mod raster;
pub mod request;
pub mod schedule;
pub mod simulate;
pub mod surface;

pub use config::{ProcessSection, ToolSpec};
pub use metrics::{
    Passes, Region, Uniformity, UniformitySummary, plane_region, points_region, uniformity_plane,
    uniformity_points,
};
pub use model::{Contact, Elastic, Footprint, GaussianKernel, RelativeSpeed, RemovalModel, Tool};
pub use plan::{
    EvaluateOptions, MethodRemoval, PathContacts, PathSchedule, RemovalSummary, RemovalSurface,
    SurfaceKind, evaluate, evaluate_tcp, schedule_on_path, tcp_trajectory,
};
pub use schedule::{
    ExecutedResidual, FeedProfile, ResidualSummary, Schedule, ScheduleOptions, Target,
    schedule_feed,
};
pub use simulate::{DepthField, DepthMap, SimOptions, simulate_plane, simulate_points};
pub use surface::{PlaneGrid, PointSurface, TcpTrajectory};
