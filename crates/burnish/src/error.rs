//! The library's error type. Every variant names the place (key, node, joint) and the offending value.

use crate::math::Real;

/// Convenience alias for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;

/// Everything that can go wrong in Burnish on bad input or impossible requests.
///
/// Joint and node numbers in the messages are 1-based for joints (as on the robot) and 0-based for
/// nodes (as in `nodes.csv`); the fields hold the same numbers as the messages.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A configuration or robot-file value is missing, malformed or out of its domain.
    #[error("{key}: {reason}")]
    Config {
        /// The key path, e.g. `joint[3].min_deg`.
        key: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The kinematic structure of a robot table is not one the analytic solver handles.
    #[error("unsupported kinematic structure: {reason}")]
    Structure {
        /// Which structural condition fails.
        reason: String,
    },
    /// A URDF document cannot be used: malformed XML, an element with a bad value, or a chain that is
    /// not six revolute joints.
    #[error("URDF {element}{}: {reason}", line.map_or(String::new(), |l| format!(" (line {l})")))]
    Urdf {
        /// The element, e.g. `joint "joint_2" <origin>`, or `document`.
        element: String,
        /// Its line in the file, where it can be told.
        line: Option<usize>,
        /// What is wrong.
        reason: String,
    },
    /// An input value is not finite.
    #[error("{what} is not finite ({value})")]
    NonFinite {
        /// Which input, e.g. `q[3]`.
        what: String,
        /// The value found.
        value: Real,
    },
    /// An input does not satisfy a precondition (shape, ordering, domain).
    #[error("{what}: {reason}")]
    InvalidInput {
        /// Which input.
        what: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A path node has no inverse-kinematics solution inside the joint ranges.
    #[error(
        "node {node} at ({}, {}, {}) mm is unreachable: {reason}",
        fixed(position_m[0] * 1e3, 1), fixed(position_m[1] * 1e3, 1), fixed(position_m[2] * 1e3, 1)
    )]
    Unreachable {
        /// Node index (0-based).
        node: usize,
        /// Node position in the base frame [m].
        position_m: [Real; 3],
        /// Why no solution exists.
        reason: String,
    },
    /// The Jacobian at a node is too ill-conditioned to map Cartesian rates to joint rates.
    #[error(
        "Jacobian at node {node} is near-singular: condition number {condition:.3e} exceeds {bound:.3e}"
    )]
    Singular {
        /// Node index (0-based).
        node: usize,
        /// Condition number found (2-norm, SI units).
        condition: Real,
        /// The configured bound.
        bound: Real,
    },
    /// The best continuation of the IK branch would move a joint by more than the allowed step.
    #[error(
        "branch discontinuity at node {node}: joint {joint} would move {} deg (max step {} deg)",
        fixed(step_rad.to_degrees(), 1), approx(max_step_rad.to_degrees())
    )]
    BranchJump {
        /// Node index (0-based).
        node: usize,
        /// Joint number (1-based).
        joint: usize,
        /// The step the joint would make [rad].
        step_rad: Real,
        /// The configured maximum step [rad].
        max_step_rad: Real,
    },
    /// A file or text could not be parsed (TOML, JSON, URDF, a mesh).
    #[error("{file}{}: {reason}", line.map(|l| format!(", line {l}")).unwrap_or_default())]
    Parse {
        /// What was parsed: a file name, or a description such as `examples/paper.toml (built in)`.
        file: String,
        /// 1-based line, where the parser can tell.
        line: Option<usize>,
        /// What is wrong (shortened, control characters escaped).
        reason: String,
    },
    /// Reading or writing a file failed.
    #[error("{what}: {reason}")]
    Io {
        /// What was being done, naming the file: `reading config plan.toml`.
        what: String,
        /// The operating system's reason.
        reason: String,
    },
    /// An error with the place it happened in: `robot file x.toml: joint[3].min_deg: ...`.
    // Not a `source` in the std::error::Error sense: the message already holds the inner one, and
    // error-chain printers (anyhow's `{:#}`) would print it twice.
    #[error("{context}: {inner}")]
    Context {
        /// Where.
        context: String,
        /// What.
        inner: Box<Error>,
    },
    /// No timing satisfies the limits along a path (a time-optimal scaling's request is impossible).
    #[error("infeasible at path parameter s = {}: {reason}", approx(*s))]
    Infeasible {
        /// Where along the path [unit of s].
        s: Real,
        /// What cannot be satisfied.
        reason: String,
    },
    /// A joint value lies outside its range.
    #[error(
        "joint {joint} at {:.3} deg is outside its range [{:.3}, {:.3}] deg",
        value.to_degrees(), min.to_degrees(), max.to_degrees()
    )]
    JointLimit {
        /// Joint number (1-based).
        joint: usize,
        /// The value [rad].
        value: Real,
        /// Lower limit [rad].
        min: Real,
        /// Upper limit [rad].
        max: Real,
    },
    /// A mesh file cannot be read or describes no usable surface (issue 11).
    #[error("{file}: {place}: {reason}")]
    Mesh {
        /// The file (or the name given to an in-memory mesh).
        file: String,
        /// Where in it: `triangle 12`, `vertex 3`, `header`, `units`.
        place: String,
        /// What is wrong.
        reason: String,
    },
}

impl Error {
    /// Shorthand for [`Error::Config`].
    pub fn config(key: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Config {
            key: key.into(),
            reason: reason.into(),
        }
    }

    /// An [`Error::Io`] from an I/O error, `what` naming the operation and the file.
    pub fn io(what: impl Into<String>, e: &std::io::Error) -> Self {
        Error::Io {
            what: what.into(),
            reason: e.to_string(),
        }
    }

    /// This error inside `context` (a file, a section), as [`Error::Context`].
    pub fn within(self, context: impl Into<String>) -> Self {
        Error::Context {
            context: context.into(),
            inner: Box::new(self),
        }
    }

    /// This error with its [`Error::Config`] key and reason (past any [`Error::Context`])
    /// rewritten by `rekey`; other errors are returned unchanged. The one place where a layer
    /// renames a key to what its user wrote (a library key such as `resolution_mm` becomes the
    /// request's `surface.resolution_mm`).
    pub fn rekeyed(self, rekey: impl FnOnce(String, String) -> (String, String)) -> Self {
        match self {
            Error::Context { context, inner } => Error::Context {
                context,
                inner: Box::new(inner.rekeyed(rekey)),
            },
            Error::Config { key, reason } => {
                let (key, reason) = rekey(key, reason);
                Error::Config { key, reason }
            }
            other => other,
        }
    }

    /// This error as the user of `section` sees it: an [`Error::Config`] key gets the prefix
    /// `section.` (unless it has it already: "process.process.depth_um" would be doubled), and any
    /// other error is put [`within`](Error::within) the section.
    pub fn in_section(self, section: &str) -> Self {
        if !matches!(self.root(), Error::Config { .. }) {
            return self.within(section);
        }
        self.rekeyed(|key, reason| {
            let key = match key.strip_prefix(section) {
                Some(rest) if rest.starts_with('.') => key,
                _ => format!("{section}.{key}"),
            };
            (key, reason)
        })
    }

    /// The innermost error, past any [`Error::Context`].
    pub fn root(&self) -> &Error {
        match self {
            Error::Context { inner, .. } => inner.root(),
            other => other,
        }
    }

    /// Shorthand for [`Error::Mesh`].
    pub fn mesh(
        file: impl Into<String>,
        place: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        Error::Mesh {
            file: file.into(),
            place: place.into(),
            reason: reason.into(),
        }
    }

    /// Shorthand for [`Error::InvalidInput`].
    pub fn invalid(what: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::InvalidInput {
            what: what.into(),
            reason: reason.into(),
        }
    }
}

/// Checks that every value of a slice is finite, naming the first offender as `name[i]`.
pub fn check_finite(name: &str, xs: &[Real]) -> Result<()> {
    match xs.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(Error::NonFinite {
            what: format!("{name}[{i}]"),
            value: xs[i],
        }),
    }
}

/// Longest value quoted in a message [characters]; longer values are shortened (robustness-defects.md
/// D17).
pub const MAX_QUOTED_CHARS: usize = 200;

/// A user-supplied text as it appears in messages: in double quotes, control characters escaped
/// (`\n`, `\u{0}`), shortened to [`MAX_QUOTED_CHARS`] characters with the number left out.
pub fn quote(s: &str) -> String {
    format!("\"{}\"", shorten(s))
}

/// A text for a message without quotes: control characters escaped, shortened to
/// [`MAX_QUOTED_CHARS`] characters.
pub fn shorten(s: &str) -> String {
    let mut out = String::new();
    for (count, c) in s.chars().enumerate() {
        if count == MAX_QUOTED_CHARS {
            let rest = s.chars().count() - count;
            out.push_str(&format!("... ({rest} more characters)"));
            break;
        }
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// A number as it appears in messages: the shortest text that reads back to the same value, in
/// scientific notation when the plain form is long (`1e308`, not 309 digits).
pub fn num(x: Real) -> String {
    let plain = format!("{x}");
    if plain.len() <= 12 {
        return plain;
    }
    let sci = format!("{x:e}");
    if sci.len() < plain.len() { sci } else { plain }
}

/// A computed number for messages, to 6 significant digits (`59999999999.999985` reads as
/// `6e10`); values the user typed are quoted exactly with [`num`].
pub fn approx(x: Real) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let rounded: Real = format!("{x:.5e}").parse().unwrap_or(x);
    num(rounded)
}

/// A number with `digits` decimals for messages, in scientific notation when it is huge (a hostile
/// `1e308` would print 309 digits).
pub fn fixed(x: Real, digits: usize) -> String {
    if x.is_finite() && x.abs() < 1e9 {
        format!("{x:.digits$}")
    } else {
        format!("{x:.digits$e}")
    }
}

/// The 1-based line a TOML error points at and that line's text (trimmed), when the parser gives
/// a span.
pub(crate) fn toml_line<'a>(text: &'a str, e: &toml::de::Error) -> Option<(usize, &'a str)> {
    let span = e.span()?;
    let start = span.start.min(text.len());
    // The span may fall inside a multi-byte character of hostile input: find a boundary.
    let start = (0..=start)
        .rev()
        .find(|&i| text.is_char_boundary(i))
        .unwrap_or(0);
    let line_no = text[..start].matches('\n').count() + 1;
    Some((line_no, text.lines().nth(line_no - 1).unwrap_or("").trim()))
}

/// serde's message with the Rust types it quotes (`expected struct SurfaceSpec`, `as i128`)
/// replaced by what the user wrote there: `container` is "a table" for TOML, "an object" for JSON.
pub fn plain_serde_message(message: &str, container: &str) -> String {
    const STRUCT: &str = "expected struct ";
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(i) = rest.find(STRUCT) {
        out.push_str(&rest[..i]);
        out.push_str("expected ");
        out.push_str(container);
        let after = &rest[i + STRUCT.len()..];
        let end = after
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(after.len());
        rest = &after[end..];
    }
    out.push_str(rest);
    // An integer beyond i64 is "integer `99999999999999999999` as i128": the width is ours, as are
    // the names of the number types.
    for (rust, plain) in [
        ("` as i128", "`"),
        ("expected f64", "expected a number"),
        ("expected usize", "expected a whole number >= 0"),
        ("expected u64", "expected a whole number >= 0"),
        ("expected u32", "expected a whole number >= 0"),
        ("expected i64", "expected a whole number"),
    ] {
        out = out.replace(rust, plain);
    }
    out
}

/// A TOML error's own message on one line, shortened, with the numbers it quotes in the form
/// [`num`] gives: serde spells out the value of a mistyped float digit by digit (`radius = 1e300`
/// came back as "invalid type: floating point `1000...`", 301 digits).
pub(crate) fn toml_message(e: &toml::de::Error) -> String {
    let message = plain_serde_message(&e.message().replace('\n', " "), "a table");
    let mut out = String::with_capacity(message.len());
    // Every other piece between backticks is quoted.
    for (i, piece) in message.trim().split('`').enumerate() {
        if i > 0 {
            out.push('`');
        }
        match piece.parse::<Real>() {
            Ok(v) if i % 2 == 1 && piece.len() > 20 && v.is_finite() => out.push_str(&num(v)),
            _ => out.push_str(piece),
        }
    }
    shorten(&out)
}

/// A TOML error as an [`Error::Parse`] naming the source, the line and (shortened) its text.
pub fn toml_error(source: &str, text: &str, e: &toml::de::Error) -> Error {
    let mut line = None;
    let mut reason = toml_message(e);
    if let Some((line_no, shown)) = toml_line(text, e) {
        line = Some(line_no);
        reason = format!("`{}`: {reason}", shorten(shown));
    }
    Error::Parse {
        file: shorten(source),
        line,
        reason,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serde_messages_say_table_or_object_not_the_rust_type() {
        assert_eq!(
            plain_serde_message(
                "invalid type: integer `5`, expected struct SurfaceSpec at line 1 column 54",
                "an object"
            ),
            "invalid type: integer `5`, expected an object at line 1 column 54"
        );
        assert_eq!(
            plain_serde_message("expected struct A_1, expected struct B", "a table"),
            "expected a table, expected a table"
        );
        assert_eq!(
            plain_serde_message(
                "integer `99999999999999999999` as i128, expected f64",
                "a table"
            ),
            "integer `99999999999999999999`, expected a number"
        );
        let unchanged = "invalid type: integer `5`, expected a sequence";
        assert_eq!(plain_serde_message(unchanged, "a table"), unchanged);
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct Outer {
            inner: Inner,
        }
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct Inner {
            x: Real,
        }
        let text = "inner = 5\n";
        let e = toml::from_str::<Outer>(text).unwrap_err();
        let m = toml_error("cell.toml", text, &e).to_string();
        assert!(
            m.contains("expected a table") && !m.contains("Inner"),
            "{m}"
        );
    }

    #[test]
    fn toml_errors_quote_mistyped_floats_as_numbers_not_digit_runs() {
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct Named {
            name: String,
        }
        for (value, quoted) in [
            ("1e300", "`1e300`"),
            ("-1e-300", "`-1e-300`"),
            ("2.5", "`2.5`"),
        ] {
            let text = format!("# a comment\nname = {value}\n");
            let e = toml::from_str::<Named>(&text).unwrap_err();
            let m = toml_error("cell.toml", &text, &e).to_string();
            assert!(
                m.contains("line 2")
                    && m.contains(&format!("`name = {value}`"))
                    && m.contains(&format!("floating point {quoted}")),
                "{m}"
            );
            assert!(m.len() < 150, "{m}");
            // The robot-file form says the same.
            let e = crate::robot::RobotFile::parse(&format!("name = {value}\n")).unwrap_err();
            assert!(
                e.to_string().contains(&format!("floating point {quoted}")),
                "{e}"
            );
        }
    }

    #[test]
    fn in_section_prefixes_a_config_key_once_and_wraps_other_errors() {
        let e = Error::config("depth_um", "too deep").in_section("process");
        assert_eq!(
            e.to_string(),
            Error::config("process.depth_um", "too deep").to_string()
        );
        // A key that names the section already is kept ("process.process.depth_um" was doubled),
        // but a key that only starts with the same letters is not one of its keys.
        let e = Error::config("process.depth_um", "too deep").in_section("process");
        assert!(matches!(e, Error::Config { ref key, .. } if key == "process.depth_um"));
        let e = Error::config("processes", "x").in_section("process");
        assert!(matches!(e, Error::Config { ref key, .. } if key == "process.processes"));
        // Past a context, the key is still renamed and the context kept.
        let e = Error::config("sigma_mm", "x")
            .within("tool file")
            .in_section("tool");
        match &e {
            Error::Context { context, inner } => {
                assert_eq!(context, "tool file");
                assert!(matches!(&**inner, Error::Config { key, .. } if key == "tool.sigma_mm"));
            }
            other => panic!("{other:?}"),
        }
        let e = Error::invalid("grid", "empty").in_section("surface");
        assert!(matches!(&e, Error::Context { context, .. } if context == "surface"));
    }

    #[test]
    fn rekeyed_changes_only_config_errors() {
        let e = Error::config("resolution_mm", "too fine")
            .rekeyed(|_, reason| ("surface.resolution_mm".into(), format!("{reason}!")));
        assert!(matches!(&e, Error::Config { key, reason }
            if key == "surface.resolution_mm" && reason == "too fine!"));
        let e = Error::invalid("t", "unsorted").rekeyed(|_, _| unreachable!());
        assert!(matches!(e, Error::InvalidInput { .. }));
    }
}
