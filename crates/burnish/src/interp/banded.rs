//! Banded LU factorisation with partial pivoting, for the B-spline collocation system.
//!
//! Two forms of the same algorithm (LAPACK `dgbtrf`/`dgbtrs`, the same row interchanges):
//! - [`BandMatrix`] + [`BandLu`]: the matrix stored, factorised once, then any number of solves with
//!   any number of right-hand sides each.
//! - [`solve_by_rows`] / [`solve_by_rows_in`]: the rows are produced one at a time inside the
//!   elimination and never stored, the right-hand sides of all channels are eliminated alongside and
//!   kept in registers, and only the upper factor is kept (compactly) for the back substitution. This
//!   is what the B-spline fit uses: on 1e6 nodes memory traffic, not arithmetic, is the cost.
//!
//! The stored form uses LAPACK's `gbtrf` layout (Golub & Van Loan, *Matrix Computations*, 4th ed., §4.3.5;
//! LAPACK Users' Guide, "band storage"): an `n x n` matrix with `kl` sub- and `ku` super-diagonals is
//! kept column by column in `ldab = 2 kl + ku + 1` slots per column. Element `A(i, j)` lives in slot
//! `kl + ku + i - j` of column `j`; the first `kl` slots of every column are the room the row
//! interchanges of partial pivoting need for fill-in (the upper factor grows to `kl + ku`
//! super-diagonals). Factorising costs `O(n kl (kl + ku))` and every right-hand side `O(n (2 kl + ku))`.
//!
//! Pivoting is not optional here: the rows that impose end derivatives make the collocation matrix
//! lose total positivity, so elimination without row interchanges can meet tiny or zero pivots.
//!
//! ```
//! use burnish::interp::banded::BandMatrix;
//! // Tridiagonal [2 -1 0; -1 2 -1; 0 -1 2] x = b, two right-hand sides (row-major, 3 x 2).
//! let mut a = BandMatrix::zeros(3, 1, 1)?;
//! for i in 0..3 {
//!     a.set(i, i, 2.0)?;
//!     if i > 0 {
//!         a.set(i, i - 1, -1.0)?;
//!         a.set(i - 1, i, -1.0)?;
//!     }
//! }
//! let lu = a.factor()?;
//! let mut b = [1.0, 0.0, 0.0, 0.0, 1.0, 4.0];
//! lu.solve(&mut b, 2)?;
//! assert!((b[0] - 1.0).abs() < 1e-14 && (b[1] - 1.0).abs() < 1e-14);
//! # Ok::<(), burnish::Error>(())
//! ```

use std::sync::mpsc::Receiver;
use std::thread::Scope;

use crate::error::{Error, Result};
use crate::math::Real;

/// A pivot is treated as zero when its magnitude is at most this multiple of the largest magnitude in
/// its column of the original matrix [-]: rounding alone produces pivots of that relative size when
/// the matrix is singular, so such a factor would be meaningless.
pub const SINGULAR_PIVOT_TOL: Real = 4.0 * Real::EPSILON;

/// A square band matrix in LAPACK `gbtrf` storage, with room for the fill-in of partial pivoting.
#[derive(Debug, Clone, PartialEq)]
pub struct BandMatrix {
    n: usize,
    kl: usize,
    ku: usize,
    ldab: usize,
    /// Column-major, `ldab` slots per column; `A(i, j)` at `j * ldab + kl + ku + i - j`.
    ab: Vec<Real>,
}

impl BandMatrix {
    /// An `n x n` zero matrix with `kl` sub-diagonals and `ku` super-diagonals.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] if `n` is zero or the storage size overflows.
    pub fn zeros(n: usize, kl: usize, ku: usize) -> Result<BandMatrix> {
        if n == 0 {
            return Err(Error::invalid("band matrix", "size must be at least 1"));
        }
        let ldab = kl
            .checked_mul(2)
            .and_then(|x| x.checked_add(ku))
            .and_then(|x| x.checked_add(1));
        let len = ldab.and_then(|l| l.checked_mul(n));
        match (ldab, len) {
            (Some(ldab), Some(len)) => Ok(BandMatrix {
                n,
                kl,
                ku,
                ldab,
                ab: vec![0.0; len],
            }),
            _ => Err(Error::invalid(
                "band matrix",
                format!("storage for n = {n}, kl = {kl}, ku = {ku} overflows"),
            )),
        }
    }

    /// Number of rows (and columns).
    pub fn size(&self) -> usize {
        self.n
    }

    /// Number of sub-diagonals `kl`.
    pub fn lower_bandwidth(&self) -> usize {
        self.kl
    }

    /// Number of super-diagonals `ku` of the matrix as given (before fill-in).
    pub fn upper_bandwidth(&self) -> usize {
        self.ku
    }

    /// True if `(i, j)` is inside the matrix and its band (`j - ku <= i <= j + kl`).
    #[inline]
    pub fn in_band(&self, i: usize, j: usize) -> bool {
        i < self.n && j < self.n && i <= j + self.kl && j <= i + self.ku
    }

    #[inline(always)]
    fn slot(&self, i: usize, j: usize) -> usize {
        j * self.ldab + self.kl + self.ku + i - j
    }

    /// Element `(i, j)`; zero outside the band or the matrix.
    pub fn get(&self, i: usize, j: usize) -> Real {
        if self.in_band(i, j) {
            self.ab[self.slot(i, j)]
        } else {
            0.0
        }
    }

    /// Sets element `(i, j)`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] if `(i, j)` lies outside the band or the matrix.
    pub fn set(&mut self, i: usize, j: usize, value: Real) -> Result<()> {
        if !self.in_band(i, j) {
            return Err(self.outside(i, j));
        }
        let s = self.slot(i, j);
        self.ab[s] = value;
        Ok(())
    }

    /// Sets `A(i, first_col + c) = values[c]` for every `c`: one row segment at once.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] if any of those elements lies outside the band or the matrix.
    #[inline]
    pub fn set_row(&mut self, i: usize, first_col: usize, values: &[Real]) -> Result<()> {
        if values.is_empty() {
            return Ok(());
        }
        let last = first_col + values.len() - 1;
        if !(self.in_band(i, first_col) && self.in_band(i, last)) {
            let j = if self.in_band(i, first_col) {
                last
            } else {
                first_col
            };
            return Err(self.outside(i, j));
        }
        // Along a row the slot index advances by ldab - 1 per column.
        let stride = self.ldab - 1;
        let start = self.slot(i, first_col);
        for (c, v) in values.iter().enumerate() {
            self.ab[start + c * stride] = *v;
        }
        Ok(())
    }

    fn outside(&self, i: usize, j: usize) -> Error {
        Error::invalid(
            "band matrix",
            format!(
                "element ({i}, {j}) is outside the {n} x {n} matrix with kl = {kl}, ku = {ku}",
                n = self.n,
                kl = self.kl,
                ku = self.ku
            ),
        )
    }

    /// `y = A x` for `nrhs` vectors stored row-major (`x` and `y` are `n x nrhs`), e.g. to check a
    /// solution's residual.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] if the slice lengths are not `n * nrhs`.
    pub fn mul(&self, x: &[Real], y: &mut [Real], nrhs: usize) -> Result<()> {
        check_rhs(self.n, x.len(), nrhs, "x")?;
        check_rhs(self.n, y.len(), nrhs, "y")?;
        y.fill(0.0);
        for i in 0..self.n {
            let j0 = i.saturating_sub(self.kl);
            let j1 = (i + self.ku).min(self.n - 1);
            for j in j0..=j1 {
                let a = self.ab[self.slot(i, j)];
                for c in 0..nrhs {
                    y[i * nrhs + c] += a * x[j * nrhs + c];
                }
            }
        }
        Ok(())
    }

    /// LU factorisation with partial pivoting, `P A = L U` (LAPACK `dgbtf2`, unblocked).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the column if a pivot is zero, not finite, or negligible against
    /// its column (see [`SINGULAR_PIVOT_TOL`]): the matrix is singular to working precision.
    pub fn factor(self) -> Result<BandLu> {
        let mut ab = self.ab;
        let mut ipiv = vec![0usize; self.n];
        let (n, kl, ku, ldab) = (self.n, self.kl, self.ku, self.ldab);
        // Constant bandwidths let the compiler unroll the short inner loops of the common cases.
        match (kl, ku) {
            (1, 1) => factor_kernel(&mut ab, &mut ipiv, n, 1, 1, ldab),
            (2, 2) => factor_kernel(&mut ab, &mut ipiv, n, 2, 2, ldab),
            (3, 3) => factor_kernel(&mut ab, &mut ipiv, n, 3, 3, ldab),
            _ => factor_kernel(&mut ab, &mut ipiv, n, kl, ku, ldab),
        }?;
        Ok(BandLu {
            n,
            kl,
            ku,
            ldab,
            ab,
            ipiv,
        })
    }
}

/// The factors `P A = L U` of a [`BandMatrix`], ready to solve any number of right-hand sides.
#[derive(Debug, Clone, PartialEq)]
pub struct BandLu {
    n: usize,
    kl: usize,
    ku: usize,
    ldab: usize,
    /// `U` in slots `0..=kl+ku` (diagonal at `kl + ku`), the multipliers of `L` below it.
    ab: Vec<Real>,
    /// Row `j` was interchanged with row `ipiv[j] >= j` at step `j`.
    ipiv: Vec<usize>,
}

impl BandLu {
    /// Number of unknowns.
    pub fn size(&self) -> usize {
        self.n
    }

    /// Solves `A X = B` in place for `nrhs` right-hand sides stored row-major (`b` is `n x nrhs`, so
    /// row `i` holds equation `i` of every system), like LAPACK `dgbtrs`. All right-hand sides share
    /// the one factorisation and are processed together, row by row.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] if `b.len() != n * nrhs`.
    pub fn solve(&self, b: &mut [Real], nrhs: usize) -> Result<()> {
        check_rhs(self.n, b.len(), nrhs, "b")?;
        if nrhs == 0 {
            return Ok(());
        }
        let (n, kl, ku, ldab) = (self.n, self.kl, self.ku, self.ldab);
        let (ab, ipiv) = (&self.ab[..], &self.ipiv[..]);
        match (kl, ku, nrhs) {
            (2, 2, 6) => solve_kernel(ab, ipiv, b, n, 2, 2, ldab, 6),
            (2, 2, 1) => solve_kernel(ab, ipiv, b, n, 2, 2, ldab, 1),
            (1, 1, 6) => solve_kernel(ab, ipiv, b, n, 1, 1, ldab, 6),
            (3, 3, 6) => solve_kernel(ab, ipiv, b, n, 3, 3, ldab, 6),
            (2, 2, _) => solve_kernel(ab, ipiv, b, n, 2, 2, ldab, nrhs),
            (1, 1, _) => solve_kernel(ab, ipiv, b, n, 1, 1, ldab, nrhs),
            (3, 3, _) => solve_kernel(ab, ipiv, b, n, 3, 3, ldab, nrhs),
            _ => solve_kernel(ab, ipiv, b, n, kl, ku, ldab, nrhs),
        }
        Ok(())
    }
}

fn check_rhs(n: usize, len: usize, nrhs: usize, name: &str) -> Result<()> {
    if n.checked_mul(nrhs) != Some(len) {
        return Err(Error::invalid(
            name,
            format!("has {len} values, expected {n} rows x {nrhs} right-hand sides"),
        ));
    }
    Ok(())
}

/// Largest magnitude in column `j` of the band (all of its slots).
#[inline(always)]
fn column_max(ab: &[Real], j: usize, ldab: usize) -> Real {
    ab[j * ldab..(j + 1) * ldab]
        .iter()
        .fold(0.0, |m: Real, v| m.max(v.abs()))
}

/// `dgbtf2`: right-looking elimination, one column at a time.
#[inline(always)]
fn factor_kernel(
    ab: &mut [Real],
    ipiv: &mut [usize],
    n: usize,
    kl: usize,
    ku: usize,
    ldab: usize,
) -> Result<()> {
    let kv = kl + ku;
    // The singularity test compares a pivot with its column as given. Step j changes columns up to
    // j + kv only, so column j + kv is still original when step j starts: record its size then, in a
    // ring of kv + 1 entries (the fill slots are still zero and do not disturb the maximum).
    let ring = kv + 1;
    let mut colmax = vec![0.0; ring];
    for j in 0..kv.min(n) {
        colmax[j % ring] = column_max(ab, j, ldab);
    }
    // Last column touched so far by a pivot row (LAPACK's JU).
    let mut ju = 0usize;
    for j in 0..n {
        if j + kv < n {
            colmax[(j + kv) % ring] = column_max(ab, j + kv, ldab);
        }
        let col = j * ldab;
        let km = kl.min(n - 1 - j);
        // Pivot: the largest magnitude on or below the diagonal.
        let mut p = 0;
        let mut best = ab[col + kv].abs();
        for i in 1..=km {
            let v = ab[col + kv + i].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        ipiv[j] = j + p;
        let pivot = ab[col + kv + p];
        let scale = colmax[j % ring];
        if !(pivot.is_finite() && pivot.abs() > SINGULAR_PIVOT_TOL * scale) {
            return Err(singular(j, pivot, scale));
        }
        ju = ju.max((j + ku + p).min(n - 1));
        if p != 0 {
            // Interchange rows j and j + p in columns j..=ju; along a row the slot moves by ldab - 1.
            let stride = ldab - 1;
            let mut s = col + kv;
            for _ in j..=ju {
                ab.swap(s, s + p);
                s += stride;
            }
        }
        let inv = 1.0 / pivot;
        for i in 1..=km {
            ab[col + kv + i] *= inv;
        }
        // Rank-1 update of the trailing km x (ju - j) block; row j of column c sits at slot kv - (c - j).
        if km > 0 {
            let (head, tail) = ab.split_at_mut(col + ldab);
            let l = &head[col + kv + 1..col + kv + 1 + km];
            for c in (j + 1)..=ju {
                let off = (c - j - 1) * ldab;
                let top = kv - (c - j);
                let u = tail[off + top];
                if u != 0.0 {
                    let dst = &mut tail[off + top + 1..off + top + 1 + km];
                    for (d, li) in dst.iter_mut().zip(l) {
                        *d -= li * u;
                    }
                }
            }
        }
    }
    Ok(())
}

/// `dgbtrs` for row-major right-hand sides: apply `P` and `L` forward, then `U` backward.
#[inline(always)]
fn solve_kernel(
    ab: &[Real],
    ipiv: &[usize],
    b: &mut [Real],
    n: usize,
    kl: usize,
    ku: usize,
    ldab: usize,
    nrhs: usize,
) {
    let kv = kl + ku;
    if kl > 0 {
        for j in 0..n - 1 {
            let km = kl.min(n - 1 - j);
            let p = ipiv[j];
            if p != j {
                for c in 0..nrhs {
                    b.swap(j * nrhs + c, p * nrhs + c);
                }
            }
            let col = j * ldab + kv;
            let (head, tail) = b.split_at_mut((j + 1) * nrhs);
            let x = &head[j * nrhs..];
            for i in 1..=km {
                let l = ab[col + i];
                let row = &mut tail[(i - 1) * nrhs..i * nrhs];
                for (r, xc) in row.iter_mut().zip(x) {
                    *r -= l * xc;
                }
            }
        }
    }
    // Back substitution by rows: row j of U has its diagonal at slot kv of column j and U(j, j + d) at
    // slot kv - d of column j + d.
    let stride = ldab - 1;
    for j in (0..n).rev() {
        let width = kv.min(n - 1 - j);
        let (head, tail) = b.split_at_mut((j + 1) * nrhs);
        let row = &mut head[j * nrhs..];
        let mut s = j * ldab + kv;
        for d in 1..=width {
            s += stride;
            let u = ab[s];
            let x = &tail[(d - 1) * nrhs..d * nrhs];
            for (r, xc) in row.iter_mut().zip(x) {
                *r -= u * xc;
            }
        }
        let inv = 1.0 / ab[j * ldab + kv];
        for r in row.iter_mut() {
            *r *= inv;
        }
    }
}

/// Widest band the streaming solver [`solve_by_rows`] handles: `kl + ku + 1 <= STREAM_WIDTH`.
pub const STREAM_WIDTH: usize = 8;

/// Solves `A X = B` for an `n x n` band matrix with `KL` sub- and `KU` super-diagonals that is handed
/// over row by row, without ever storing `A`: LAPACK `dgbsv` (partial pivoting, the same pivots as
/// `dgbtrf`) reorganised as a stream.
///
/// At step `j` the at most `KL + 1` rows that can hold the pivot of column `j` sit in a small dense
/// window; the pivot row is eliminated from the others (right-hand sides included, so the forward
/// substitution happens on the fly), then leaves the window as row `j` of `U` (`KL + KU`
/// super-diagonals, the room for fill-in; stored divided by its pivot) and the next row of `A` enters.
/// Back substitution runs at the end. Memory is at most `n (KL + KU)` values for `U` besides `b`
/// (`n KU` where no interchange happens), and each row of `A` is produced exactly once, in order, by
/// `row`: the B-spline fit computes its collocation rows inside this loop.
///
/// `row` produces the rows (see [`BandRows`]; any `FnMut(usize, &mut [Real; STREAM_WIDTH]) -> usize`
/// closure is one).
/// `b` holds `nrhs` right-hand sides row-major (`n x nrhs`), or receives them from
/// [`BandRows::rhs`], and is overwritten with the solution. With `nrhs = 0` there is nothing to solve
/// and `row` is not called.
///
/// # Errors
/// [`Error::InvalidInput`] if `b.len() != n * nrhs`, `n = 0`, a row has a non-zero outside the band,
/// a pivot is zero, not finite or negligible against its column (see [`SINGULAR_PIVOT_TOL`]), or the
/// solution is not finite (a non-finite right-hand side always leads there).
pub fn solve_by_rows<const KL: usize, const KU: usize>(
    n: usize,
    b: &mut [Real],
    nrhs: usize,
    rows: impl BandRows,
) -> Result<()> {
    solve_by_rows_in::<KL, KU>(&mut BandWorkspace::default(), n, b, nrhs, rows)
}

/// [`solve_by_rows`] with the storage for `U` taken from (and left in) `ws`, so that repeated solves
/// of similar size neither allocate nor touch fresh memory (page faults cost more than the arithmetic
/// on large systems).
///
/// # Errors
/// As [`solve_by_rows`].
pub fn solve_by_rows_in<const KL: usize, const KU: usize>(
    ws: &mut BandWorkspace,
    n: usize,
    b: &mut [Real],
    nrhs: usize,
    rows: impl BandRows,
) -> Result<()> {
    const {
        assert!(
            KL + KU < STREAM_WIDTH,
            "band too wide for the streaming solver"
        )
    };
    if n == 0 {
        return Err(Error::invalid("band matrix", "size must be at least 1"));
    }
    check_rhs(n, b.len(), nrhs, "b")?;
    if nrhs == 0 {
        return Ok(());
    }
    // n <= b.len() now, so the sizes below cannot overflow.
    ws.reserve(n, KL + KU);
    // A fixed number of right-hand sides keeps their rows in registers.
    match nrhs {
        1 => stream_kernel::<KL, KU, _>(ws, n, rows, RegRhs::<1>::new(b)),
        2 => stream_kernel::<KL, KU, _>(ws, n, rows, RegRhs::<2>::new(b)),
        3 => stream_kernel::<KL, KU, _>(ws, n, rows, RegRhs::<3>::new(b)),
        4 => stream_kernel::<KL, KU, _>(ws, n, rows, RegRhs::<4>::new(b)),
        6 => stream_kernel::<KL, KU, _>(ws, n, rows, RegRhs::<6>::new(b)),
        _ => stream_kernel::<KL, KU, _>(ws, n, rows, MemRhs { b, dim: nrhs }),
    }
}

/// Storage for the upper factor `U` of [`solve_by_rows_in`], reusable between solves.
#[derive(Debug, Clone, Default)]
pub struct BandWorkspace {
    /// Compact rows of `U`, written at a cursor (see `stream_kernel`).
    u: Vec<Real>,
    /// Number of stored super-diagonals of each row of `U`.
    widths: Vec<u8>,
}

impl BandWorkspace {
    /// Room for `n` rows of up to `rw` values (plus slack for fixed-size writes). Fresh storage comes zeroed from the allocator (its pages
    /// untouched until written); existing storage is reused as is, since every value read is
    /// written first.
    fn reserve(&mut self, n: usize, rw: usize) {
        let need = n * rw + STREAM_WIDTH;
        if self.u.len() < need {
            self.u = vec![0.0; need];
        }
        if self.widths.len() < n {
            self.widths = vec![0; n];
        }
    }

    /// Storage for the two-super-diagonal rows of `U` of [`Penta`], `n` of them (contents
    /// unspecified: every row is written before it is read). Fresh storage comes zeroed from the
    /// allocator, its pages untouched.
    pub(crate) fn pairs(&mut self, n: usize) -> &mut [[Real; 2]] {
        if self.u.len() < 2 * n {
            self.u = vec![0.0; 2 * n];
        }
        self.u[..2 * n].as_chunks_mut::<2>().0
    }
}

/// The rows of a band matrix, produced in order for [`solve_by_rows`].
pub trait BandRows {
    /// Writes the non-zeros of row `i` into `buf` (zeroed beforehand), `buf[e] = A(i, f + e)`, and
    /// returns the first column `f`; the entries must lie inside the band (`i - KL <= f + e <= i + KU`).
    /// Called once per row, for `i = 0, 1, ..., n - 1` in that order.
    fn row(&mut self, i: usize, buf: &mut [Real; STREAM_WIDTH]) -> usize;

    /// True if [`rhs`](Self::rhs) produces the right-hand sides; then `b` need not be filled by the
    /// caller. Default: false, `b` holds them on entry.
    #[inline(always)]
    fn provides_rhs(&self) -> bool {
        false
    }

    /// Writes right-hand side row `i` (`nrhs` values) into `out`, called right after
    /// [`row`](Self::row) `i` when [`provides_rhs`](Self::provides_rhs) is true: producing the rows
    /// there saves a separate pass over `b`.
    #[inline(always)]
    fn rhs(&mut self, i: usize, out: &mut [Real]) {
        let _ = (i, out);
    }
}

impl<F: FnMut(usize, &mut [Real; STREAM_WIDTH]) -> usize> BandRows for F {
    #[inline(always)]
    fn row(&mut self, i: usize, buf: &mut [Real; STREAM_WIDTH]) -> usize {
        self(i, buf)
    }
}

/// The window of [`solve_by_rows`]: position `i` holds columns `j..j + KL + KU + 1` of a candidate row.
type Window = [[Real; STREAM_WIDTH]; STREAM_WIDTH];

/// The right-hand sides of [`stream_kernel`]: the rows in the elimination window, and the back
/// substitution. Window positions match the matrix window (`0..=KL`, position 0 the pivot row).
trait RhsWindow {
    /// Lets `rows` write right-hand side `q` into window position `pos`.
    fn load(&mut self, rows: &mut impl BandRows, pos: usize, q: usize);
    /// Interchanges window positions 0 and `p` (step `j`, `p <= kl`).
    fn swap(&mut self, j: usize, p: usize, kl: usize);
    /// Position `i` -= `f` times position 0 (step `j`).
    fn axpy(&mut self, j: usize, i: usize, f: Real);
    /// Position 0 is final: store it, times `scale` (the pivot's reciprocal), as row `j` and slide the
    /// `kl + 1` window rows by one.
    fn retire(&mut self, j: usize, kl: usize, scale: Real);
    /// Back substitution with the compact rows of the unit upper factor (at most `kv`
    /// super-diagonals, stored up to `upos`); returns whether the solution is finite.
    fn back_substitute(&mut self, u: &[Real], widths: &[u8], upos: usize, kv: usize) -> bool;
}

/// Right-hand sides kept in `b` itself (any number of them).
struct MemRhs<'a> {
    b: &'a mut [Real],
    dim: usize,
}

impl RhsWindow for MemRhs<'_> {
    #[inline(always)]
    fn load(&mut self, rows: &mut impl BandRows, _pos: usize, q: usize) {
        let d = self.dim;
        if rows.provides_rhs() {
            rows.rhs(q, &mut self.b[q * d..(q + 1) * d]);
        }
    }

    #[inline(always)]
    fn swap(&mut self, j: usize, p: usize, _kl: usize) {
        let d = self.dim;
        let (head, tail) = self.b.split_at_mut((j + p) * d);
        head[j * d..(j + 1) * d].swap_with_slice(&mut tail[..d]);
    }

    #[inline(always)]
    fn axpy(&mut self, j: usize, i: usize, f: Real) {
        let d = self.dim;
        let (head, tail) = self.b.split_at_mut((j + 1) * d);
        let (src, dst) = (&head[j * d..], &mut tail[(i - 1) * d..i * d]);
        for (x, s) in dst.iter_mut().zip(src) {
            *x -= f * s;
        }
    }

    #[inline(always)]
    fn retire(&mut self, j: usize, _kl: usize, scale: Real) {
        let d = self.dim;
        for x in self.b[j * d..(j + 1) * d].iter_mut() {
            *x *= scale;
        }
    }

    #[inline(always)]
    fn back_substitute(&mut self, u: &[Real], widths: &[u8], mut upos: usize, _kv: usize) -> bool {
        let d = self.dim;
        let n = widths.len();
        let mut finite = true;
        for j in (0..n).rev() {
            let width = usize::from(widths[j]);
            upos -= width;
            let ur = &u[upos..upos + width];
            let (head, tail) = self.b.split_at_mut((j + 1) * d);
            let xj = &mut head[j * d..];
            for e in 1..=width {
                for (x, s) in xj.iter_mut().zip(&tail[(e - 1) * d..e * d]) {
                    *x -= ur[e - 1] * s;
                }
            }
            for x in xj.iter_mut() {
                finite &= x.is_finite();
            }
        }
        finite
    }
}

/// `D` right-hand sides per row, the window's rows carried in local arrays with constant indices (so
/// in registers): each row of `b` is written once by the elimination and once by the back
/// substitution, and never reloaded in between.
struct RegRhs<'a, const D: usize> {
    b: &'a mut [Real],
    win: [[Real; D]; STREAM_WIDTH],
}

impl<'a, const D: usize> RegRhs<'a, D> {
    fn new(b: &'a mut [Real]) -> Self {
        RegRhs {
            b,
            win: [[0.0; D]; STREAM_WIDTH],
        }
    }
}

impl<const D: usize> RhsWindow for RegRhs<'_, D> {
    #[inline(always)]
    fn load(&mut self, rows: &mut impl BandRows, pos: usize, q: usize) {
        if rows.provides_rhs() {
            rows.rhs(q, &mut self.win[pos]);
        } else {
            self.win[pos].copy_from_slice(&self.b[q * D..(q + 1) * D]);
        }
    }

    #[inline(always)]
    fn swap(&mut self, _j: usize, p: usize, kl: usize) {
        for i in 1..=kl {
            if i == p {
                (self.win[0], self.win[i]) = (self.win[i], self.win[0]);
            }
        }
    }

    #[inline(always)]
    fn axpy(&mut self, _j: usize, i: usize, f: Real) {
        let top = self.win[0];
        for c in 0..D {
            self.win[i][c] -= f * top[c];
        }
    }

    #[inline(always)]
    fn retire(&mut self, j: usize, kl: usize, scale: Real) {
        for c in 0..D {
            self.win[0][c] *= scale;
        }
        self.b[j * D..(j + 1) * D].copy_from_slice(&self.win[0]);
        for i in 0..kl {
            self.win[i] = self.win[i + 1];
        }
        self.win[kl] = [0.0; D];
    }

    #[inline(always)]
    fn back_substitute(&mut self, u: &[Real], widths: &[u8], mut upos: usize, kv: usize) -> bool {
        let n = widths.len();
        // Per lane, so that the test vectorises (floating-point sums are not reassociated).
        let mut probe = [0.0; D];
        // xs[e - 1] = x_{j+e}: the rows just solved, carried instead of reloaded.
        let mut xs = [[0.0; D]; STREAM_WIDTH];
        for j in (0..n).rev() {
            let width = usize::from(widths[j]);
            upos -= width;
            let ur = &u[upos..upos + width];
            let mut acc = [0.0; D];
            acc.copy_from_slice(&self.b[j * D..(j + 1) * D]);
            for e in 1..=kv {
                if e <= width {
                    for c in 0..D {
                        acc[c] -= ur[e - 1] * xs[e - 1][c];
                    }
                }
            }
            for c in 0..D {
                // x * 0 is zero for finite x and NaN otherwise: a branch-free, vectorisable test.
                probe[c] += acc[c] * 0.0;
            }
            self.b[j * D..(j + 1) * D].copy_from_slice(&acc);
            for e in (1..kv).rev() {
                xs[e] = xs[e - 1];
            }
            xs[0] = acc;
        }
        probe.iter().all(|&p| p == 0.0)
    }
}

#[inline(always)]
fn stream_kernel<const KL: usize, const KU: usize, R: RhsWindow>(
    ws: &mut BandWorkspace,
    n: usize,
    mut rows: impl BandRows,
    mut rhs: R,
) -> Result<()> {
    const SW: usize = STREAM_WIDTH;
    let kv = KL + KU;
    let rw = kv + 1;
    // Row j of the unit upper factor D^-1 U (each pivot row divided by its pivot, like its right-hand
    // side) is stored as [U(j, j + 1), ..., U(j, j + w_j)] / U(j, j), w_j <= kv its last non-zero:
    // without row interchanges U keeps only KU super-diagonals, so the room for fill-in costs memory
    // only where pivoting happened. Rows are written at a cursor, kv values at a time (the next row
    // overwrites the unused tail).
    let u = &mut ws.u[..n * kv + SW];
    let widths = &mut ws.widths[..n];
    let mut upos = 0usize;
    // The window: position i holds columns j..j + rw of row j + i (after the interchanges so far).
    // Every index below is a compile-time constant, so the window lives in registers; it slides by one
    // column per step.
    let mut w: Window = [[0.0; SW]; SW];
    // Largest magnitude of A seen in each window column: a column's rows have all entered by the time
    // it is eliminated, so cmax[0] is then the size of the column as given.
    let mut cmax = [0.0; SW];

    for q in 0..=KL {
        if q < n {
            load_row::<KL, KU>(&mut rows, n, q, 0, &mut w[q], &mut cmax)?;
            rhs.load(&mut rows, q, q);
        }
    }
    for j in 0..n {
        let km = KL.min(n - 1 - j);
        let mut p = 0;
        let mut best = w[0][0].abs();
        for i in 1..=KL {
            let v = w[i][0].abs();
            if i <= km && v > best {
                best = v;
                p = i;
            }
        }
        if p != 0 {
            for i in 1..=KL {
                if i == p {
                    (w[0], w[i]) = (w[i], w[0]);
                }
            }
            rhs.swap(j, p, KL);
        }
        let pivot = w[0][0];
        if !(pivot.is_finite() && pivot.abs() > SINGULAR_PIVOT_TOL * cmax[0]) {
            return Err(singular(j, pivot, cmax[0]));
        }
        let inv = 1.0 / pivot;
        let top = w[0];
        for i in 1..=KL {
            if i <= km {
                let f = w[i][0] * inv;
                if f != 0.0 {
                    for e in 1..rw {
                        w[i][e] -= f * top[e];
                    }
                    rhs.axpy(j, i, f);
                }
            }
        }
        rhs.retire(j, KL, inv);
        let mut width = 0;
        let ur = &mut u[upos..upos + kv];
        for e in 1..rw {
            ur[e - 1] = top[e] * inv;
            if top[e] != 0.0 {
                width = e;
            }
        }
        widths[j] = width as u8;
        upos += width;
        // Slide the window one column to the right.
        for i in 0..KL {
            for e in 0..rw - 1 {
                w[i][e] = w[i + 1][e + 1];
            }
            w[i][rw - 1] = 0.0;
        }
        w[KL] = [0.0; SW];
        for e in 0..rw - 1 {
            cmax[e] = cmax[e + 1];
        }
        cmax[rw - 1] = 0.0;
        let q = j + 1 + KL;
        if q < n {
            load_row::<KL, KU>(&mut rows, n, q, j + 1, &mut w[KL], &mut cmax)?;
            rhs.load(&mut rows, KL, q);
        }
    }

    // Back substitution, x_j = b_j / U(j, j) - sum_e (U(j, j + e) / U(j, j)) x_{j+e}, in place.
    // Whether the solution is finite is collected on the way, so that a caller need not scan it again.
    if !rhs.back_substitute(u, widths, upos, kv) {
        return Err(Error::invalid(
            "band matrix",
            "the solution is not finite: a right-hand side is not finite, or the system is too \
             ill-conditioned",
        ));
    }
    Ok(())
}

/// Rows per chunk of [`OutRows`]: 1024 rows of 6 channels are 12 pages of coefficients.
const CHUNK_SHIFT: usize = 10;
pub(crate) const CHUNK_ROWS: usize = 1 << CHUNK_SHIFT;

/// Rows per block of the blocked back substitution of [`Penta`] (a power of two).
pub(crate) const BLOCK_ROWS: usize = 4096;
/// Rows past its end that the back substitution of a block starts from.
const OVERLAP: usize = 256;
/// Systems with fewer rows are solved with the whole factor stored.
pub(crate) const BLOCKED_MIN_ROWS: usize = 4 * BLOCK_ROWS;

/// The solution rows of [`Penta`], `n` rows of `D` values, handed over in chunks of
/// [`CHUNK_ROWS`] rows.
///
/// The chunks are either all present from the start ([`OutRows::new`]) or arrive in order from a
/// helper thread that touches every page of them first ([`OutRows::prefaulted`]). On a fresh
/// allocation of a large fit the first write to each 4 KiB page is a page fault that costs about
/// as much as computing the rows on it; the helper takes those faults on the other core while the
/// elimination runs.
pub(crate) struct OutRows<'a, const D: usize> {
    chunks: Vec<&'a mut [[Real; D]]>,
    feed: Option<Receiver<&'a mut [[Real; D]]>>,
}

impl<'a, const D: usize> OutRows<'a, D> {
    /// All chunks present (storage already in use, or small).
    pub(crate) fn new(b: &'a mut [[Real; D]]) -> Self {
        OutRows {
            chunks: b.chunks_mut(CHUNK_ROWS).collect(),
            feed: None,
        }
    }

    /// The chunks pre-faulted by a thread spawned in `scope`, in order, ahead of their use. After
    /// handing over each chunk the thread calls `side`: other work for the same core, spread
    /// evenly over the solve.
    pub(crate) fn prefaulted<'s>(
        scope: &'s Scope<'s, '_>,
        b: &'a mut [[Real; D]],
        mut side: impl FnMut() + Send + 'a,
    ) -> Self
    where
        'a: 's,
    {
        let (tx, rx) = std::sync::mpsc::channel();
        let count = b.len().div_ceil(CHUNK_ROWS);
        scope.spawn(move || {
            for chunk in b.chunks_mut(CHUNK_ROWS) {
                // One write per page maps it; the values are overwritten before they are read.
                for page in chunk.as_flattened_mut().chunks_mut(512) {
                    page[0] = 0.0;
                }
                // The solver has stopped early (an error): nothing more to do.
                if tx.send(chunk).is_err() {
                    return;
                }
                side();
            }
        });
        OutRows {
            chunks: Vec::with_capacity(count),
            feed: Some(rx),
        }
    }

    /// Solution row `j`.
    #[inline(always)]
    fn row(&mut self, j: usize) -> &mut [Real; D] {
        let c = j >> CHUNK_SHIFT;
        if c >= self.chunks.len() {
            self.pull(c);
        }
        &mut self.chunks[c][j & (CHUNK_ROWS - 1)]
    }

    /// Waits for the chunks up to `c` from the helper thread.
    #[cold]
    #[inline(never)]
    fn pull(&mut self, c: usize) {
        while self.chunks.len() <= c {
            // The helper sends every chunk before it ends, and `row` is only called for rows that
            // exist, so the feed cannot run dry here.
            let chunk = self
                .feed
                .as_ref()
                .and_then(|rx| rx.recv().ok())
                .expect("the pre-fault thread delivers every chunk");
            self.chunks.push(chunk);
        }
    }
}

/// The streaming solver of [`solve_by_rows_in`] specialised to `KL = KU = 2` (the quintic B-spline's
/// collocation matrix) and `D` right-hand sides, driven step by step by the caller so that the rows
/// can be computed a block at a time outside it.
///
/// The same algorithm and the same pivots as [`stream_kernel`], with a fast path for the case that
/// dominates a long collocation system: no row interchange at this step and no fill-in in the
/// window (the pivot row has no entry beyond `KU` super-diagonals, the next row none beyond
/// `KU + 1`). There the step is the textbook no-pivoting update; any other step takes the general
/// path, which handles interchanges and fill-in exactly as `stream_kernel` does. `U` is kept as two
/// super-diagonals per row, plus a list of the rows with fill-in beyond them (after interchanges:
/// near the end conditions, and every few rows on some uneven meshes).
///
/// **Blocked back substitution** (systems of [`BLOCKED_MIN_ROWS`] rows or more). The back
/// substitution `x_j = b_j - u_j0 x_{j+1} - u_j1 x_{j+2}` forgets its starting values
/// geometrically (for quintic collocation at the nodes by a factor of about 0.43 per row). So
/// block `k` (rows `kB..(k+1)B`) is back-substituted as soon as the elimination is [`OVERLAP`]
/// rows past its end, starting from zeros there: its rows and `U` are still in cache, `U` needs
/// only a ring of two blocks instead of `n` rows, and each solution row is written to memory once.
/// The error this start leaves at the block's end is `H delta`, `delta` the true solution where
/// the pass started and `H` the 2 x 2 response of the recurrence over the overlap, which is
/// tracked alongside. [`Penta::finish`] checks that it is below a quarter of an ulp of the
/// largest solution value of every channel (typically it is 1e-90 of it), and reports otherwise
/// so that the caller can solve again with the factor stored; it also does so when a row with
/// fill-in beyond two super-diagonals falls where a block pass cannot handle it.
pub(crate) struct Penta<'a, const D: usize> {
    /// Window rows 0..=2: columns `j..j + 5` of the candidate rows at step `j`.
    w: [[Real; 5]; 3],
    /// Their right-hand sides.
    r: [[Real; D]; 3],
    /// Largest magnitude of `A` seen in each window column (see `stream_kernel`).
    cmax: [Real; 5],
    /// No fill-in in the window: `w[0][3] = w[0][4] = w[1][4] = 0`.
    regular: bool,
    n: usize,
    out: OutRows<'a, D>,
    /// Rows of `U` (`U(j, j + 1..=j + 2) / U(j, j)`), row `j` at `j & umask`: all of them, or a
    /// ring of two blocks.
    u: &'a mut [[Real; 2]],
    umask: usize,
    /// `(j, [U(j, j + 3), U(j, j + 4)] / U(j, j))` for the rows of `U` wider than two.
    wide: Vec<(usize, [Real; 2])>,
    /// The row whose elimination completes the next block pass (`usize::MAX`: none).
    trigger: usize,
    /// Rows from here on are back-substituted by `finish` (0 without blocking).
    tail: usize,
    /// `(end of block, largest entry of H)` of each block pass.
    passes: Vec<(usize, Real)>,
    /// Largest magnitude of each channel of the solution, over the block passes.
    amax: [Real; D],
    /// Every solution value stored so far is finite (see `stored`).
    finite: bool,
    /// The last eight solution rows computed by a back substitution, row `j` at `j & 7`: the wide
    /// rows read `x_{j+3}` and `x_{j+4}` from here.
    ring: [[Real; D]; 8],
}

/// Outcome of [`Penta::finish`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Solved {
    /// The solution is in the output rows.
    Done,
    /// The blocked back substitution could not vouch for its result: solve again with
    /// [`Penta::new`]'s `blocked` false.
    Unblocked,
}

impl<'a, const D: usize> Penta<'a, D> {
    /// Window width: `KL + KU + 1`.
    const RW: usize = 5;

    /// A solver for an `n x n` system (`n >= 3`) whose solution goes to `out`, with `U` in `u`:
    /// `n` rows, or with `blocked` (only for `n >= BLOCKED_MIN_ROWS`) `2 BLOCK_ROWS` rows.
    pub(crate) fn new(
        n: usize,
        out: OutRows<'a, D>,
        u: &'a mut [[Real; 2]],
        blocked: bool,
    ) -> Result<Self> {
        let blocked = blocked && n >= BLOCKED_MIN_ROWS;
        let need = if blocked { 2 * BLOCK_ROWS } else { n };
        if n < 3 || u.len() < need {
            return Err(Error::invalid(
                "band matrix",
                format!(
                    "the specialised solver needs at least 3 rows and room for U, got {n} and {}",
                    u.len()
                ),
            ));
        }
        // Blocks whose pass starts at least 24 rows before the end condition rows; the rest is
        // the tail, back-substituted exactly by `finish`.
        let count = if blocked {
            (n - OVERLAP - 24) / BLOCK_ROWS
        } else {
            0
        };
        let (trigger, tail) = if count > 0 {
            (BLOCK_ROWS + OVERLAP - 1, count * BLOCK_ROWS)
        } else {
            (usize::MAX, 0)
        };
        Ok(Penta {
            w: [[0.0; 5]; 3],
            r: [[0.0; D]; 3],
            cmax: [0.0; 5],
            regular: true,
            n,
            out,
            u: &mut u[..need],
            umask: if blocked {
                2 * BLOCK_ROWS - 1
            } else {
                usize::MAX
            },
            // Interchanges come near the end conditions and, on uneven meshes, every few rows; with
            // blocking only the current block's are kept.
            wide: Vec::with_capacity(if blocked {
                (BLOCK_ROWS + OVERLAP) / 2
            } else {
                16
            }),
            trigger,
            tail,
            passes: Vec::with_capacity(n / BLOCK_ROWS + 1),
            amax: [0.0; D],
            finite: true,
            ring: [[0.0; D]; 8],
        })
    }

    /// Loads row `q` of `A` (`buf[e] = A(q, f + e)`, first column `f`) and its right-hand side into
    /// the empty window position `pos` at step `step` (position `pos` holds row `step + pos`).
    pub(crate) fn load(
        &mut self,
        pos: usize,
        step: usize,
        q: usize,
        f: usize,
        buf: &[Real; STREAM_WIDTH],
        rhs: &[Real; D],
    ) -> Result<()> {
        let lim = (q + 3).min(self.n) - step;
        if f + 2 < q || f < step || f - step >= lim {
            return Err(outside_band(q, f));
        }
        let o = f - step;
        if let Some(e) = (lim - o..STREAM_WIDTH).find(|&e| buf[e] != 0.0) {
            return Err(outside_band(q, f + e));
        }
        for c in 0..Self::RW {
            let v = if c >= o { buf[c - o] } else { 0.0 };
            self.w[pos][c] = v;
            if v.abs() > self.cmax[c] {
                self.cmax[c] = v.abs();
            }
        }
        self.r[pos] = *rhs;
        self.regular = self.w[0][3] == 0.0 && self.w[0][4] == 0.0 && self.w[1][4] == 0.0;
        Ok(())
    }

    /// Step `j` (`j + 3 < n`, so all three window rows are candidates), then loads the next row, an
    /// interior one whose first column is `j + 1` (`row[e] = A(j + 3, j + 1 + e)`) with right-hand
    /// side `rhs`.
    #[inline(always)]
    pub(crate) fn step_load(&mut self, j: usize, row: &[Real; 5], rhs: &[Real; D]) -> Result<()> {
        let p = self.w[0][0];
        let a = p.abs();
        // NaN and infinity fail the last two tests and go to the general path, which reports them.
        if self.regular
            && self.w[1][0].abs() <= a
            && self.w[2][0].abs() <= a
            && a > SINGULAR_PIVOT_TOL * self.cmax[0]
            && a < Real::INFINITY
        {
            let inv = 1.0 / p;
            let [_, a1, a2, _, _] = self.w[0];
            let [b0, b1, b2, b3, _] = self.w[1];
            let [c0, c1, c2, c3, c4] = self.w[2];
            // The products are formed before the reciprocal is known: only one multiplication
            // and one subtraction follow the division on the path to the next pivot.
            self.w = [
                [b1 - (b0 * a1) * inv, b2 - (b0 * a2) * inv, b3, 0.0, 0.0],
                [c1 - (c0 * a1) * inv, c2 - (c0 * a2) * inv, c3, c4, 0.0],
                *row,
            ];
            let f1 = b0 * inv;
            let f2 = c0 * inv;
            self.u[j & self.umask] = [a1 * inv, a2 * inv];
            let x = self.out.row(j);
            let [r0, r1, r2] = self.r;
            let mut n0 = [0.0; D];
            let mut n1 = [0.0; D];
            for c in 0..D {
                x[c] = r0[c] * inv;
                n0[c] = r1[c] - f1 * r0[c];
                n1[c] = r2[c] - f2 * r0[c];
            }
            self.r = [n0, n1, *rhs];
            let m = &mut self.cmax;
            *m = [
                m[1].max(row[0].abs()),
                m[2].max(row[1].abs()),
                m[3].max(row[2].abs()),
                m[4].max(row[3].abs()),
                row[4].abs(),
            ];
            if j == self.trigger {
                self.block_pass();
            }
            Ok(())
        } else {
            self.step(j)?;
            let mut buf = [0.0; STREAM_WIDTH];
            buf[..5].copy_from_slice(row);
            self.load(2, j + 1, j + 3, j + 1, &buf, rhs)
        }
    }

    /// Step `j` by the general path (row interchanges, fill-in, fewer than three candidates near the
    /// end), leaving window position 2 empty.
    #[inline(never)]
    pub(crate) fn step(&mut self, j: usize) -> Result<()> {
        let km = 2.min(self.n - 1 - j);
        let mut p = 0;
        let mut best = self.w[0][0].abs();
        for i in 1..=km {
            let v = self.w[i][0].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if p != 0 {
            self.w.swap(0, p);
            self.r.swap(0, p);
        }
        let pivot = self.w[0][0];
        if !(pivot.is_finite() && pivot.abs() > SINGULAR_PIVOT_TOL * self.cmax[0]) {
            return Err(singular(j, pivot, self.cmax[0]));
        }
        let inv = 1.0 / pivot;
        let top = self.w[0];
        let rtop = self.r[0];
        for i in 1..=km {
            let f = self.w[i][0] * inv;
            if f != 0.0 {
                for e in 1..Self::RW {
                    self.w[i][e] -= f * top[e];
                }
                for c in 0..D {
                    self.r[i][c] -= f * rtop[c];
                }
            }
        }
        let x = self.out.row(j);
        for c in 0..D {
            x[c] = rtop[c] * inv;
        }
        self.u[j & self.umask] = [top[1] * inv, top[2] * inv];
        if top[3] != 0.0 || top[4] != 0.0 {
            self.wide.push((j, [top[3] * inv, top[4] * inv]));
        }
        // Slide by one column; position 2 becomes empty.
        for i in 0..2 {
            for e in 0..Self::RW - 1 {
                self.w[i][e] = self.w[i + 1][e + 1];
            }
            self.w[i][Self::RW - 1] = 0.0;
        }
        self.w[2] = [0.0; 5];
        self.r = [self.r[1], self.r[2], [0.0; D]];
        for e in 0..Self::RW - 1 {
            self.cmax[e] = self.cmax[e + 1];
        }
        self.cmax[Self::RW - 1] = 0.0;
        self.regular = self.w[0][3] == 0.0 && self.w[0][4] == 0.0 && self.w[1][4] == 0.0;
        if j == self.trigger {
            self.block_pass();
        }
        Ok(())
    }

    /// Back-substitutes the block that ends `OVERLAP` rows before the row just eliminated.
    // Cold: called once per block, and the hot loop around it should not keep registers for it.
    #[cold]
    #[inline(never)]
    fn block_pass(&mut self) {
        let hi = self.trigger + 1;
        let end = hi - OVERLAP;
        let lo = end - BLOCK_ROWS;
        self.trigger = if end + BLOCK_ROWS <= self.tail {
            self.trigger + BLOCK_ROWS
        } else {
            usize::MAX
        };
        let (x1, x2, hmax) = self.overlap(end, hi);
        self.passes.push((end, hmax));
        self.stored::<true>(lo, end, x1, x2);
        // Rows below `end` are final: their wide entries are not needed again.
        let done = self.wide.partition_point(|w| w.0 < end);
        self.wide.drain(..done);
    }

    /// The back substitution over rows `end..hi` from zeros at `hi..hi + 4`, not stored: returns
    /// `x_end`, `x_{end+1}` and the largest response of the state `x_end..x_{end+3}` to the four
    /// starting values (each response tracked alongside, the recurrence without right-hand side).
    fn overlap(&mut self, end: usize, hi: usize) -> ([Real; D], [Real; D], Real) {
        for i in 0..4 {
            self.ring[(hi + i) & 7] = [0.0; D];
        }
        let (mut x1, mut x2) = ([0.0; D], [0.0; D]);
        // resp[k] = the state (x_{j+1}, .., x_{j+4}) for the start x_{hi+k} = 1.
        let mut resp = [[0.0 as Real; 4]; 4];
        for (k, r) in resp.iter_mut().enumerate() {
            r[k] = 1.0;
        }
        let mut wi = self.wide.partition_point(|w| w.0 < hi);
        for j in (end..hi).rev() {
            let [u0, u1] = self.u[j & self.umask];
            let mut acc = *self.out.row(j);
            for c in 0..D {
                acc[c] = (acc[c] - u1 * x2[c]) - u0 * x1[c];
            }
            let mut e = [0.0; 2];
            if wi > 0 && self.wide[wi - 1].0 == j {
                e = self.wide[wi - 1].1;
                wi -= 1;
                let (x3, x4) = (self.ring[(j + 3) & 7], self.ring[(j + 4) & 7]);
                for c in 0..D {
                    acc[c] -= e[0] * x3[c] + e[1] * x4[c];
                }
            }
            for r in resp.iter_mut() {
                let v = -u1 * r[1] - u0 * r[0] - (e[0] * r[2] + e[1] * r[3]);
                *r = [v, r[0], r[1], r[2]];
            }
            self.ring[j & 7] = acc;
            (x1, x2) = (acc, x1);
        }
        let hmax = resp.iter().flatten().fold(0.0, |m: Real, v| m.max(v.abs()));
        (x1, x2, hmax)
    }

    /// The back substitution over rows `lo..end`, stored, continuing from `x_end` = `x1`,
    /// `x_{end+1}` = `x2` (and the ring); with `TRACK`, records the channels' largest magnitudes.
    #[inline(always)]
    fn stored<const TRACK: bool>(
        &mut self,
        lo: usize,
        end: usize,
        mut x1: [Real; D],
        mut x2: [Real; D],
    ) {
        let mut wi = self.wide.partition_point(|w| w.0 < end);
        let next_of = |wide: &[(usize, [Real; 2])], wi: usize| {
            if wi > 0 { wide[wi - 1].0 } else { usize::MAX }
        };
        let mut next = next_of(&self.wide, wi);
        let (mut amax, ring) = (self.amax, self.ring);
        let (u, umask) = (&*self.u, self.umask);
        // Chunk by chunk (every chunk below `end` has arrived): no lookup per row.
        let mut top = end;
        while top > lo {
            let c = (top - 1) >> CHUNK_SHIFT;
            let base = c << CHUNK_SHIFT;
            let from = lo.max(base);
            let (cur, later) = self.out.chunks.split_at_mut(c + 1);
            let chunk = &mut cur[c][from - base..top - base];
            for i in (0..chunk.len()).rev() {
                let j = from + i;
                let [u0, u1] = u[j & umask];
                let mut acc = chunk[i];
                // x_{j+2} first: only the last product waits for x_{j+1}.
                for c in 0..D {
                    acc[c] = (acc[c] - u1 * x2[c]) - u0 * x1[c];
                }
                if j == next {
                    // x_{j+3}, x_{j+4}: solved rows of this chunk or the next, or beyond `end`
                    // (the ring: the overlap's rows, or zeros past the last row).
                    let pick = |k: usize| {
                        if k >= end {
                            ring[k & 7]
                        } else if k < top {
                            chunk[k - from]
                        } else {
                            later[0][k - top]
                        }
                    };
                    let (x3, x4) = (pick(j + 3), pick(j + 4));
                    let e = self.wide[wi - 1].1;
                    for c in 0..D {
                        acc[c] -= e[0] * x3[c] + e[1] * x4[c];
                    }
                    wi -= 1;
                    next = next_of(&self.wide, wi);
                }
                if TRACK {
                    for c in 0..D {
                        amax[c] = amax[c].max(acc[c].abs());
                    }
                }
                chunk[i] = acc;
                (x1, x2) = (acc, x1);
            }
            top = from;
        }
        self.amax = amax;
        // A value that is not finite passes on to every row below it (`0 * inf` and `0 * NaN` are
        // NaN), so the last row solved tells for the whole run.
        self.finite &= x1.iter().all(|v| v.is_finite());
    }

    /// Back substitution of the rows not yet done (all of them without blocking),
    /// `x_j = b_j / U(j, j) - sum_e (U(j, j + e) / U(j, j)) x_{j+e}`, in place, and the check of
    /// the block passes.
    ///
    /// # Errors
    /// If the solution is not finite.
    pub(crate) fn finish(mut self) -> Result<Solved> {
        let n = self.n;
        self.ring = [[0.0; D]; 8];
        if self.tail > 0 {
            self.stored::<true>(self.tail, n, [0.0; D], [0.0; D]);
        } else {
            self.stored::<false>(0, n, [0.0; D], [0.0; D]);
        }
        if !self.finite {
            return Err(Error::invalid(
                "band matrix",
                "the solution is not finite: a right-hand side is not finite, or the system is too \
                 ill-conditioned",
            ));
        }
        // Each pass started from zeros where the solution is delta; the error it left in the state
        // it handed on is at most hmax (|delta_1| + .. + |delta_4|) per channel, the size of one
        // rounding error of the exact back substitution when below a quarter ulp.
        for &(end, hmax) in &self.passes {
            let hi = end + OVERLAP;
            let mut sum = [0.0; D];
            for k in 0..4 {
                let d = self.out.row(hi + k);
                for c in 0..D {
                    sum[c] += d[c].abs();
                }
            }
            for c in 0..D {
                if hmax * sum[c] > 0.25 * Real::EPSILON * self.amax[c] {
                    return Ok(Solved::Unblocked);
                }
            }
        }
        Ok(Solved::Done)
    }
}

/// Loads row `q` of `A` into a (zeroed) window position whose first column is `step`, and records the
/// magnitudes of its entries.
#[inline(always)]
fn load_row<const KL: usize, const KU: usize>(
    rows: &mut impl BandRows,
    n: usize,
    q: usize,
    step: usize,
    slot: &mut [Real; STREAM_WIDTH],
    cmax: &mut [Real; STREAM_WIDTH],
) -> Result<()> {
    const SW: usize = STREAM_WIDTH;
    let rw = KL + KU + 1;
    let mut buf = [0.0; SW];
    let f = rows.row(q, &mut buf);
    // Window columns 0..lim are inside row q's band and the matrix.
    let lim = (q + KU + 1).min(n) - step;
    if f + KL < q || f < step || f - step >= lim {
        return Err(outside_band(q, f));
    }
    let o = f - step;
    if let Some(e) = (lim - o..SW).find(|&e| buf[e] != 0.0) {
        return Err(outside_band(q, f + e));
    }
    // Constant indices into the window (so that it can stay in registers); the shift by o reads buf.
    // Rows that start on the diagonal of the new step (o = 0, every interior collocation row) skip
    // the shift.
    if o == 0 {
        slot[..rw].copy_from_slice(&buf[..rw]);
    } else {
        for c in 0..rw {
            slot[c] = if c >= o { buf[(c - o) & (SW - 1)] } else { 0.0 };
        }
    }
    for c in 0..rw {
        // A plain comparison (not f64::max): a NaN entry shows up as a non-finite pivot anyway.
        let a = slot[c].abs();
        if a > cmax[c] {
            cmax[c] = a;
        }
    }
    Ok(())
}

fn outside_band(i: usize, j: usize) -> Error {
    Error::invalid(
        "band matrix",
        format!("row {i} has an entry in column {j}, outside the declared band"),
    )
}

fn singular(j: usize, pivot: Real, scale: Real) -> Error {
    Error::invalid(
        "band matrix",
        format!(
            "singular to working precision: pivot {pivot:e} in column {j} against a largest column \
             entry of {scale:e}"
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic uniform numbers in [-1, 1) (xorshift).
    fn rng(seed: u64) -> impl FnMut() -> Real {
        let mut s = seed | 1;
        move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as Real / (1u64 << 53) as Real * 2.0 - 1.0
        }
    }

    /// Dense Gaussian elimination with partial pivoting, row-major `a` (n x n), `b` (n x nrhs).
    fn dense_solve(mut a: Vec<Real>, mut b: Vec<Real>, n: usize, nrhs: usize) -> Vec<Real> {
        for j in 0..n {
            let p = (j..n)
                .max_by(|&x, &y| a[x * n + j].abs().total_cmp(&a[y * n + j].abs()))
                .unwrap();
            for c in 0..n {
                a.swap(j * n + c, p * n + c);
            }
            for c in 0..nrhs {
                b.swap(j * nrhs + c, p * nrhs + c);
            }
            for i in j + 1..n {
                let f = a[i * n + j] / a[j * n + j];
                for c in j..n {
                    a[i * n + c] -= f * a[j * n + c];
                }
                for c in 0..nrhs {
                    b[i * nrhs + c] -= f * b[j * nrhs + c];
                }
            }
        }
        for j in (0..n).rev() {
            for c in 0..nrhs {
                let mut s = b[j * nrhs + c];
                for k in j + 1..n {
                    s -= a[j * n + k] * b[k * nrhs + c];
                }
                b[j * nrhs + c] = s / a[j * n + j];
            }
        }
        b
    }

    fn random_band(
        n: usize,
        kl: usize,
        ku: usize,
        seed: u64,
        weak_diag: bool,
    ) -> (BandMatrix, Vec<Real>) {
        let mut r = rng(seed);
        let mut m = BandMatrix::zeros(n, kl, ku).unwrap();
        let mut dense = vec![0.0; n * n];
        for i in 0..n {
            for j in i.saturating_sub(kl)..=(i + ku).min(n - 1) {
                // A weak diagonal forces row interchanges at almost every step.
                let v = if i == j && weak_diag { 1e-3 * r() } else { r() };
                m.set(i, j, v).unwrap();
                dense[i * n + j] = v;
            }
        }
        (m, dense)
    }

    #[test]
    fn agrees_with_dense_solve_for_many_shapes() {
        let mut seed = 7;
        for &(n, kl, ku) in &[
            (1, 0, 0),
            (1, 2, 2),
            (2, 1, 1),
            (5, 2, 2),
            (9, 1, 3),
            (9, 3, 1),
            (30, 2, 2),
            (40, 3, 3),
            (25, 0, 2),
            (25, 2, 0),
            (6, 7, 7),
        ] {
            // A weak diagonal forces interchanges; a triangular band with a weak diagonal would be
            // ill-conditioned by construction, so those shapes only get the strong one.
            let weak_cases: &[bool] = if kl > 0 && ku > 0 {
                &[false, true]
            } else {
                &[false]
            };
            for &weak in weak_cases {
                seed += 1;
                let (m, dense) = random_band(n, kl, ku, seed, weak);
                let nrhs = 1 + (seed as usize % 7);
                let mut r = rng(seed * 31);
                let b: Vec<Real> = (0..n * nrhs).map(|_| r()).collect();
                let reference = dense_solve(dense, b.clone(), n, nrhs);
                let lu = m.clone().factor().unwrap();
                let mut x = b.clone();
                lu.solve(&mut x, nrhs).unwrap();
                let scale = reference.iter().fold(1.0, |s: Real, v| s.max(v.abs()));
                for (a, e) in x.iter().zip(&reference) {
                    assert!(
                        (a - e).abs() <= 1e-10 * scale,
                        "n {n} kl {kl} ku {ku} weak {weak}: {a} vs {e}"
                    );
                }
                // The residual is small too.
                let mut ax = vec![0.0; n * nrhs];
                m.mul(&x, &mut ax, nrhs).unwrap();
                for (a, e) in ax.iter().zip(&b) {
                    assert!((a - e).abs() <= 1e-11 * scale, "residual {a} vs {e}");
                }
            }
        }
    }

    #[test]
    fn pivoting_handles_a_zero_leading_entry() {
        // [0 1; 1 0] needs an interchange at the first step.
        let mut m = BandMatrix::zeros(2, 1, 1).unwrap();
        m.set(0, 1, 1.0).unwrap();
        m.set(1, 0, 1.0).unwrap();
        let lu = m.factor().unwrap();
        let mut b = [3.0, 5.0];
        lu.solve(&mut b, 1).unwrap();
        assert_eq!(b, [5.0, 3.0]);
    }

    #[test]
    fn singular_systems_are_reported_with_the_column() {
        // Two equal rows.
        let mut m = BandMatrix::zeros(3, 1, 1).unwrap();
        for (i, j, v) in [
            (0, 0, 1.0),
            (0, 1, 2.0),
            (1, 0, 1.0),
            (1, 1, 2.0),
            (2, 2, 1.0),
        ] {
            m.set(i, j, v).unwrap();
        }
        match m.factor() {
            Err(Error::InvalidInput { what, reason }) => {
                assert_eq!(what, "band matrix");
                assert!(
                    reason.contains("singular") && reason.contains("column 1"),
                    "{reason}"
                );
            }
            other => panic!("expected a singular-matrix error, got {other:?}"),
        }
        // An all-zero matrix fails at column 0, a NaN entry too.
        let m = BandMatrix::zeros(4, 2, 2).unwrap();
        assert!(matches!(m.factor(), Err(Error::InvalidInput { .. })));
        let mut m = BandMatrix::zeros(2, 1, 1).unwrap();
        m.set(0, 0, Real::NAN).unwrap();
        m.set(1, 1, 1.0).unwrap();
        assert!(m.factor().is_err());
        // Numerically singular: the second row is the first times 3 up to one rounding.
        let mut m = BandMatrix::zeros(2, 1, 1).unwrap();
        for (i, j, v) in [(0, 0, 1.0), (0, 1, 3.0), (1, 0, 3.0), (1, 1, 9.0 + 1e-15)] {
            m.set(i, j, v).unwrap();
        }
        assert!(m.factor().is_err());
    }

    #[test]
    fn bad_shapes_are_errors_not_panics() {
        assert!(BandMatrix::zeros(0, 1, 1).is_err());
        assert!(BandMatrix::zeros(usize::MAX / 2, 2, 2).is_err());
        let mut m = BandMatrix::zeros(4, 1, 1).unwrap();
        assert!(m.set(0, 2, 1.0).is_err());
        assert!(m.set(3, 1, 1.0).is_err());
        assert!(m.set(4, 4, 1.0).is_err());
        assert!(m.set_row(1, 0, &[1.0, 2.0, 3.0]).is_ok());
        assert!(m.set_row(1, 0, &[1.0, 2.0, 3.0, 4.0]).is_err());
        assert_eq!(m.get(1, 2), 3.0);
        assert_eq!(m.get(0, 3), 0.0);
        for i in 0..4 {
            m.set(i, i, 4.0).unwrap();
        }
        let lu = m.factor().unwrap();
        let mut b = [0.0; 7];
        assert!(lu.solve(&mut b, 2).is_err());
        assert!(lu.solve(&mut [], 0).is_ok());
    }

    /// Streams the rows of `m` into [`solve_by_rows`].
    fn stream<const KL: usize, const KU: usize>(
        m: &BandMatrix,
        b: &mut [Real],
        nrhs: usize,
    ) -> Result<()> {
        let n = m.size();
        solve_by_rows::<KL, KU>(n, b, nrhs, |i: usize, buf: &mut [Real; STREAM_WIDTH]| {
            let f = i.saturating_sub(KL);
            for j in f..=(i + KU).min(n - 1) {
                buf[j - f] = m.get(i, j);
            }
            f
        })
    }

    fn check_stream<const KL: usize, const KU: usize>(n: usize, seed: u64, nrhs: usize) {
        for weak in [false, true] {
            let weak = weak && KL > 0 && KU > 0;
            let (m, dense) = random_band(n, KL, KU, seed, weak);
            let mut r = rng(seed * 17);
            let b: Vec<Real> = (0..n * nrhs).map(|_| r()).collect();
            let reference = dense_solve(dense, b.clone(), n, nrhs);
            let mut x = b.clone();
            stream::<KL, KU>(&m, &mut x, nrhs).unwrap();
            // The same pivots as the stored factorisation: agreement to rounding.
            let mut y = b.clone();
            m.clone().factor().unwrap().solve(&mut y, nrhs).unwrap();
            let scale = reference.iter().fold(1.0, |s: Real, v| s.max(v.abs()));
            for ((a, e), f) in x.iter().zip(&reference).zip(&y) {
                assert!(
                    (a - e).abs() <= 1e-10 * scale,
                    "KL {KL} KU {KU} n {n}: {a} vs {e}"
                );
                assert!(
                    (a - f).abs() <= 1e-13 * scale,
                    "KL {KL} KU {KU} n {n}: {a} vs LU {f}"
                );
            }
        }
    }

    #[test]
    fn streaming_solver_agrees_with_dense_and_stored_lu() {
        for (seed, &n) in [1usize, 2, 3, 7, 30, 64].iter().enumerate() {
            let seed = seed as u64 + 100;
            for nrhs in [1, 2, 3, 4, 6, 9] {
                check_stream::<2, 2>(n, seed, nrhs);
                check_stream::<1, 1>(n, seed + 1, nrhs);
                check_stream::<3, 3>(n, seed + 2, nrhs);
                check_stream::<1, 3>(n, seed + 3, nrhs);
                check_stream::<3, 1>(n, seed + 4, nrhs);
                check_stream::<0, 2>(n, seed + 5, nrhs);
                check_stream::<2, 0>(n, seed + 6, nrhs);
            }
        }
    }

    #[test]
    fn a_workspace_serves_solves_of_any_size() {
        let mut ws = BandWorkspace::default();
        for (k, &n) in [40usize, 5, 90, 1, 17].iter().enumerate() {
            let (m, dense) = random_band(n, 2, 2, 300 + k as u64, true);
            let nrhs = 1 + k % 3;
            let mut r = rng(77 + k as u64);
            let b: Vec<Real> = (0..n * nrhs).map(|_| r()).collect();
            let reference = dense_solve(dense, b.clone(), n, nrhs);
            let mut x = b.clone();
            solve_by_rows_in::<2, 2>(
                &mut ws,
                n,
                &mut x,
                nrhs,
                |i: usize, buf: &mut [Real; STREAM_WIDTH]| {
                    let f = i.saturating_sub(2);
                    for j in f..=(i + 2).min(n - 1) {
                        buf[j - f] = m.get(i, j);
                    }
                    f
                },
            )
            .unwrap();
            let scale = reference.iter().fold(1.0, |s: Real, v| s.max(v.abs()));
            for (a, e) in x.iter().zip(&reference) {
                assert!((a - e).abs() <= 1e-10 * scale, "n {n}: {a} vs {e}");
            }
        }
    }

    #[test]
    fn streaming_solver_reports_bad_rows_and_singular_systems() {
        let mut b = vec![1.0; 4];
        // An entry right of the band (row 0, column 3 with KU = 2).
        let r = solve_by_rows::<1, 2>(4, &mut b, 1, |i: usize, buf: &mut [Real; STREAM_WIDTH]| {
            buf[0] = 1.0;
            if i == 0 {
                buf[3] = 1.0;
            }
            i
        });
        assert!(
            matches!(r, Err(Error::InvalidInput { ref reason, .. }) if reason.contains("outside"))
        );
        // A first column left of the band.
        let r = solve_by_rows::<1, 1>(4, &mut b, 1, |i: usize, buf: &mut [Real; STREAM_WIDTH]| {
            buf[0] = 1.0;
            i.saturating_sub(2)
        });
        assert!(r.is_err());
        // Two equal rows.
        let r = solve_by_rows::<1, 1>(4, &mut b, 1, |i: usize, buf: &mut [Real; STREAM_WIDTH]| {
            buf[0] = 1.0;
            buf[1] = 1.0;
            if i == 3 { 2 } else { i.min(2) }
        });
        assert!(
            matches!(r, Err(Error::InvalidInput { ref reason, .. }) if reason.contains("singular"))
        );
        assert!(
            solve_by_rows::<1, 1>(0, &mut [], 1, |_: usize, _: &mut [Real; STREAM_WIDTH]| 0)
                .is_err()
        );
        assert!(
            solve_by_rows::<1, 1>(4, &mut b, 3, |i: usize, buf: &mut [Real; STREAM_WIDTH]| {
                buf[0] = 1.0;
                i
            })
            .is_err()
        );
    }

    /// Drives [`Penta`] through `x_j - x_{j+1} = b_j` (upper bidiagonal, so `x_j` is the sum of
    /// `b_j..`): a back substitution that never forgets its start.
    fn penta_bidiagonal(b: &[Real], blocked: bool) -> (Vec<Real>, Solved) {
        let n = b.len();
        let mut x = vec![[0.0; 1]; n];
        let mut u = vec![[0.0; 2]; n.max(2 * BLOCK_ROWS)];
        let mut pe = Penta::<1>::new(n, OutRows::new(&mut x), &mut u, blocked).unwrap();
        let row = |q: usize| {
            let mut buf = [0.0; STREAM_WIDTH];
            buf[0] = 1.0;
            if q + 1 < n {
                buf[1] = -1.0;
            }
            buf
        };
        for q in 0..3 {
            pe.load(q, 0, q, q, &row(q), &[b[q]]).unwrap();
        }
        for j in 0..n {
            let q = j + 3;
            if q + 1 < n {
                pe.step_load(j, &[0.0, 0.0, 1.0, -1.0, 0.0], &[b[q]])
                    .unwrap();
            } else {
                pe.step(j).unwrap();
                if q < n {
                    pe.load(2, j + 1, q, q, &row(q), &[b[q]]).unwrap();
                }
            }
        }
        let solved = pe.finish().unwrap();
        (x.into_iter().map(|v| v[0]).collect(), solved)
    }

    #[test]
    fn blocked_back_substitution_declines_a_recurrence_without_decay() {
        let n = BLOCKED_MIN_ROWS + 777;
        let mut r = rng(5);
        let b: Vec<Real> = (0..n).map(|_| r()).collect();
        let mut sums = vec![0.0; n];
        let mut acc = 0.0;
        for j in (0..n).rev() {
            acc += b[j];
            sums[j] = acc;
        }
        // The blocked passes cannot vouch for their start here, and say so.
        let (_, solved) = penta_bidiagonal(&b, true);
        assert_eq!(solved, Solved::Unblocked);
        let (x, solved) = penta_bidiagonal(&b, false);
        assert_eq!(solved, Solved::Done);
        for (j, (a, e)) in x.iter().zip(&sums).enumerate() {
            assert!(
                (a - e).abs() <= 1e-10 * (1.0 + e.abs()),
                "row {j}: {a} vs {e}"
            );
        }
    }
}
