//! Rigid-body dynamics and the drive-train energy model.
