//! The paper's own numbers, and where Burnish departs from the paper (paper-notes.md), in one place
//! so that the CLI, the summary and the report say the same thing.

use crate::error::Result;
use crate::math::{Real, pose_from_xyz_rpy};
use crate::path::{Handedness, Helix, Placement, ToolOrientation};
use crate::robot::Robot;
use crate::timing::{Profile, TimeLaw, Timing};

/// The paper's default experiment (Section 3): helix radius [m].
pub const HELIX_RADIUS_M: Real = 0.100;
/// Helix pitch [m].
pub const HELIX_PITCH_M: Real = 0.060;
/// Nodes (one turn, see departure 6).
pub const NODES: usize = 71;
/// Speed along the helix axis [m/s].
pub const AXIAL_SPEED_M_S: Real = 0.002;
/// The workpiece frame origin in the base frame (Eq. 11) [m].
pub const WORKPIECE_XYZ_M: [Real; 3] = [0.2, 0.3, 0.4];
/// The paper's time between nodes as printed [s] (Burnish: 30 / 70 = 0.4286 s, departure 6).
pub const PAPER_NODE_INTERVAL_S: Real = 0.4258;

/// The paper's energies (Figs. 10-11) as printed in "watt-hours", most likely joules (departure 9),
/// and their ratios to the baseline: (method, energy, ratio to "no interpolation").
pub const PAPER_ENERGY: [(&str, Real, Real); 3] = [
    ("no interpolation (LSPB baseline)", 646.252_75, 1.000),
    ("quintic polynomial", 805.163_37, 1.246),
    ("quintic B-spline", 630.004_82, 0.975),
];

/// One place where Burnish departs from the paper.
#[derive(Debug, Clone, Copy)]
pub struct Departure {
    /// The paper's item (equation, figure or section).
    pub paper: &'static str,
    /// What the paper says or does.
    pub paper_says: &'static str,
    /// What Burnish does instead, and why.
    pub burnish: &'static str,
}

/// Where Burnish departs from the paper, numbered as in paper-notes.md.
pub const DEPARTURES: [Departure; 11] = [
    Departure {
        paper: "Eq. 9",
        paper_says: "a_z = +0.4830",
        burnish: "a_z = -0.4830: the product of the Table 1 transforms; the printed matrix is not a rotation",
    },
    Departure {
        paper: "Eq. 2",
        paper_says: "element formulas (garbled: p_x twice, terms missing)",
        burnish: "forward kinematics as the product of the Eq. 1 link transforms, which reproduces Eq. 9",
    },
    Departure {
        paper: "Eq. 3-8",
        paper_says: "divide by sin(theta5)",
        burnish: "subproblem IK defined at the wrist singularity: q4 kept from the seed (or 0), q6 takes the rest; all 8 branches",
    },
    Departure {
        paper: "Eq. 17",
        paper_says: "w_z = 2 pi / (p / pi) and v_x = w r sin, v_y = w r cos",
        burnish: "twist from the path derivative and the time law: zero angular velocity for a constant tool orientation, v_x = -w r sin, v_y = w r cos",
    },
    Departure {
        paper: "Eq. 20",
        paper_says: "xdd = 0 at constant speed",
        burnish: "exact second derivative of the path: a centripetal acceleration v^2 / r towards the helix axis",
    },
    Departure {
        paper: "Eq. 10 / Sec. 3",
        paper_says: "phi from 0 to 2p (two turns) with 2n+1 nodes; 71 nodes, 0.4258 s apart",
        burnish: "one turn, 71 nodes, 60 mm / 70 / 2 mm/s = 0.4286 s apart (turns = 2 gives the Eq. 10 reading)",
    },
    Departure {
        paper: "Table 2",
        paper_says: "joint values of helix nodes",
        burnish: "used only as an IK check: its helix advances 30 mm per turn, not the p = 60 mm helix",
    },
    Departure {
        paper: "Sec. 2.3",
        paper_says: "continuity up to the fifth derivative",
        burnish: "a quintic B-spline with simple interior knots is C4 and the piecewise quintic is C2; Burnish measures the jumps",
    },
    Departure {
        paper: "Figs. 10-11",
        paper_says: "646.25 / 805.16 / 630.00 watt-hours",
        burnish: "energies in joules (watt-hours are impossible for a 0.25 kW robot over a minute); compared by ratio",
    },
    Departure {
        paper: "Figs. 10-11",
        paper_says: "RobotStudio 6.08 motor model (not public)",
        burnish: "explicit RNEA plus drive-train model; every IRB120 drive-train number is an assumption",
    },
    Departure {
        paper: "Sec. 3",
        paper_says: "\"no interpolation\" in RobotStudio",
        burnish: "a controller-style baseline: linear joint segments with parabolic blends (LSPB) through the same nodes at the same times",
    },
];

/// The default experiment's path and timing for `robot`: the helix of Section 3 (r = 100 mm,
/// p = 60 mm, one turn, counter-clockwise) in the Eq. 11 workpiece frame, the tool orientation of the
/// robot's home pose, and 2 mm/s along the helix axis at a constant rate.
///
/// # Errors
/// None for the built-in numbers; the `Result` is that of the constructors.
pub fn default_helix(robot: &Robot) -> Result<(Helix, Timing)> {
    let frame = pose_from_xyz_rpy(WORKPIECE_XYZ_M, [0.0; 3]);
    let placement = Placement {
        base_from_workpiece: frame,
        orientation: ToolOrientation::Home.in_base(robot, &frame),
    };
    let helix = Helix::new(
        HELIX_RADIUS_M,
        HELIX_PITCH_M,
        1.0,
        0.0,
        Handedness::Right,
        placement,
    )?;
    let timing = TimeLaw::AxialSpeed(AXIAL_SPEED_M_S).timing(&helix, Profile::Constant)?;
    Ok((helix, timing))
}
