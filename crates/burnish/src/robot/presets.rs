//! Built-in robots, embedded as robot files so that the preset and the file format cannot drift apart.

use std::sync::OnceLock;

use super::Robot;

/// The IRB120 robot file, as shipped in `crates/burnish/robots/irb120.toml`.
pub const IRB120_TOML: &str = include_str!("../../robots/irb120.toml");

/// The IRB120 preset (see [`Robot::irb120`]), parsed once.
pub fn irb120() -> Robot {
    static CELL: OnceLock<Robot> = OnceLock::new();
    CELL.get_or_init(|| {
        // The embedded file is checked by the test suite: a failure here is a build defect, not user input.
        Robot::from_toml_str(IRB120_TOML).expect("embedded IRB120 robot file is valid")
    })
    .clone()
}
