//! Forward kinematics: the paper's Eq. 1-2 (product of the link transforms).

use nalgebra::{Quaternion, Translation3, UnitQuaternion};

use crate::math::{DOF, Joints, Mat3, Pose, Real, Vec3, sin_cos_n};
use crate::robot::chain::Canonical;
use crate::robot::{Link, Robot};

/// The kinematic kernel: the chain in its canonical modified-DH form (see
/// [`crate::robot::SerialChain`]), `base * prod_i MDH_i(q_i) * flange * tool`, in the form the
/// per-sample kernels (FK, Jacobian, IK set-up) run on. It is its own type, built from model data only,
/// so that nothing derived has to exist before the [`Robot`] that owns it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Kinematics {
    /// MDH frame 0 in the base frame (the identity for tables).
    pub(crate) base: Frame,
    /// `base` is exactly the identity.
    pub(crate) base_is_identity: bool,
    /// The MDH rows.
    pub(crate) links: [Link; DOF],
    /// The link twists, classified once.
    pub(crate) twists: [Twist; DOF],
    /// MDH frame 6 to the flange, `None` for the identity.
    pub(crate) flange_rt: Option<(Mat3, Vec3)>,
    /// MDH frame 6 to the TCP (flange, then tool), `None` for the identity.
    pub(crate) tool_rt: Option<(Mat3, Vec3)>,
}

/// A pose as rotation matrix and translation, `None` for the exact identity.
fn rt(p: &Pose) -> Option<(Mat3, Vec3)> {
    if *p == Pose::identity() {
        None
    } else {
        Some((
            *p.rotation.to_rotation_matrix().matrix(),
            p.translation.vector,
        ))
    }
}

impl Kinematics {
    /// The kernel of a canonical form with the TCP at `flange_from_tool`.
    pub(crate) fn new(c: &Canonical, flange_from_tool: &Pose) -> Self {
        let base = match rt(&c.base) {
            None => Frame::IDENTITY,
            Some((r, t)) => Frame::IDENTITY.compose(&r, &t),
        };
        // Keep the table robots' tool exactly as given: composing with an identity flange would
        // round it.
        let tip = if c.flange == Pose::identity() {
            *flange_from_tool
        } else {
            c.flange * flange_from_tool
        };
        Kinematics {
            base,
            base_is_identity: c.base == Pose::identity(),
            links: c.links,
            twists: c.links.map(|l| Twist::of(l.alpha)),
            flange_rt: rt(&c.flange),
            tool_rt: rt(&tip),
        }
    }

    /// The axis of every joint and a point on it, in the base frame, and the TCP frame.
    #[inline(always)]
    pub(crate) fn axes_and_tool(&self, q: &Joints) -> ([Vec3; DOF], [Vec3; DOF], Frame) {
        let mut axes = [Vec3::zeros(); DOF];
        let mut points = [Vec3::zeros(); DOF];
        let flange = walk(
            self,
            q,
            |i, z, p| {
                axes[i] = *z;
                points[i] = *p;
            },
            |_, _| {},
        );
        (axes, points, tool_frame(self, &flange))
    }
}

/// A frame as its three axes (columns of the rotation) and its origin, in the base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Frame {
    pub x: Vec3,
    pub y: Vec3,
    pub z: Vec3,
    pub p: Vec3,
}

impl Frame {
    pub(crate) const IDENTITY: Frame = Frame {
        x: Vec3::new(1.0, 0.0, 0.0),
        y: Vec3::new(0.0, 1.0, 0.0),
        z: Vec3::new(0.0, 0.0, 1.0),
        p: Vec3::new(0.0, 0.0, 0.0),
    };

    #[inline]
    pub(crate) fn rotation(&self) -> Mat3 {
        Mat3::from_columns(&[self.x, self.y, self.z])
    }

    /// The frame as a pose: the rotation as a unit quaternion by [`quaternion_of`].
    #[inline]
    pub(crate) fn to_pose(self) -> Pose {
        Pose::from_parts(
            Translation3::from(self.p),
            UnitQuaternion::new_unchecked(quaternion_of(&self.x, &self.y, &self.z)),
        )
    }

    /// This frame composed with a fixed transform given as rotation `r` and translation `t`.
    #[inline]
    pub(crate) fn compose(&self, r: &Mat3, t: &Vec3) -> Frame {
        let m = self.rotation();
        let rr = m * r;
        Frame {
            x: rr.column(0).into(),
            y: rr.column(1).into(),
            z: rr.column(2).into(),
            p: self.p + m * t,
        }
    }
}

/// The quaternion of the rotation with columns `x`, `y`, `z`: Shepperd's method, bit for bit what
/// `nalgebra::UnitQuaternion::from_rotation_matrix` gives, without its branches.
///
/// The method divides by the largest of `4 w^2, 4 x^2, 4 y^2, 4 z^2` (chosen by the trace and the
/// diagonal). nalgebra branches on that choice; for joint configurations in no particular order (a
/// workspace scan, a batch from Python) the branch is a coin toss, and a mispredicted branch costs
/// about as much as the square root. Here the choice is an index: the radicand's terms, the three
/// numerators and the slots they go to are picked from small tables, with the same operations in the
/// same order as nalgebra's branch for that case (`a - b` is `a + (-b)` exactly).
#[inline(always)]
pub(crate) fn quaternion_of(x: &Vec3, y: &Vec3, z: &Vec3) -> Quaternion<Real> {
    // m[row][col] = column col's row entry.
    let (m00, m01, m02) = (x.x, y.x, z.x);
    let (m10, m11, m12) = (x.y, y.y, z.y);
    let (m20, m21, m22) = (x.z, y.z, z.z);
    let tr = m00 + m11 + m22;
    let not_w = !(tr > 0.0) as usize;
    let not_x = !(m00 > m11 && m00 > m22) as usize;
    let not_y = !(m11 > m22) as usize;
    // 0: w largest, 1: x, 2: y, 3: z (nalgebra's order of tests).
    let case = not_w * (1 + not_x * (1 + not_y));
    // The radicand ((a + b) + c) + d of each case: tr + 1, then 1 + m_ii - m_jj - m_kk.
    let terms = [
        [m00, m11, m22, 1.0],
        [1.0, m00, -m11, -m22],
        [1.0, m11, -m00, -m22],
        [1.0, m22, -m00, -m11],
    ][case];
    let denom = (((terms[0] + terms[1]) + terms[2]) + terms[3]).sqrt() * 2.0;
    let (p1, p2, p3) = (m21 - m12, m02 - m20, m10 - m01);
    let (s1, s2, s3) = (m01 + m10, m02 + m20, m12 + m21);
    let nums = [[p1, p2, p3], [p1, s1, s2], [p2, s1, s3], [p3, s2, s3]][case];
    // The slots (w, x, y, z) the three ratios fill: all but the case's own.
    let slots = [[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]][case];
    let mut wxyz = [0.0; 4];
    wxyz[case] = 0.25 * denom;
    for (slot, num) in slots.into_iter().zip(nums) {
        wxyz[slot] = num / denom;
    }
    Quaternion::new(wxyz[0], wxyz[1], wxyz[2], wxyz[3])
}

/// Walks the canonical MDH chain from the base to link frame 6 (the paper's Eq. 1-2).
///
/// `on_joint(i, axis, point)` is called with the axis of joint `i` (0-based) and a point on it, both in
/// the base frame, before the joint turns; `on_frame(i, frame)` with link frame `i+1` after it. The
/// composition multiplies the rotation columns directly (about 30 multiplications per link) instead of
/// forming 4x4 products, so the compiler keeps the whole chain in registers.
#[inline(always)]
pub(crate) fn walk<J, F>(k: &Kinematics, q: &Joints, on_joint: J, on_frame: F) -> Frame
where
    J: FnMut(usize, &Vec3, &Vec3),
    F: FnMut(usize, &Frame),
{
    // From a constant identity the compiler folds the first link's products with 0 and 1.
    if k.base_is_identity {
        walk_from(k, Frame::IDENTITY, q, on_joint, on_frame)
    } else {
        walk_from(k, k.base, q, on_joint, on_frame)
    }
}

#[inline(always)]
fn walk_from<J, F>(
    k: &Kinematics,
    base: Frame,
    q: &Joints,
    mut on_joint: J,
    mut on_frame: F,
) -> Frame
where
    J: FnMut(usize, &Vec3, &Vec3),
    F: FnMut(usize, &Frame),
{
    let mut f = base;
    let links = &k.links;
    // All six sines and cosines first, as one vectorisable batch: they do not depend on the chain.
    let mut theta = [0.0; DOF];
    for i in 0..DOF {
        theta[i] = q[i] + links[i].theta_offset;
    }
    let (sin, cos) = sin_cos_n(&theta);
    for i in 0..DOF {
        // RotX(alpha_{i-1}) TransX(a_{i-1})
        let (y, z) = twist(k.twists[i], &f.y, &f.z);
        let p = if links[i].a != 0.0 {
            f.p + f.x * links[i].a
        } else {
            f.p
        };
        on_joint(i, &z, &p);
        // RotZ(theta_i) TransZ(d_i)
        let (s, c) = (sin[i], cos[i]);
        let x = f.x * c + y * s;
        let y = y * c - f.x * s;
        let p = if links[i].d != 0.0 {
            p + z * links[i].d
        } else {
            p
        };
        f = Frame { x, y, z, p };
        on_frame(i, &f);
    }
    f
}

/// A link twist `RotX(alpha)` applied to the y and z axes of a frame. Industrial tables almost always
/// twist by 0 or +-90 deg, where the rotation is a signed swap: no multiplications at all.
#[inline(always)]
fn twist(t: Twist, y: &Vec3, z: &Vec3) -> (Vec3, Vec3) {
    match t {
        Twist::Zero => (*y, *z),
        Twist::Plus90 => (*z, -y),
        Twist::Minus90 => (-z, *y),
        Twist::Half => (-y, -z),
        Twist::General(ca, sa) => (y * ca + z * sa, z * ca - y * sa),
    }
}

/// The link twist `alpha`, classified once at construction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Twist {
    Zero,
    Plus90,
    Minus90,
    Half,
    General(Real, Real),
}

impl Twist {
    /// Classifies `alpha` [rad]; only exact multiples of 90 deg (as read from a file in degrees, or
    /// within 1e-15 rad of one) take the fast forms.
    pub(crate) fn of(alpha: Real) -> Twist {
        use std::f64::consts::{FRAC_PI_2, PI};
        let near = |x: Real| (alpha - x).abs() < 1e-15;
        if alpha == 0.0 {
            Twist::Zero
        } else if near(FRAC_PI_2) {
            Twist::Plus90
        } else if near(-FRAC_PI_2) {
            Twist::Minus90
        } else if near(PI) || near(-PI) {
            Twist::Half
        } else {
            Twist::General(alpha.cos(), alpha.sin())
        }
    }
}

/// The TCP frame for link frame 6.
#[inline(always)]
pub(crate) fn tool_frame(k: &Kinematics, f6: &Frame) -> Frame {
    match &k.tool_rt {
        None => *f6,
        Some((r, t)) => f6.compose(r, t),
    }
}

/// The flange frame for link frame 6.
#[inline(always)]
pub(crate) fn flange_frame(k: &Kinematics, f6: &Frame) -> Frame {
    match &k.flange_rt {
        None => *f6,
        Some((r, t)) => f6.compose(r, t),
    }
}

/// Every frame along the chain at one configuration, for drawing and for exports.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkFrames {
    /// The chain's frame 0 (the canonical MDH frame before joint 1; the base frame for tables).
    pub base: Pose,
    /// Joint frames 1..6 in the base frame (index 0 is frame 1): z along joint `i`'s axis, origin on
    /// it (the canonical modified-DH frames; for an MDH table, its own link frames).
    pub links: [Pose; DOF],
    /// The flange frame in the base frame.
    pub flange: Pose,
    /// The TCP frame in the base frame.
    pub tool: Pose,
}

impl Robot {
    /// The TCP pose in the base frame for joint coordinates `q` [rad] (Eq. 2, then the tool transform).
    ///
    /// Non-finite `q` gives a non-finite pose; check inputs at the boundary with
    /// [`crate::error::check_finite`].
    ///
    /// # Example
    /// ```
    /// use burnish::{Robot, Joints};
    /// use std::f64::consts::PI;
    /// let robot = Robot::irb120();
    /// let q = Joints::from([PI / 6.0, PI / 3.0, PI / 4.0, PI / 2.0, PI / 3.0, PI / 4.0]);
    /// let p = robot.forward(&q).translation.vector * 1e3; // mm
    /// // The paper's Eq. 9: (154.1186, 160.9804, 80.3997) mm.
    /// assert!((p.x - 154.1186).abs() < 5e-5 && (p.y - 160.9804).abs() < 5e-5);
    /// ```
    // Always inlined: called once per sample in the hot loops, and the call (with the pose returned
    // through memory) costs as much as a link of the chain.
    #[inline(always)]
    pub fn forward(&self, q: &Joints) -> Pose {
        let flange = walk(&self.kin, q, |_, _, _| {}, |_, _| {});
        tool_frame(&self.kin, &flange).to_pose()
    }

    /// The TCP pose as a homogeneous 4x4 matrix `[R p; 0 0 0 1]` (translation in metres): the same
    /// chain walk as [`Robot::forward`] without the conversion of the rotation to a quaternion (what
    /// array front ends such as the Python package hand out).
    #[inline]
    pub fn forward_matrix(&self, q: &Joints) -> nalgebra::Matrix4<Real> {
        let f = tool_frame(&self.kin, &walk(&self.kin, q, |_, _, _| {}, |_, _| {}));
        let mut m = nalgebra::Matrix4::identity();
        m.fixed_view_mut::<3, 1>(0, 0).copy_from(&f.x);
        m.fixed_view_mut::<3, 1>(0, 1).copy_from(&f.y);
        m.fixed_view_mut::<3, 1>(0, 2).copy_from(&f.z);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&f.p);
        m
    }

    /// The flange pose in the base frame [m] (link frame 6 of a modified-DH table, DH frame 6 of a
    /// standard-DH one, the URDF tip link of a chain).
    #[inline]
    pub fn forward_flange(&self, q: &Joints) -> Pose {
        let f = walk(&self.kin, q, |_, _, _| {}, |_, _| {});
        flange_frame(&self.kin, &f).to_pose()
    }

    /// The six joint frames (z along the joint axis, origin on it), the flange and the TCP frame in
    /// the base frame, for drawing any chain.
    pub fn link_frames(&self, q: &Joints) -> LinkFrames {
        let mut links = [Pose::identity(); DOF];
        let f = walk(&self.kin, q, |_, _, _| {}, |i, f| links[i] = f.to_pose());
        LinkFrames {
            base: self.kin.base.to_pose(),
            links,
            flange: flange_frame(&self.kin, &f).to_pose(),
            tool: tool_frame(&self.kin, &f).to_pose(),
        }
    }

    /// The axis of every joint and a point on it, in the base frame, and the TCP frame.
    #[inline(always)]
    pub(crate) fn axes_and_tool(&self, q: &Joints) -> ([Vec3; DOF], [Vec3; DOF], Frame) {
        self.kin.axes_and_tool(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    /// nalgebra's quaternion of the same columns.
    fn nalgebra_of(x: &Vec3, y: &Vec3, z: &Vec3) -> Quaternion<Real> {
        let r = Rotation3::from_matrix_unchecked(Mat3::from_columns(&[*x, *y, *z]));
        *UnitQuaternion::from_rotation_matrix(&r).quaternion()
    }

    fn bits(q: &Quaternion<Real>) -> [u64; 4] {
        [q.w, q.i, q.j, q.k].map(|v| v.to_bits())
    }

    #[test]
    fn quaternion_of_is_nalgebras_bit_for_bit_in_every_case() {
        // Rotations by angles up to a half turn about axes in every direction: the trace and each
        // diagonal entry take their turn as the largest, so all four of Shepperd's cases occur.
        let mut seen = [0usize; 4];
        let mut rng = crate::analysis::workspace::SplitMix64::new(0x2545_F491_4F6C_DD1D);
        let mut uniform = move || rng.uniform();
        for _ in 0..20_000 {
            let axis = Vec3::new(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5);
            if axis.norm() < 1e-3 {
                continue;
            }
            let angle = std::f64::consts::PI * (2.0 * uniform() - 1.0);
            let r = Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle);
            let m = r.matrix();
            let (x, y, z) = (m.column(0).into(), m.column(1).into(), m.column(2).into());
            let ours = quaternion_of(&x, &y, &z);
            assert_eq!(bits(&ours), bits(&nalgebra_of(&x, &y, &z)), "{m}");
            let (m00, m11, m22) = (m[(0, 0)], m[(1, 1)], m[(2, 2)]);
            let case = if m00 + m11 + m22 > 0.0 {
                0
            } else if m00 > m11 && m00 > m22 {
                1
            } else if m11 > m22 {
                2
            } else {
                3
            };
            seen[case] += 1;
        }
        assert!(seen.iter().all(|&n| n > 1000), "cases seen: {seen:?}");
        // Exact half turns and the identity (ties between diagonal entries).
        for (x, y, z) in [
            (Vec3::x(), Vec3::y(), Vec3::z()),
            (Vec3::x(), -Vec3::y(), -Vec3::z()),
            (-Vec3::x(), Vec3::y(), -Vec3::z()),
            (-Vec3::x(), -Vec3::y(), Vec3::z()),
        ] {
            assert_eq!(
                bits(&quaternion_of(&x, &y, &z)),
                bits(&nalgebra_of(&x, &y, &z))
            );
        }
        // A NaN entry gives NaN everywhere, as in nalgebra (the sign of a NaN carries nothing).
        let nan = quaternion_of(&Vec3::new(Real::NAN, 0.0, 0.0), &Vec3::y(), &Vec3::z());
        assert!([nan.w, nan.i, nan.j, nan.k].iter().all(|v| v.is_nan()));
    }
}
