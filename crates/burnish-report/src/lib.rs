//! Burnish's outputs for people and controllers: SVG plots, exports (CSV, ROS JointTrajectory JSON,
//! ABB RAPID) and the self-contained HTML report. Everything here consumes sampled states; nothing here
//! plans.

#![deny(missing_docs)]

pub mod export;
pub mod plots;
