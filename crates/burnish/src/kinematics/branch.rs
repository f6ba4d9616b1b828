//! Branch continuity along a path: among the IK solutions of a pose, the one that moves the arm least
//! from the previous configuration, measured by the largest single-joint change (L-infinity). Summed
//! distances can prefer a flipped branch where one joint swings far while the others barely move; the
//! L-infinity measure cannot.

use crate::math::{DOF, Joints, Real};

/// The chosen continuation of a branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchChoice {
    /// Index into the solution list.
    pub index: usize,
    /// The largest single-joint change [rad].
    pub step: Real,
    /// The joint (0-based) that makes that change.
    pub joint: usize,
}

/// The largest single-joint change between two configurations [rad] and the joint (0-based) making it.
#[inline]
pub fn linf_step(a: &Joints, b: &Joints) -> (Real, usize) {
    let mut best = (0.0, 0);
    for i in 0..DOF {
        let d = (a[i] - b[i]).abs();
        if d > best.0 {
            best = (d, i);
        }
    }
    best
}

/// The solution nearest `previous` in the L-infinity sense; ties go to the smaller Euclidean distance.
/// `None` for an empty list.
pub fn nearest(solutions: &[Joints], previous: &Joints) -> Option<BranchChoice> {
    let mut best: Option<(BranchChoice, Real)> = None;
    for (index, q) in solutions.iter().enumerate() {
        let (step, joint) = linf_step(q, previous);
        let l2 = (q - previous).norm_squared();
        let better = match &best {
            None => true,
            Some((b, bl2)) => step < b.step - 1e-12 || (step <= b.step + 1e-12 && l2 < *bl2),
        };
        if better {
            best = Some((BranchChoice { index, step, joint }, l2));
        }
    }
    best.map(|(b, _)| b)
}
