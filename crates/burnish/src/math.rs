//! Scalar and geometric types, named tolerances and small numeric kernels shared by every module.
//!
//! Everything in the library is SI: metres, radians, seconds, kilograms. Millimetres and degrees appear
//! only in file formats and in names that say so (`radius_mm`).

use nalgebra::{
    Isometry3, Matrix3, Matrix6, SVector, Translation3, UnitQuaternion, Vector3, Vector6,
};

/// The scalar type of every computation.
pub type Real = f64;
/// A rigid transform (rotation + translation) [m].
pub type Pose = Isometry3<Real>;
/// The six joint coordinates of the arm [rad], or their derivatives [rad/s, rad/s², ...].
pub type Joints = SVector<Real, 6>;
/// A 6x6 matrix, e.g. the Jacobian (rows vx vy vz wx wy wz, columns joints 1..6).
pub type Mat6 = Matrix6<Real>;
/// A spatial vector with the linear part first: a twist (v [m/s], w [rad/s]) or an acceleration
/// (a [m/s²], alpha [rad/s²]).
pub type Spatial = Vector6<Real>;
/// A 3-vector [m, m/s, ...].
pub type Vec3 = Vector3<Real>;
/// A 3x3 matrix, usually a rotation.
pub type Mat3 = Matrix3<Real>;

/// Number of joints of the arms Burnish models.
pub const DOF: usize = 6;

/// Tolerance on positions for geometric checks (axes parallel, intersecting) [m].
pub const GEOMETRY_TOL: Real = 1e-9;
/// Tolerance on unit-vector comparisons (parallel axes, orthonormality) [-].
pub const DIRECTION_TOL: Real = 1e-9;
/// Slack on joint ranges: a solution this close outside a range still counts as inside [rad].
pub const RANGE_SLACK: Real = 1e-10;
/// Two IK solutions closer than this in every joint are the same solution [rad].
pub const SAME_SOLUTION_TOL: Real = 1e-9;
/// Tolerance used when accepting a user rotation matrix as orthonormal [-].
pub const ROTATION_TOL: Real = 1e-6;

/// Degrees to radians.
#[inline]
pub fn deg(x: Real) -> Real {
    x.to_radians()
}

/// Wraps an angle into (-pi, pi] [rad].
#[inline]
pub fn wrap_pi(x: Real) -> Real {
    let two_pi = std::f64::consts::TAU;
    let mut y = x % two_pi;
    if y <= -std::f64::consts::PI {
        y += two_pi;
    } else if y > std::f64::consts::PI {
        y -= two_pi;
    }
    y
}

// Cody-Waite split of pi/2 into a 32-bit head (so k * HEAD is exact for |k| < 2^21), a middle part
// and a tail. HEAD and MID are obtained by masking bits off the correctly rounded constant, so their
// sum is exactly FRAC_PI_2; TAIL is pi/2 - FRAC_PI_2 rounded to f64.
const PIO2_HEAD: Real = f64::from_bits(std::f64::consts::FRAC_PI_2.to_bits() & !0x1F_FFFF);
const PIO2_MID: Real = std::f64::consts::FRAC_PI_2 - PIO2_HEAD;
const PIO2_TAIL: Real = 6.123_233_995_736_766e-17;

// sin r = r + r^3 S(r^2), cos r = 1 - r^2/2 + r^4 C(r^2) on |r| <= pi/4: least-squares fits on
// Chebyshev nodes in 50-digit arithmetic (tools/refgen/fit_kernels.py); relative error below 2.3e-16.
const SIN_P: [Real; 6] = [
    -0.166_666_666_666_666_3,
    0.008_333_333_333_322_219,
    -0.000_198_412_698_296_822_16,
    2.755_731_365_532_928_5e-6,
    -2.505_075_316_100_445_7e-8,
    1.589_654_220_778_672_2e-10,
];
const COS_P: [Real; 6] = [
    0.041_666_666_666_666_595,
    -0.001_388_888_888_887_362,
    2.480_158_728_920_656_7e-5,
    -2.755_731_428_116_714_3e-7,
    2.087_571_449_318_443_4e-9,
    -1.135_923_037_716_418e-11,
];

/// Sine and cosine of a reduced argument `|r| <= pi/4`.
#[inline(always)]
fn sin_cos_kernel(r: Real) -> (Real, Real) {
    let r2 = r * r;
    let mut ps = SIN_P[5];
    let mut pc = COS_P[5];
    for i in (0..5).rev() {
        ps = ps * r2 + SIN_P[i];
        pc = pc * r2 + COS_P[i];
    }
    (r + r * r2 * ps, 1.0 - 0.5 * r2 + r2 * r2 * pc)
}

/// Cody-Waite reduction: `x = k pi/2 + r` with `|r| <= pi/4`; returns (k, r).
#[inline(always)]
fn reduce_half_pi(x: Real) -> (Real, Real) {
    let k = round_fast(x * std::f64::consts::FRAC_2_PI);
    (k, ((x - k * PIO2_HEAD) - k * PIO2_MID) - k * PIO2_TAIL)
}

/// Applies the quadrant `k` to the kernel values, branch-free: joint angles arrive in random quadrants,
/// and a mispredicted branch costs more than the whole polynomial.
#[inline(always)]
fn quadrant(k: Real, s: Real, c: Real) -> (Real, Real) {
    let ki = k as i64 as u64;
    // Odd quadrants swap: (s, c) -> (c, -s); quadrants 2 and 3 negate both.
    let swap = 0u64.wrapping_sub(ki & 1);
    let (sb, cb, nsb) = (s.to_bits(), c.to_bits(), (-s).to_bits());
    let neg = (ki & 2) << 62;
    let s1 = ((sb & !swap) | (cb & swap)) ^ neg;
    let c1 = ((cb & !swap) | (nsb & swap)) ^ neg;
    (Real::from_bits(s1), Real::from_bits(c1))
}

/// Sine and cosine of `x` [rad], within about one ulp of the standard library.
///
/// An inlineable kernel for the per-sample loops (libm's `sin` and `cos` are two calls): Cody-Waite
/// reduction by pi/2 in three parts, then fitted polynomials on [-pi/4, pi/4]. Arguments beyond 1e6 rad
/// and NaN go to the standard library.
#[inline]
pub fn sin_cos(x: Real) -> (Real, Real) {
    if !(x.abs() < 1e6) {
        return x.sin_cos();
    }
    let (k, r) = reduce_half_pi(x);
    let (s, c) = sin_cos_kernel(r);
    quadrant(k, s, c)
}

/// [`sin_cos`] of `N` angles at once, written lane by lane so that the compiler vectorises the
/// reduction and the polynomials.
#[inline(always)]
pub fn sin_cos_n<const N: usize>(x: &[Real; N]) -> ([Real; N], [Real; N]) {
    let mut k = [0.0; N];
    let mut s = [0.0; N];
    let mut c = [0.0; N];
    let mut wild = false;
    for i in 0..N {
        wild |= !(x[i].abs() < 1e6);
        (k[i], s[i]) = reduce_half_pi(x[i]);
    }
    if wild {
        for i in 0..N {
            (s[i], c[i]) = sin_cos(x[i]);
        }
        return (s, c);
    }
    for i in 0..N {
        (s[i], c[i]) = sin_cos_kernel(s[i]);
    }
    for i in 0..N {
        (s[i], c[i]) = quadrant(k[i], s[i], c[i]);
    }
    (s, c)
}

/// Adding and subtracting 1.5 * 2^52 rounds an f64 of magnitude below 2^51 to the nearest integer
/// (ties to even) without a libm call: baseline x86-64 has no rounding instruction.
const ROUND_MAGIC: Real = 6_755_399_441_055_744.0;

/// `x` rounded to the nearest integer (ties to even), for `|x| < 2^51`.
#[inline(always)]
pub fn round_fast(x: Real) -> Real {
    (x + ROUND_MAGIC) - ROUND_MAGIC
}

/// The largest integer not above `x`, for `|x| < 2^51`.
#[inline(always)]
pub fn floor_fast(x: Real) -> Real {
    let r = round_fast(x);
    if r > x { r - 1.0 } else { r }
}

/// The smallest integer not below `x`, for `|x| < 2^51`.
#[inline(always)]
pub fn ceil_fast(x: Real) -> Real {
    let r = round_fast(x);
    if r < x { r + 1.0 } else { r }
}

const TAN_PI_12: Real = 0.267_949_192_431_122_7;
const SQRT_3: Real = 1.732_050_807_568_877_2;
// atan(x) = x + x^3 P(x^2) on |x| <= tan(pi/12): least-squares fit on Chebyshev nodes in 50-digit
// arithmetic (tools/refgen/fit_kernels.py); relative error below 2.3e-16 in f64.
const ATAN_P: [Real; 8] = [
    -0.333_333_333_333_309_3,
    0.199_999_999_989_227_6,
    -0.142_857_141_196_746_92,
    0.111_110_986_774_175_65,
    -0.090_903_916_036_678_43,
    0.076_796_747_822_233_31,
    -0.064_856_239_896_091_71,
    0.044_469_004_832_898_784,
];

/// `P(u)` of the arctangent kernel, by Estrin's scheme: its longest chain is three multiply-adds
/// where Horner's has seven, and the IK's scalar calls wait on that chain. With `u <= tan²(pi/12)`
/// the terms fall fast, so the rounding is as good as Horner's (checked to 4 ulps in the tests).
#[inline(always)]
fn atan_poly(u: Real) -> Real {
    let u2 = u * u;
    let u4 = u2 * u2;
    let p01 = ATAN_P[0] + ATAN_P[1] * u;
    let p23 = ATAN_P[2] + ATAN_P[3] * u;
    let p45 = ATAN_P[4] + ATAN_P[5] * u;
    let p67 = ATAN_P[6] + ATAN_P[7] * u;
    (p01 + p23 * u2) + (p45 + p67 * u2) * u4
}

/// Four-quadrant arctangent of `y / x` [rad], within about two ulps of `f64::atan2`.
///
/// The analytic IK evaluates some thirty of these per pose, and libm's correctly rounded `atan2` is
/// several times slower than this inlineable kernel: reduction to [0, 1] by octant, to
/// [-tan(pi/12), tan(pi/12)] by `atan t = pi/6 + atan((t sqrt3 - 1) / (t + sqrt3))`, then a polynomial.
/// Zeros, infinities and NaN go to the standard library, so the special cases keep its semantics.
#[inline]
pub fn atan2(y: Real, x: Real) -> Real {
    let (ax, ay) = (x.abs(), y.abs());
    let (num, den, swapped) = if ay > ax {
        (ax, ay, true)
    } else {
        (ay, ax, false)
    };
    if !(den > 0.0 && den <= Real::MAX) {
        return y.atan2(x);
    }
    let t = num / den;
    let big = t > TAN_PI_12;
    let tr = if big {
        (t * SQRT_3 - 1.0) / (t + SQRT_3)
    } else {
        t
    };
    let u = tr * tr;
    let p = atan_poly(u);
    let mut r = tr + tr * u * p;
    if big {
        r += std::f64::consts::FRAC_PI_6;
    }
    if swapped {
        r = std::f64::consts::FRAC_PI_2 - r;
    }
    if x < 0.0 {
        r = std::f64::consts::PI - r;
    }
    r.copysign(y)
}

/// [`atan2`] of `N` pairs at once (`out[i] = atan2(y[i], x[i])`), branch-free per lane so that the
/// compiler vectorises it; special lanes (zeros, infinities, NaN) are redone by the standard library.
#[inline(always)]
pub fn atan2_n<const N: usize>(y: &[Real; N], x: &[Real; N], out: &mut [Real; N]) {
    atan2_slice(&y[..], &x[..], &mut out[..]);
}

/// [`atan2`] over slices of equal length (`out[i] = atan2(y[i], x[i])`), see [`atan2_n`].
#[inline(always)]
pub fn atan2_slice(y: &[Real], x: &[Real], out: &mut [Real]) {
    let n = out.len().min(x.len()).min(y.len());
    let (y, x, out) = (&y[..n], &x[..n], &mut out[..n]);
    let mut special = false;
    for i in 0..n {
        let (ax, ay) = (x[i].abs(), y[i].abs());
        let swapped = ay > ax;
        let num = if swapped { ax } else { ay };
        let den = if swapped { ay } else { ax };
        special |= !(den > 0.0 && den <= Real::MAX);
        // One division: t = num / den, or the shifted (t sqrt3 - 1) / (t + sqrt3) for t > tan(pi/12).
        let big = num > TAN_PI_12 * den;
        let top = if big { num * SQRT_3 - den } else { num };
        let bottom = if big { num + den * SQRT_3 } else { den };
        let tr = top / bottom;
        let u = tr * tr;
        let p = atan_poly(u);
        let mut r = tr + tr * u * p;
        r += if big {
            std::f64::consts::FRAC_PI_6
        } else {
            0.0
        };
        r = if swapped {
            std::f64::consts::FRAC_PI_2 - r
        } else {
            r
        };
        r = if x[i] < 0.0 {
            std::f64::consts::PI - r
        } else {
            r
        };
        out[i] = r.copysign(y[i]);
    }
    if special {
        for i in 0..n {
            let den = x[i].abs().max(y[i].abs());
            if !(den > 0.0 && den <= Real::MAX) {
                out[i] = y[i].atan2(x[i]);
            }
        }
    }
}

/// Rotation from roll-pitch-yaw angles [rad]: `Rz(yaw) * Ry(pitch) * Rx(roll)` (fixed axes X, Y, Z),
/// the convention of ROS and of `nalgebra::Rotation3::from_euler_angles`.
pub fn rotation_from_rpy(roll: Real, pitch: Real, yaw: Real) -> UnitQuaternion<Real> {
    UnitQuaternion::from_euler_angles(roll, pitch, yaw)
}

/// Builds a pose from a translation [m] and roll-pitch-yaw angles [rad].
pub fn pose_from_xyz_rpy(xyz: [Real; 3], rpy: [Real; 3]) -> Pose {
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        rotation_from_rpy(rpy[0], rpy[1], rpy[2]),
    )
}

/// Rotation about the unit axis `k` by the angle whose cosine and sine are `c`, `s` (Rodrigues).
#[inline]
pub fn rotation_about(k: &Vec3, c: Real, s: Real) -> Mat3 {
    let v = 1.0 - c;
    let (x, y, z) = (k.x, k.y, k.z);
    Mat3::new(
        c + x * x * v,
        x * y * v - z * s,
        x * z * v + y * s,
        y * x * v + z * s,
        c + y * y * v,
        y * z * v - x * s,
        z * x * v - y * s,
        z * y * v + x * s,
        c + z * z * v,
    )
}

/// Rotates `p` about the unit axis `k` by the angle with cosine `c` and sine `s` (Rodrigues).
#[inline]
pub fn rotate_vector(k: &Vec3, c: Real, s: Real, p: &Vec3) -> Vec3 {
    let kp = k.dot(p);
    p * c + k.cross(p) * s + k * (kp * (1.0 - c))
}

/// Angle between two rotations [rad], in [0, pi].
pub fn rotation_angle_between(a: &UnitQuaternion<Real>, b: &UnitQuaternion<Real>) -> Real {
    a.angle_to(b)
}

/// True if every element of the slice is finite.
#[inline]
pub fn all_finite(xs: &[Real]) -> bool {
    xs.iter().all(|x| x.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sin_cos_matches_std_to_an_ulp_or_two() {
        let mut worst: Real = 0.0;
        let n = 200_000;
        for i in 0..=n {
            let x = -40.0 + 80.0 * (i as Real) / (n as Real);
            let (s, c) = sin_cos(x);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
        }
        assert!(worst < 4e-16, "worst error {worst:e}");
        // Exactly representable multiples of pi/2 and the fallback path.
        let (s, c) = sin_cos(0.0);
        assert_eq!((s, c), (0.0, 1.0));
        let (s, c) = sin_cos(1e7);
        assert_eq!((s, c), 1e7f64.sin_cos());
        assert!(sin_cos(Real::NAN).0.is_nan());
    }

    #[test]
    fn atan2_matches_std_to_a_few_ulps() {
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as Real / (1u64 << 53) as Real * 2.0 - 1.0
        };
        let mut worst_ulps: Real = 0.0;
        for i in 0..400_000 {
            let scale = 10f64.powi(i % 9 - 4);
            let (y, x) = (next() * scale, next());
            let reference = y.atan2(x);
            let err = (atan2(y, x) - reference).abs();
            let ulp = (reference.abs().max(1e-300)) * Real::EPSILON;
            worst_ulps = worst_ulps.max(err / ulp.max(Real::MIN_POSITIVE));
        }
        assert!(worst_ulps < 4.0, "worst error {worst_ulps} ulps");
        for (y, x) in [
            (0.0, 0.0),
            (-0.0, 0.0),
            (0.0, -0.0),
            (-0.0, -0.0),
            (1.0, 0.0),
            (-1.0, 0.0),
            (0.0, -1.0),
            (-0.0, -1.0),
            (Real::INFINITY, 1.0),
            (1.0, Real::NEG_INFINITY),
        ] {
            assert_eq!(atan2(y, x), y.atan2(x), "atan2({y}, {x})");
        }
        assert!(atan2(Real::NAN, 1.0).is_nan() && atan2(1.0, Real::NAN).is_nan());
        // The batch form agrees with the scalar one lane by lane, special lanes included.
        let ys = [0.3, -0.0, 1.0, Real::NAN, -2.0, 0.0, 5.0, -1e-300];
        let xs = [0.7, -1.0, 0.0, 1.0, -3.0, 0.0, Real::INFINITY, 1.0];
        let mut out = [0.0; 8];
        atan2_n(&ys, &xs, &mut out);
        for i in 0..8 {
            let reference = atan2(ys[i], xs[i]);
            assert!(
                out[i] == reference || (out[i].is_nan() && reference.is_nan()),
                "lane {i}: {} vs {reference}",
                out[i]
            );
        }
    }

    #[test]
    fn batch_sin_cos_agrees_with_scalar() {
        let x = [0.1, -2.5, 7.0, 1e7, -0.0, 3.3];
        let (s, c) = sin_cos_n(&x);
        for i in 0..6 {
            assert_eq!((s[i], c[i]), sin_cos(x[i]));
        }
        let x = [0.4, 1.2, -3.0, 6.0];
        let (s, c) = sin_cos_n(&x);
        for i in 0..4 {
            assert_eq!((s[i], c[i]), sin_cos(x[i]));
        }
    }

    #[test]
    fn fast_rounding_agrees_with_std() {
        for i in -2000..2000 {
            let x = i as Real * 0.37 + 0.001;
            assert_eq!(round_fast(x), x.round_ties_even());
            assert_eq!(floor_fast(x), x.floor());
            assert_eq!(ceil_fast(x), x.ceil());
        }
        assert_eq!(floor_fast(-3.0), -3.0);
        assert_eq!(ceil_fast(3.0), 3.0);
    }

    #[test]
    fn wrap_pi_maps_into_half_open_interval() {
        use std::f64::consts::PI;
        assert!((wrap_pi(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_pi(-PI) - PI).abs() < 1e-12);
        assert!((wrap_pi(0.5) - 0.5).abs() < 1e-15);
        assert!((wrap_pi(-7.0) - (-7.0 + 2.0 * PI)).abs() < 1e-12);
    }

    #[test]
    fn rodrigues_agrees_with_nalgebra() {
        let k = Vec3::new(0.3, -0.5, 0.8).normalize();
        let th: Real = 0.77;
        let r = rotation_about(&k, th.cos(), th.sin());
        let reference = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(k), th);
        assert!((r - reference.matrix()).norm() < 1e-15);
        let p = Vec3::new(1.0, 2.0, -3.0);
        assert!((rotate_vector(&k, th.cos(), th.sin(), &p) - r * p).norm() < 1e-14);
    }
}
