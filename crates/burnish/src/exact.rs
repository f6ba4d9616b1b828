//! Fixed-length arrays read exactly, for `#[serde(deserialize_with = ...)]`: serde's own array
//! impls stop reading after `N` elements, so a TOML array with extra elements (even of another
//! type) went through silently, and JSON ones failed with "trailing characters"
//! (robustness-defects.md D6, D20). These read the whole sequence and name the length they expected
//! and the length they got.
//!
//! ```
//! #[derive(serde::Deserialize)]
//! struct Frame {
//!     #[serde(deserialize_with = "burnish::exact::array::<_, 3>")]
//!     xyz_mm: [f64; 3],
//! }
//! assert!(toml::from_str::<Frame>("xyz_mm = [1.0, 2.0, 3.0]").is_ok());
//! let e = toml::from_str::<Frame>("xyz_mm = [1.0, 2.0, 3.0, 4.0]").err().unwrap();
//! assert!(e.to_string().contains("expected 3 numbers, got 4"));
//! ```

use serde::de::{Deserializer, Error as _, IgnoredAny, SeqAccess, Visitor};

struct Exact<const N: usize>;

impl<'de, const N: usize> Visitor<'de> for Exact<N> {
    type Value = [f64; N];

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "an array of {N} numbers")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[f64; N], A::Error> {
        let mut out = [0.0; N];
        for (i, slot) in out.iter_mut().enumerate() {
            *slot = seq
                .next_element::<f64>()?
                .ok_or_else(|| A::Error::custom(format!("expected {N} numbers, got {i}")))?;
        }
        let mut extra = 0usize;
        while seq.next_element::<IgnoredAny>()?.is_some() {
            extra += 1;
        }
        if extra > 0 {
            return Err(A::Error::custom(format!(
                "expected {N} numbers, got {}",
                N + extra
            )));
        }
        Ok(out)
    }
}

struct Rows<const R: usize, const C: usize>;

/// One row of a matrix, read exactly.
struct Row<const C: usize>([f64; C]);

impl<'de, const C: usize> serde::Deserialize<'de> for Row<C> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        array::<D, C>(d).map(Row)
    }
}

impl<'de, const R: usize, const C: usize> Visitor<'de> for Rows<R, C> {
    type Value = [[f64; C]; R];

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{R} rows of {C} numbers")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[[f64; C]; R], A::Error> {
        let mut out = [[0.0; C]; R];
        for (i, slot) in out.iter_mut().enumerate() {
            *slot = seq
                .next_element::<Row<C>>()
                .map_err(|e| A::Error::custom(format!("row {i}: {e}")))?
                .ok_or_else(|| A::Error::custom(format!("expected {R} rows, got {i}")))?
                .0;
        }
        let mut extra = 0usize;
        while seq.next_element::<IgnoredAny>()?.is_some() {
            extra += 1;
        }
        if extra > 0 {
            return Err(A::Error::custom(format!(
                "expected {R} rows, got {}",
                R + extra
            )));
        }
        Ok(out)
    }
}

/// `[f64; N]`, exactly `N` elements.
///
/// # Errors
/// The deserializer's error naming the expected and the actual length.
pub fn array<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
    d.deserialize_seq(Exact::<N>)
}

/// `Option<[f64; N]>`, exactly `N` elements when present (use with `#[serde(default)]`).
///
/// # Errors
/// As [`array`].
pub fn option<'de, D: Deserializer<'de>, const N: usize>(
    d: D,
) -> Result<Option<[f64; N]>, D::Error> {
    array::<D, N>(d).map(Some)
}

/// `[[f64; C]; R]`, exactly `R` rows of exactly `C` elements.
///
/// # Errors
/// As [`array`], naming the row.
pub fn matrix<'de, D: Deserializer<'de>, const R: usize, const C: usize>(
    d: D,
) -> Result<[[f64; C]; R], D::Error> {
    d.deserialize_seq(Rows::<R, C>)
}

/// Any number of rows of exactly `C` numbers.
struct VecRows<const C: usize>;

impl<'de, const C: usize> Visitor<'de> for VecRows<C> {
    type Value = Vec<[f64; C]>;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "rows of {C} numbers")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<[f64; C]>, A::Error> {
        let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1 << 16));
        while let Some(row) = seq
            .next_element::<Row<C>>()
            .map_err(|e| A::Error::custom(format!("row {}: {e}", out.len())))?
        {
            out.push(row.0);
        }
        Ok(out)
    }
}

/// `Vec<[f64; C]>`, every row exactly `C` elements (serde's arrays read the first `C` and leave
/// the rest, which JSON then reports as "trailing characters").
///
/// # Errors
/// As [`array`], naming the row.
pub fn rows<'de, D: Deserializer<'de>, const C: usize>(d: D) -> Result<Vec<[f64; C]>, D::Error> {
    d.deserialize_seq(VecRows::<C>)
}

/// `Option<Vec<[f64; C]>>` as [`rows`] when present (use with `#[serde(default)]`).
///
/// # Errors
/// As [`rows`].
pub fn option_rows<'de, D: Deserializer<'de>, const C: usize>(
    d: D,
) -> Result<Option<Vec<[f64; C]>>, D::Error> {
    rows::<D, C>(d).map(Some)
}
