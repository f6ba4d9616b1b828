//! Measuring trajectories instead of eyeballing plots: rate maxima, integrated squared jerk, the
//! "sawtooth" of the paper's Fig. 6b-c, continuity at the nodes, TCP deviation from the ideal path,
//! and limit violations on the continuous trajectory.

pub mod deviation;
pub mod limits;
pub mod metrics;
pub mod workspace;

pub use deviation::{Deviation, tcp_deviation};
pub use limits::{LimitKind, Violation, check_limits};
pub use metrics::{Continuity, RateMetrics, continuity_at_nodes, rate_metrics};
pub use workspace::{PathInWorkspace, path_in_workspace, sample_workspace};
