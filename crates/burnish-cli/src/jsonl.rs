//! `burnish fk | ik | jacobian | dynamics`: JSON lines in, JSON lines out, SI units.
//!
//! Every input line gets exactly one output line, in order, so that callers can pair them: the answer,
//! or `{"error": "line N: ..."}` (a malformed line, invalid UTF-8, a line longer than
//! [`MAX_LINE_BYTES`], a non-finite result). The command exits with status 1 if any line failed
//! (robustness-defects.md D7, D8, D11, D20, D21).

use std::io::{BufRead, Write};

use anyhow::{Result, anyhow};
use burnish::dynamics::{Workspace, gravity_torques, mass_matrix, rnea};
use burnish::error::num;
use burnish::math::ROTATION_TOL;
use burnish::{Joints, Pose, Robot};
use nalgebra::{Matrix3, Matrix4, Rotation3, Translation3, UnitQuaternion};
use serde::Deserialize;
use serde_json::{Value, json};

/// Longest input line [bytes]; longer lines get an error and are skipped without being buffered.
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// Which command.
#[derive(Debug, Clone, Copy)]
pub enum Kind {
    /// `{"q":[6]}` -> `{"pose":[[4] x 4]}`.
    Fk,
    /// `{"pose":[[4] x 4], "seed":[6]?}` -> `{"solutions":[[6], ...]}`.
    Ik,
    /// `{"q":[6]}` -> `{"jacobian":[[6] x 6]}`.
    Jacobian,
    /// `{"q":[6],"qd":[6],"qdd":[6]}` -> `{"tau":[6]}`; `{"q":[6]}` -> `{"mass_matrix":[[6] x 6],"gravity":[6]}`.
    Dynamics,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct QIn {
    #[serde(deserialize_with = "burnish::exact::array::<_, 6>")]
    q: [f64; 6],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DynIn {
    #[serde(deserialize_with = "burnish::exact::array::<_, 6>")]
    q: [f64; 6],
    #[serde(default, deserialize_with = "burnish::exact::option::<_, 6>")]
    qd: Option<[f64; 6]>,
    #[serde(default, deserialize_with = "burnish::exact::option::<_, 6>")]
    qdd: Option<[f64; 6]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct IkIn {
    #[serde(deserialize_with = "burnish::exact::matrix::<_, 4, 4>")]
    pose: [[f64; 4]; 4],
    #[serde(default, deserialize_with = "burnish::exact::option::<_, 6>")]
    seed: Option<[f64; 6]>,
}

/// A homogeneous matrix as a pose, checking that it is a rigid transform.
///
/// # Errors
/// Non-finite elements, a last row other than `[0, 0, 0, 1]`, a 3x3 block that is not a rotation.
pub fn pose_from_rows(rows: &[[f64; 4]; 4]) -> Result<Pose> {
    let m = Matrix4::from_fn(|r, c| rows[r][c]);
    if let Some(k) = m.iter().position(|x| !x.is_finite()) {
        // nalgebra is column-major.
        return Err(anyhow!(
            "pose[{}][{}]: must be finite, got {}",
            k % 4,
            k / 4,
            num(m[k])
        ));
    }
    let last = [m[(3, 0)], m[(3, 1)], m[(3, 2)], m[(3, 3)]];
    if (last[0].abs() + last[1].abs() + last[2].abs() + (last[3] - 1.0).abs()) > 1e-9 {
        return Err(anyhow!(
            "pose: the last row must be [0, 0, 0, 1], got [{}]",
            last.map(num).join(", ")
        ));
    }
    let r: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into();
    let off = (r.transpose() * r - Matrix3::identity()).amax();
    if off > ROTATION_TOL || r.determinant() < 0.0 {
        return Err(anyhow!(
            "pose: the 3x3 block is not a rotation (|R^T R - I| = {off:.2e}, det = {:.6})",
            r.determinant()
        ));
    }
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(&r));
    Ok(Pose::from_parts(
        Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]),
        rotation,
    ))
}

fn pose_rows(p: &Pose) -> Value {
    let m = p.to_homogeneous();
    Value::Array(
        (0..4)
            .map(|r| json!([m[(r, 0)], m[(r, 1)], m[(r, 2)], m[(r, 3)]]))
            .collect(),
    )
}

fn finite(name: &str, xs: &[f64]) -> Result<()> {
    match xs.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(anyhow!("{name}[{i}]: must be finite, got {}", num(xs[i]))),
        None => Ok(()),
    }
}

/// Results are checked like inputs: a non-finite number is an error, never `null` (D11).
fn finite_out(name: &str, xs: &[f64]) -> Result<()> {
    match xs.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(anyhow!(
            "{name}[{i}] is {} for these inputs (out of any physical range)",
            xs[i]
        )),
        None => Ok(()),
    }
}

fn rows6(m: &nalgebra::Matrix6<f64>) -> Value {
    Value::Array(
        (0..6)
            .map(|r| Value::Array((0..6).map(|c| json!(m[(r, c)])).collect()))
            .collect(),
    )
}

/// A serde_json error without its "at line 1 column N" (every request is one line; the caller
/// numbers the lines), with the column kept.
fn json_error(e: &serde_json::Error) -> anyhow::Error {
    let text = crate::io::json_reason(e);
    let message = match text.rfind(" at line ") {
        Some(i) => &text[..i],
        None => &text,
    };
    anyhow!(
        "{} (column {})",
        burnish::error::shorten(message),
        e.column()
    )
}

/// One input line to one output value (`ws` is the dynamics workspace, reused across lines).
///
/// # Errors
/// A malformed request or a non-finite result, in one line.
pub fn answer(kind: Kind, robot: &Robot, ws: &mut Workspace, line: &str) -> Result<Value> {
    if line.trim().is_empty() {
        return Err(anyhow!("empty line"));
    }
    match kind {
        Kind::Fk | Kind::Jacobian => {
            let input: QIn = serde_json::from_str(line).map_err(|e| json_error(&e))?;
            finite("q", &input.q)?;
            let q = Joints::from(input.q);
            Ok(match kind {
                Kind::Fk => {
                    let p = robot.forward(&q);
                    finite_out("pose", p.to_homogeneous().as_slice())?;
                    json!({ "pose": pose_rows(&p) })
                }
                _ => {
                    let j = robot.jacobian(&q);
                    finite_out("jacobian", j.as_slice())?;
                    json!({ "jacobian": rows6(&j) })
                }
            })
        }
        Kind::Dynamics => {
            let input: DynIn = serde_json::from_str(line).map_err(|e| json_error(&e))?;
            finite("q", &input.q)?;
            let q = Joints::from(input.q);
            match (input.qd, input.qdd) {
                (Some(qd), Some(qdd)) => {
                    finite("qd", &qd)?;
                    finite("qdd", &qdd)?;
                    let tau = *rnea(robot, ws, &q, &Joints::from(qd), &Joints::from(qdd))?;
                    finite_out("tau", tau.as_slice())?;
                    Ok(json!({ "tau": tau.as_slice() }))
                }
                (None, None) => {
                    let m = *mass_matrix(robot, ws, &q)?;
                    let g = *gravity_torques(robot, ws, &q)?;
                    finite_out("mass_matrix", m.as_slice())?;
                    finite_out("gravity", g.as_slice())?;
                    Ok(json!({ "mass_matrix": rows6(&m), "gravity": g.as_slice() }))
                }
                _ => Err(anyhow!(
                    "give both qd and qdd (torques) or neither (mass matrix and gravity)"
                )),
            }
        }
        Kind::Ik => {
            let input: IkIn = serde_json::from_str(line).map_err(|e| json_error(&e))?;
            let pose = pose_from_rows(&input.pose)?;
            // Every in-range solution: each IK branch at every turn of the joints whose range
            // exceeds one turn (D23); with a seed, the nearest first.
            let seed = match input.seed {
                Some(seed) => {
                    finite("seed", &seed)?;
                    Some(Joints::from(seed))
                }
                None => None,
            };
            let mut all = Vec::new();
            robot.inverse_all(&pose, seed.as_ref(), &mut all)?;
            let list: Vec<Value> = all.iter().map(|s| json!(s.as_slice())).collect();
            let mut out = json!({ "solutions": list });
            if all.is_empty()
                && let Some(why) = robot.inverse(&pose).why_none()
            {
                out["reason"] = json!(why.to_string());
            }
            Ok(out)
        }
    }
}

/// One input line: its text, or why it cannot be read.
enum Line {
    Text(String),
    Bad(String),
}

/// Reads the next line (without its `\n` or `\r\n`), at most [`MAX_LINE_BYTES`] of it: a longer line
/// is consumed without being buffered and reported. `None` at the end of the input.
fn next_line(input: &mut impl BufRead, buf: &mut Vec<u8>) -> std::io::Result<Option<Line>> {
    buf.clear();
    let mut too_long = false;
    let mut any = false;
    loop {
        let chunk = input.fill_buf()?;
        if chunk.is_empty() {
            if !any {
                return Ok(None);
            }
            break;
        }
        any = true;
        let (take, done) = match chunk.iter().position(|&b| b == b'\n') {
            Some(i) => (i + 1, true),
            None => (chunk.len(), false),
        };
        let content = &chunk[..if done { take - 1 } else { take }];
        if !too_long {
            if buf.len() + content.len() > MAX_LINE_BYTES {
                too_long = true;
                buf.clear();
            } else {
                buf.extend_from_slice(content);
            }
        }
        input.consume(take);
        if done {
            break;
        }
    }
    if too_long {
        return Ok(Some(Line::Bad(format!(
            "longer than {MAX_LINE_BYTES} bytes"
        ))));
    }
    if buf.last() == Some(&b'\r') {
        buf.pop();
    }
    Ok(Some(match std::str::from_utf8(buf) {
        Ok(s) => Line::Text(s.to_string()),
        Err(e) => Line::Bad(format!(
            "not valid UTF-8 (invalid byte at offset {})",
            e.valid_up_to()
        )),
    }))
}

/// Runs a JSON-lines command over `input`, writing to `output`; returns the number of lines that
/// failed. A closed `output` ends the run early (not an error).
///
/// # Errors
/// A robot without inertial data for `dynamics`; read errors; write errors other than a closed pipe.
pub fn run(
    kind: Kind,
    robot: &Robot,
    mut input: impl BufRead,
    mut output: impl Write,
) -> Result<usize> {
    if matches!(kind, Kind::Dynamics)
        && let Err(e) =
            burnish::dynamics::gravity_torques(robot, &mut Workspace::new(), &Joints::zeros())
    {
        // The library's message names what to add (robot-file keys or URDF links).
        return Err(anyhow!(
            "robot {}: {e}",
            burnish::error::quote(robot.name())
        ));
    }
    let mut ws = Workspace::new();
    let mut buf = Vec::new();
    let mut failed = 0;
    let mut number = 0usize;
    while let Some(line) = next_line(&mut input, &mut buf)? {
        number += 1;
        let value = match line {
            Line::Text(text) => answer(kind, robot, &mut ws, &text),
            Line::Bad(why) => Err(anyhow!(why)),
        };
        let value = value.unwrap_or_else(|e| {
            failed += 1;
            json!({ "error": format!("line {number}: {}", format!("{e:#}").replace('\n', " ")) })
        });
        // Flush per line so that a caller can talk to us interactively through a pipe.
        if let Err(e) = writeln!(output, "{value}").and_then(|()| output.flush()) {
            crate::io::closed_or(e)?;
            break;
        }
    }
    Ok(failed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A JSON number of any size, or an element of another type.
    fn element() -> impl Strategy<Value = String> {
        prop_oneof![
            any::<f64>()
                .prop_filter("finite", |x| x.is_finite())
                .prop_map(|x| format!("{x:e}")),
            (-10i32..10).prop_map(|i| i.to_string()),
            Just("1e999".to_string()),
            Just("null".to_string()),
            Just("\"x\"".to_string()),
            Just("[]".to_string()),
        ]
    }

    fn array(n: std::ops::Range<usize>) -> impl Strategy<Value = String> {
        prop::collection::vec(element(), n).prop_map(|v| format!("[{}]", v.join(",")))
    }

    /// Requests of every command's shape, and malformed ones.
    fn request() -> impl Strategy<Value = String> {
        prop_oneof![
            array(4..8).prop_map(|q| format!("{{\"q\":{q}}}")),
            (array(5..8), array(5..8), array(5..8))
                .prop_map(|(q, a, b)| format!("{{\"q\":{q},\"qd\":{a},\"qdd\":{b}}}")),
            (
                prop::collection::vec(array(3..6), 3..6),
                prop::option::of(array(6..7))
            )
                .prop_map(|(rows, seed)| {
                    let pose = format!("[{}]", rows.join(","));
                    match seed {
                        Some(s) => format!("{{\"pose\":{pose},\"seed\":{s}}}"),
                        None => format!("{{\"pose\":{pose}}}"),
                    }
                }),
            ".{0,60}",
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { failure_persistence: None, ..ProptestConfig::with_cases(400) })]

        #[test]
        fn arbitrary_lines_get_one_answer_each_and_never_panic(
            reqs in prop::collection::vec(request(), 1..6),
            junk in prop::collection::vec(any::<u8>(), 0..80),
        ) {
            let robot = Robot::irb120();
            let mut input = reqs.join("\n").into_bytes();
            input.push(b'\n');
            input.extend_from_slice(&junk);
            let expected = input.split(|&b| b == b'\n').filter(|_| true).count()
                - usize::from(input.last() == Some(&b'\n'));
            for kind in [Kind::Fk, Kind::Ik, Kind::Jacobian, Kind::Dynamics] {
                let mut out = Vec::new();
                let failed = run(kind, &robot, std::io::Cursor::new(&input), &mut out).unwrap();
                let text = String::from_utf8(out).unwrap();
                let answers: Vec<&str> = text.lines().collect();
                prop_assert_eq!(answers.len(), expected);
                let errors = answers.iter().filter(|l| l.starts_with("{\"error\":\"line ")).count();
                prop_assert_eq!(errors, failed);
                for a in answers {
                    let v: Value = serde_json::from_str(a).unwrap();
                    prop_assert!(v.is_object());
                    // An answer holds numbers only: a non-finite result is an error line instead.
                    if v.get("error").is_none() {
                        prop_assert!(!a.contains("null"), "{}", a);
                    }
                }
            }
        }
    }

    fn lines(input: &[u8]) -> Vec<String> {
        let mut r = std::io::Cursor::new(input.to_vec());
        let mut buf = Vec::new();
        let mut out = Vec::new();
        while let Some(l) = next_line(&mut r, &mut buf).unwrap() {
            out.push(match l {
                Line::Text(s) => s,
                Line::Bad(w) => format!("BAD {w}"),
            });
        }
        out
    }

    #[test]
    fn lines_are_split_bounded_and_checked() {
        assert_eq!(lines(b"a\nb\r\n\nc"), ["a", "b", "", "c"]);
        assert_eq!(lines(b""), Vec::<String>::new());
        let bad = lines(b"x\n\xff\ny\n");
        assert_eq!(bad[0], "x");
        assert!(bad[1].starts_with("BAD not valid UTF-8"));
        assert_eq!(bad[2], "y");
        let mut long = vec![b'1'; MAX_LINE_BYTES + 10];
        long.extend_from_slice(b"\nok\n");
        let l = lines(&long);
        assert!(l[0].starts_with("BAD longer than"));
        assert_eq!(l[1], "ok");
    }
}
