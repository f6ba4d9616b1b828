//! The time scaling a TOPP solve produces: `s(t)` piece by piece between grid points, in closed form.
//!
//! On a grid segment `[s_i, s_i + D]` the path acceleration is affine in the path parameter,
//! `sdd = u_i + w_i (s - s_i)` (the jerk-limited solution; `w_i = 0` for the second-order one, whose
//! `sdd` is constant on a segment). With `sigma = s - s_i` this is the linear ODE `sigma'' = u + w sigma`,
//! whose solution from `(sigma, sigma') = (0, sd_i)` is, with `z = w tau²`,
//!
//! `sigma(tau) = u tau² C(z) + sd_i tau S(z)`, `sigma'(tau) = u tau S(z) + sd_i Ch(z)`,
//!
//! `S(z) = sinh(sqrt z) / sqrt z`, `C(z) = (cosh(sqrt z) - 1) / z`, `Ch(z) = cosh(sqrt z)` (their
//! trigonometric forms for `z < 0`, power series near 0), and `sddd = w sd`. Rest-to-rest jerk-limited
//! scalings start and end with a segment of constant `sddd` in time instead (`s` cubic in `t`), because
//! from rest an affine `sdd(s)` would never leave (`sigma = 0` solves the ODE).

use crate::math::Real;
use crate::timing::{PathTime, TimeScaling};

/// How one segment advances.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Piece {
    /// `sdd = u + w (s - s_i)`.
    Affine { u: Real, w: Real },
    /// `s = s_i + sd_i tau + a tau²/2 + c tau³/6`.
    #[allow(dead_code)] // the rest segments of the jerk-limited solution (next commit)
    Cubic { a: Real, c: Real },
}

/// A piecewise time scaling from a TOPP solve; implements [`TimeScaling`].
#[derive(Debug, Clone)]
pub struct PathScaling {
    /// Grid points (N + 1) [unit of s].
    pub(crate) s: Vec<Real>,
    /// Time at each grid point (N + 1) [s].
    pub(crate) t: Vec<Real>,
    /// Path speed at each grid point (N + 1) [unit of s / s].
    pub(crate) sd: Vec<Real>,
    /// One piece per segment (N).
    pub(crate) pieces: Vec<Piece>,
}

/// `1/(2n+1)!` for n = 0..8.
const INV_ODD_FACT: [Real; 9] = [
    1.0,
    0.16666666666666666,
    0.008333333333333333,
    0.0001984126984126984,
    2.7557319223985893e-06,
    2.505210838544172e-08,
    1.6059043836821613e-10,
    7.647163731819816e-13,
    2.8114572543455206e-15,
];
/// `1/(2n)!` for n = 0..9.
const INV_EVEN_FACT: [Real; 10] = [
    1.0,
    0.5,
    0.041666666666666664,
    0.001388888888888889,
    2.48015873015873e-05,
    2.755731922398589e-07,
    2.08767569878681e-09,
    1.1470745597729725e-11,
    4.779477332387385e-14,
    1.5619206968586225e-16,
];

/// `S(z)`, `C(z)`, `Ch(z)` (see the module docs), by series for `|z| < 1` (error below 1e-16).
#[inline]
fn scs(z: Real) -> (Real, Real, Real) {
    if z.abs() < 1.0 {
        // Horner in z over n = 8..0; the 9th terms are below 1/17! < 3e-15.
        let (mut s, mut c, mut ch) = (0.0, 0.0, 0.0);
        for n in (0..9).rev() {
            s = s * z + INV_ODD_FACT[n];
            c = c * z + INV_EVEN_FACT[n + 1];
            ch = ch * z + INV_EVEN_FACT[n];
        }
        (s, c, ch)
    } else if z > 0.0 {
        let r = z.sqrt();
        let (sh, chv) = (r.sinh(), r.cosh());
        (sh / r, (chv - 1.0) / z, chv)
    } else {
        let r = (-z).sqrt();
        let (sn, cs) = r.sin_cos();
        (sn / r, (1.0 - cs) / (-z), cs)
    }
}

impl Piece {
    /// `(sigma, sd, sdd, sddd)` at `tau` after the segment start, with start speed `sd0`.
    #[inline]
    pub(crate) fn eval(&self, sd0: Real, tau: Real) -> (Real, Real, Real, Real) {
        match *self {
            Piece::Affine { u, w } => {
                if w == 0.0 {
                    let sd = sd0 + u * tau;
                    (tau * (sd0 + 0.5 * u * tau), sd, u, 0.0)
                } else {
                    let (s, c, ch) = scs(w * tau * tau);
                    let sigma = u * tau * tau * c + sd0 * tau * s;
                    let sd = u * tau * s + sd0 * ch;
                    (sigma, sd, u + w * sigma, w * sd)
                }
            }
            Piece::Cubic { a, c } => (
                tau * (sd0 + tau * (0.5 * a + tau * c / 6.0)),
                sd0 + tau * (a + 0.5 * c * tau),
                a + c * tau,
                c,
            ),
        }
    }
}

impl PathScaling {
    /// The segment containing time `t` (clamped).
    #[inline]
    /// Scalings of consecutive path pieces joined into one: piece `k` starts at parameter
    /// `parts[k].0` and where the one before it ends in time. Each must end where the next starts and
    /// at the speed it starts with (at rest at a corner); the shared grid point is kept once.
    pub(crate) fn concat(parts: &[(Real, &PathScaling)]) -> PathScaling {
        let points: usize = parts.iter().map(|(_, p)| p.s.len()).sum();
        let (mut s, mut t, mut sd) = (
            Vec::with_capacity(points),
            Vec::with_capacity(points),
            Vec::with_capacity(points),
        );
        let mut pieces = Vec::with_capacity(points);
        let mut t0 = 0.0;
        for (k, (s0, p)) in parts.iter().enumerate() {
            let skip = usize::from(k > 0);
            for i in skip..p.s.len() {
                s.push(s0 + p.s[i]);
                t.push(t0 + p.t[i]);
                sd.push(p.sd[i]);
            }
            pieces.extend_from_slice(&p.pieces);
            t0 += p.t[p.t.len() - 1];
        }
        PathScaling { s, t, sd, pieces }
    }

    pub(crate) fn segment_at(&self, t: Real) -> usize {
        let n = self.pieces.len();
        self.t.partition_point(|&x| x <= t).clamp(1, n) - 1
    }

    /// The grid points [unit of s].
    pub fn grid(&self) -> &[Real] {
        &self.s
    }

    /// The times at the grid points [s].
    pub fn grid_times(&self) -> &[Real] {
        &self.t
    }

    /// The path speed at the grid points [unit of s / s].
    pub fn grid_speeds(&self) -> &[Real] {
        &self.sd
    }

    /// The time after the start of segment `i` at which it has advanced by `sigma`.
    fn tau_at(&self, i: usize, sigma: Real) -> Real {
        let h = self.t[i + 1] - self.t[i];
        let sd0 = self.sd[i];
        // At the grid point itself, also from rest (where the formula below would give 0 / 0).
        if sigma <= 0.0 {
            return 0.0;
        }
        if let Piece::Affine { u, w } = self.pieces[i]
            && w == 0.0
        {
            // sigma = sd0 tau + u tau²/2, in the form without cancellation.
            let disc = (sd0 * sd0 + 2.0 * u * sigma).max(0.0);
            let den = sd0 + disc.sqrt();
            return if den > 0.0 {
                (2.0 * sigma / den).clamp(0.0, h)
            } else {
                h
            };
        }
        // sigma(tau) is increasing on [0, h]: Newton from the chord, kept inside a shrinking bracket.
        let d = self.s[i + 1] - self.s[i];
        let (mut lo, mut hi) = (0.0, h);
        let mut tau = h * (sigma / d).clamp(0.0, 1.0);
        for _ in 0..60 {
            let (f, fd, _, _) = self.pieces[i].eval(sd0, tau);
            let r = f - sigma;
            if r > 0.0 {
                hi = tau;
            } else {
                lo = tau;
            }
            if r.abs() <= 1e-15 * d.max(Real::MIN_POSITIVE) || hi - lo <= 1e-15 * h {
                break;
            }
            let next = tau - r / fd;
            tau = if fd > 0.0 && next > lo && next < hi {
                next
            } else {
                0.5 * (lo + hi)
            };
        }
        tau
    }
}

impl TimeScaling for PathScaling {
    fn length(&self) -> Real {
        self.s[self.s.len() - 1]
    }

    fn duration(&self) -> Real {
        self.t[self.t.len() - 1]
    }

    #[inline]
    fn at(&self, t: Real) -> PathTime {
        self.at_segment(self.segment_at(t), t)
    }

    fn time_at(&self, s: Real) -> Real {
        let n = self.pieces.len();
        let s = s.clamp(self.s[0], self.s[n]);
        if s >= self.s[n] {
            return self.t[n];
        }
        let i = self.s.partition_point(|&x| x <= s).clamp(1, n) - 1;
        self.t[i] + self.tau_at(i, s - self.s[i])
    }
}

impl PathScaling {
    /// [`TimeScaling::at`] on segment `i`, which must contain `t` (or be the first or last segment).
    #[inline]
    pub(crate) fn at_segment(&self, i: usize, t: Real) -> PathTime {
        let tau = (t - self.t[i]).clamp(0.0, self.t[i + 1] - self.t[i]);
        let (sigma, sd, sdd, sddd) = self.pieces[i].eval(self.sd[i], tau);
        PathTime {
            s: (self.s[i] + sigma).min(self.s[i + 1]),
            sd: sd.max(0.0),
            sdd,
            sddd,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_and_closed_forms_agree() {
        for &z in &[-0.999, -0.5, -1e-3, 0.0, 1e-6, 0.3, 0.999] {
            let (s, c, ch) = scs(z);
            let (s2, c2, ch2) = if z > 0.0 {
                let r: Real = Real::sqrt(z);
                (r.sinh() / r, (r.cosh() - 1.0) / z, r.cosh())
            } else if z < 0.0 {
                let r: Real = Real::sqrt(-z);
                (r.sin() / r, (1.0 - r.cos()) / -z, r.cos())
            } else {
                (1.0, 0.5, 1.0)
            };
            // The closed forms lose digits to cancellation near 0 (C), the series does not.
            assert!((s - s2).abs() < 1e-15, "{z}: S {s} {s2}");
            assert!(
                (c - c2).abs() < 1e-9 * (1.0 + 1.0 / z.abs().max(1e-9)).min(1e3),
                "{z}: C {c} {c2}"
            );
            assert!((ch - ch2).abs() < 1e-15, "{z}: Ch {ch} {ch2}");
        }
    }

    #[test]
    fn affine_piece_solves_its_ode() {
        for &(u, w, sd0) in &[
            (0.7, 3.0, 0.4),
            (-0.2, -5.0, 1.1),
            (0.0, 40.0, 0.3),
            (1.5, 0.0, 0.0),
        ] {
            let p = Piece::Affine { u, w };
            let h = 1e-4;
            for k in 1..20 {
                let tau = 0.05 * k as Real;
                let (s0, _, _, _) = p.eval(sd0, tau - h);
                let (s1, sd1, sdd1, sddd1) = p.eval(sd0, tau);
                let (s2, _, sdd2, _) = p.eval(sd0, tau + h);
                // Finite differences, relative to the magnitudes (w = 40 grows like e^(6 tau)).
                let scale = 1.0 + s1.abs() + sd1.abs() + sdd1.abs() + sddd1.abs();
                assert!(((s2 - s0) / (2.0 * h) - sd1).abs() < 1e-7 * scale);
                assert!(((s2 - 2.0 * s1 + s0) / (h * h) - sdd1).abs() < 1e-5 * scale);
                assert!((sdd1 - (u + w * s1)).abs() < 1e-12 * scale);
                let (_, _, sdd0, _) = p.eval(sd0, tau - h);
                assert!(((sdd2 - sdd0) / (2.0 * h) - sddd1).abs() < 1e-6 * scale);
            }
        }
    }
}
