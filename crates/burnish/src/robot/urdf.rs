//! URDF import: a base link and a tip link choose a serial chain of six revolute joints in the
//! document's tree (parsed by `urdf-rs`), converted to a [`SerialChain`] with limits and inertial
//! data.
//!
//! - The base defaults to the root link, the tip to the single leaf below the base that is six moving
//!   joints away (an error lists the candidates when there are several).
//! - Fixed joints are folded into their neighbours (before joint 1 into the chain's base, after joint 6
//!   into its flange, elsewhere into the next joint's origin); `revolute` and `continuous` joints are
//!   the axes. `prismatic`, `floating`, `planar`, `spherical` or mimic joints in the chain are errors.
//! - Limits and speeds (and efforts, accelerations and jerks where given) come from `<limit>` in SI. A
//!   `continuous` joint gets the range `[-4 pi, 4 pi]` ([`CONTINUOUS_RANGE_RAD`]).
//! - `<inertial>` (mass, origin xyz/rpy, tensor about the centre of mass) of each moving link, and of
//!   every link that hangs on it off the chain, feeds the dynamics. A moving joint off the chain (a
//!   gripper's finger, a spindle) is held at its zero position, as Pinocchio's reduced model locks it
//!   at the neutral configuration: the links beyond it count as fixed to the chain link it hangs on,
//!   unless it mimics a joint of the chain, directly or through other mimic joints (they would move
//!   with the arm, which a six-joint model cannot carry: they are left out, where Pinocchio without
//!   mimic support would lock them). A moving link with no `<inertial>` on itself or on any link
//!   hanging on it leaves the robot without inertia, and the dynamics then names the link.
//!
//! Errors ([`Error::Urdf`]) name the element and, where it can be found in the text, its line: the
//! parser's own faults (a missing attribute, a word that is not a number) are placed by a check of
//! the elements against the schema it reads, and a vector attribute with a word that is not a number,
//! which the parser would drop, is refused before it parses.
//! Xacro markup is refused with the advice to run `xacro` first.

use std::collections::{HashMap, HashSet};

use nalgebra::{Translation3, UnitQuaternion};

use super::chain::{ChainJoint, SerialChain};
use super::urdf_schema::{self, Kind};
use super::{JointLimit, Robot};
use crate::dynamics::model::{DynamicParams, RigidBody};
use crate::error::{Error, Result};
use crate::math::{DOF, Mat3, Pose, Real, Vec3};

/// The half-range given to a `continuous` joint (URDF: unlimited) [rad]: two turns each way
/// (`[-4 pi, 4 pi]`), so that a path may cross +-pi, and wind on, without meeting a limit.
pub const CONTINUOUS_RANGE_RAD: Real = 2.0 * std::f64::consts::TAU;

/// How each front end names the base-link choice, for messages.
const BASE_LINK_KEYS: &str = "--base-link, or base_link in an experiment file or in Python";
/// How each front end names the tip-link choice, for messages.
const TIP_LINK_KEYS: &str = "--tip-link, or tip_link in an experiment file or in Python";

/// Largest URDF text read [bytes] (64 MiB): the importer holds the whole document.
pub const MAX_URDF_BYTES: usize = 64 << 20;

/// Line numbers of byte offsets by binary search over the line starts: the index looks up a line per
/// element, and counting from the start each time made a 10 000-link file take 21 s.
pub(super) struct Lines(Vec<usize>);

impl Lines {
    pub(super) fn new(text: &str) -> Lines {
        let mut starts = vec![0];
        starts.extend(
            text.bytes()
                .enumerate()
                .filter(|&(_, b)| b == b'\n')
                .map(|(i, _)| i + 1),
        );
        Lines(starts)
    }

    /// The 1-based line of byte offset `at`.
    pub(super) fn of(&self, at: usize) -> usize {
        self.0.partition_point(|&s| s <= at)
    }
}

/// `text` with the insides of comments and CDATA sections blanked (newlines kept), so that the text
/// scans (element lines, `<inertial>` presence, xacro markup) see the same elements as the parser:
/// a commented-out `<inertial>` is not an inertial, and a comment naming a joint is not the joint.
fn without_comments(text: &str) -> String {
    let mut out = text.as_bytes().to_vec();
    let mut from = 0;
    loop {
        let rest = &text[from..];
        let Some((at, open, close)) = [("<!--", "-->"), ("<![CDATA[", "]]>")]
            .iter()
            .filter_map(|&(o, c)| rest.find(o).map(|i| (from + i, o, c)))
            .min_by_key(|&(i, _, _)| i)
        else {
            break;
        };
        let end = text[at + open.len()..]
            .find(close)
            .map_or(text.len(), |e| at + open.len() + e + close.len());
        for b in &mut out[at..end] {
            if *b != b'\n' {
                *b = b' ';
            }
        }
        from = end;
    }
    // Only whole comments were blanked, and with ASCII spaces: still UTF-8.
    String::from_utf8(out).unwrap_or_else(|_| text.to_string())
}

/// An attribute value with XML's predefined entities replaced, as the parser reads it.
pub(super) fn unescape(v: &str) -> std::borrow::Cow<'_, str> {
    if !v.contains('&') {
        return v.into();
    }
    v.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
        .into()
}

/// The start tags `<tag ...>` of `text` with their byte offsets and the text of the tag.
fn start_tags<'a>(text: &'a str, tag: &'a str) -> impl Iterator<Item = (usize, &'a str)> + 'a {
    let open = format!("<{tag}");
    let mut from = 0;
    std::iter::from_fn(move || {
        loop {
            let i = from + text.get(from..)?.find(&open)?;
            from = i + open.len();
            // `<link` must not match `<linkage`.
            let next = text[from..].chars().next()?;
            if !(next.is_whitespace() || next == '>' || next == '/') {
                continue;
            }
            let end = text[from..].find('>').map_or(text.len(), |e| from + e + 1);
            return Some((i, &text[i..end]));
        }
    })
}

/// The value of attribute `name` in a start tag's text.
fn attribute<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let mut rest = tag;
    while let Some(i) = rest.find(name) {
        let before_ok = rest[..i].chars().last().is_some_and(|c| c.is_whitespace());
        let after = rest[i + name.len()..].trim_start();
        if before_ok && let Some(after) = after.strip_prefix('=') {
            let after = after.trim_start();
            let quote = after.chars().next()?;
            if quote == '"' || quote == '\'' {
                let body = &after[1..];
                return body.find(quote).map(|e| &body[..e]);
            }
        }
        rest = &rest[i + name.len()..];
    }
    None
}

/// Where the elements are in the text: the line of each named joint and link, and which links have an
/// `<inertial>` child (urdf-rs fills in a zero body for a link without one).
struct TextIndex {
    joint_lines: HashMap<String, usize>,
    link_lines: HashMap<String, usize>,
    with_inertial: HashSet<String>,
}

impl TextIndex {
    /// The index of `text`, given with its comments blanked ([`without_comments`]).
    fn new(text: &str, lines: &Lines) -> TextIndex {
        let mut joint_lines = HashMap::new();
        for (at, tag) in start_tags(text, "joint") {
            if let Some(n) = attribute(tag, "name") {
                joint_lines
                    .entry(unescape(n).into_owned())
                    .or_insert(lines.of(at));
            }
        }
        let mut link_lines = HashMap::new();
        let mut with_inertial = HashSet::new();
        for (at, tag) in start_tags(text, "link") {
            let Some(n) = attribute(tag, "name") else {
                continue;
            };
            let n = unescape(n);
            link_lines.entry(n.to_string()).or_insert(lines.of(at));
            if tag.ends_with("/>") {
                continue;
            }
            let body_start = at + tag.len();
            let body_end = text[body_start..]
                .find("</link")
                .map_or(text.len(), |e| body_start + e);
            if text[body_start..body_end].contains("<inertial") {
                with_inertial.insert(n.to_string());
            }
        }
        TextIndex {
            joint_lines,
            link_lines,
            with_inertial,
        }
    }

    fn joint_err(&self, joint: &str, what: &str, reason: impl Into<String>) -> Error {
        Error::Urdf {
            element: format!("joint \"{joint}\"{what}"),
            line: self.joint_lines.get(joint).copied(),
            reason: reason.into(),
        }
    }

    fn link_err(&self, link: &str, what: &str, reason: impl Into<String>) -> Error {
        Error::Urdf {
            element: format!("link \"{link}\"{what}"),
            line: self.link_lines.get(link).copied(),
            reason: reason.into(),
        }
    }
}

fn document_err(line: Option<usize>, reason: impl Into<String>) -> Error {
    Error::Urdf {
        element: "document".into(),
        line,
        reason: reason.into(),
    }
}

/// The line an XML parser message names (`... Line: 8, Column: 27 ...`), if it names one.
fn parser_line(msg: &str) -> Option<usize> {
    let at = msg.find("Line: ")? + "Line: ".len();
    let digits = msg[at..].split(|c: char| !c.is_ascii_digit()).next()?;
    digits.parse().ok()
}

/// The byte offset of the first xacro markup, if any.
fn xacro_at(text: &str) -> Option<usize> {
    ["<xacro:", "xmlns:xacro", "${", "$("]
        .iter()
        .filter_map(|m| text.find(m))
        .min()
}

/// Deepest element nesting a URDF may have. URDFs are flat (`robot > link > visual > geometry >
/// mesh` is five levels; vendor extensions add a few); the parser recurses once per level, so a
/// hostile file nested tens of thousands deep would overflow the stack instead of failing cleanly.
pub const MAX_URDF_DEPTH: usize = 100;

/// A structural fault the parser does not report cleanly, found by a scan of the tags alone of
/// `text` with its comments and CDATA blanked ([`without_comments`]; processing instructions,
/// declarations and quoted attribute values are skipped; a malformed rest is left to the parser): the
/// byte offset and what is wrong. An element that opens
/// deeper than [`MAX_URDF_DEPTH`] would overflow the parser's stack; an element or text after the
/// root element closes is silently dropped by it.
fn structure_fault(text: &str) -> Option<(usize, String)> {
    let after_root = |from: usize, to: usize| {
        text[from..to]
            .bytes()
            .position(|b| !b.is_ascii_whitespace())
            .map(|k| {
                (
                    from + k,
                    "text after the root element (it ends the document)".to_string(),
                )
            })
    };
    let mut depth = 0usize;
    let mut root_closed = false;
    // The end of the previous tag.
    let mut from = 0;
    for tag in urdf_schema::tags(text) {
        if root_closed && let Some(fault) = after_root(from, tag.at) {
            return Some(fault);
        }
        from = tag.end;
        match tag.kind {
            // A malformed rest is the parser's to report.
            Kind::Other | Kind::Unended => {}
            Kind::Close => {
                depth = depth.saturating_sub(1);
                root_closed |= depth == 0;
            }
            Kind::Open | Kind::Empty if root_closed => {
                return Some((
                    tag.at,
                    "a second top-level element after the root element (one <robot> per file)"
                        .into(),
                ));
            }
            Kind::Open => {
                depth += 1;
                if depth > MAX_URDF_DEPTH {
                    return Some((
                        tag.at,
                        format!(
                            "elements are nested more than {MAX_URDF_DEPTH} levels deep (a URDF \
                             needs a few)"
                        ),
                    ));
                }
            }
            // A self-closed root (`<robot/>`).
            Kind::Empty => root_closed |= depth == 0,
        }
    }
    if root_closed {
        return after_root(from, text.len());
    }
    None
}

/// A pose from URDF `xyz` and `rpy` (fixed-axis roll, pitch, yaw: `Rz(y) Ry(p) Rx(r)`).
fn urdf_pose(p: &urdf_rs::Pose) -> Pose {
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    Pose::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, pi, ya),
    )
}

fn check_finite3(v: &[Real; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// A joint's `<origin>` must be finite: the error names the joint and its line.
fn check_origin(index: &TextIndex, j: &urdf_rs::Joint) -> Result<()> {
    if check_finite3(&j.origin.xyz.0) && check_finite3(&j.origin.rpy.0) {
        Ok(())
    } else {
        Err(index.joint_err(
            &j.name,
            " <origin>",
            format!(
                "must be finite, got xyz {:?} rpy {:?}",
                j.origin.xyz.0, j.origin.rpy.0
            ),
        ))
    }
}

/// The inertial body of a link in its own frame, when the link has one.
fn link_body(index: &TextIndex, link: &urdf_rs::Link) -> Result<Option<RigidBody>> {
    if !index.with_inertial.contains(&link.name) {
        return Ok(None);
    }
    let i = &link.inertial;
    let err = |what: &str, reason: String| index.link_err(&link.name, what, reason);
    if !(check_finite3(&i.origin.xyz.0) && check_finite3(&i.origin.rpy.0)) {
        return Err(err(
            " <inertial><origin>",
            format!(
                "must be finite, got xyz {:?} rpy {:?}",
                i.origin.xyz.0, i.origin.rpy.0
            ),
        ));
    }
    let t = &i.inertia;
    let entries = [t.ixx, t.iyy, t.izz, t.ixy, t.ixz, t.iyz];
    if !entries.iter().all(|x| x.is_finite()) || !i.mass.value.is_finite() {
        return Err(err(
            " <inertial>",
            format!(
                "must be finite, got mass {} and inertia [ixx, iyy, izz, ixy, ixz, iyz] = {entries:?}",
                i.mass.value
            ),
        ));
    }
    let frame = urdf_pose(&i.origin);
    let at_com = RigidBody::from_entries(i.mass.value, [0.0; 3], entries);
    // Checked as written, at the centre of mass in the <inertial> frame: the message then shows the
    // file's numbers, and the checks (mass >= 0, a positive semi-definite tensor that meets the
    // triangle inequality) do not change with the frame. The key the check names is a robot-file
    // key (`mass_kg`); here the element is named instead.
    if let Err(e) = at_com.validate("inertial") {
        let (element, reason) = match e {
            Error::Config { key, reason } => {
                let element = match key.rsplit('.').next() {
                    Some("mass_kg") => " <inertial> <mass>",
                    Some("inertia_kg_m2") => " <inertial> <inertia>",
                    _ => " <inertial>",
                };
                (element, reason)
            }
            other => (" <inertial>", other.to_string()),
        };
        return Err(err(element, reason));
    }
    let body = at_com.transformed(
        frame.rotation.to_rotation_matrix().matrix(),
        &frame.translation.vector,
    );
    Ok(Some(body))
}

/// Merges bodies given in one frame (masses add, moments about the origin add).
fn merge(a: &RigidBody, b: &RigidBody) -> RigidBody {
    let m = a.mass + b.mass;
    if m <= 0.0 {
        return RigidBody::zero();
    }
    let (oa, ob) = (a.about_origin(), b.about_origin());
    let h = oa.first_moment + ob.first_moment;
    let c = h / m;
    let i_origin = oa.inertia + ob.inertia;
    RigidBody {
        mass: m,
        com: c,
        inertia: i_origin - (Mat3::identity() * c.dot(&c) - c * c.transpose()) * m,
    }
}

/// A chain read from a URDF, with what the document says about its limits and inertia.
#[derive(Debug, Clone)]
pub struct UrdfChain {
    /// The `<robot name>`.
    pub name: String,
    /// The base link chosen.
    pub base_link: String,
    /// The tip link chosen.
    pub tip_link: String,
    /// The chain from the base link to the tip link.
    pub chain: SerialChain,
    /// Range, speed and effort limits per joint.
    pub limits: [JointLimit; DOF],
    /// Inertial data per moving link (with every link that hangs on it off the chain: fixed, or
    /// beyond a moving joint held at zero), in the frame of that link; `None` for a link without
    /// `<inertial>` on it or on any of those.
    pub bodies: [Option<RigidBody>; DOF],
}

/// Reads the chain from `base_link` (default: the root link) to `tip_link` (default: the single leaf
/// six moving joints below the base) of a URDF document.
///
/// # Errors
/// [`Error::Urdf`] naming the element (and its line where it can be found) for xacro markup,
/// malformed XML, unknown or repeated links, a link with two parents, a tip not below the base, a
/// prismatic, floating, planar, spherical or mimic joint in the chain, a chain without exactly six
/// moving joints, an ambiguous default (listing the candidates), non-finite numbers, a zero axis, or
/// missing or non-positive speed limits.
pub fn read_chain(
    text: &str,
    base_link: Option<&str>,
    tip_link: Option<&str>,
) -> Result<UrdfChain> {
    if text.len() > MAX_URDF_BYTES {
        return Err(document_err(
            None,
            format!(
                "{} bytes exceeds the limit of {MAX_URDF_BYTES} bytes",
                text.len()
            ),
        ));
    }
    let masked = without_comments(text);
    let lines = Lines::new(&masked);
    if let Some(at) = xacro_at(&masked) {
        return Err(document_err(
            Some(lines.of(at)),
            "contains xacro markup; run xacro first (`xacro robot.urdf.xacro > robot.urdf`) and \
             load its output",
        ));
    }
    if let Some((at, reason)) = structure_fault(&masked) {
        return Err(document_err(Some(lines.of(at)), reason));
    }
    let schema_err = |f: urdf_schema::Fault| Error::Urdf {
        element: f.element,
        line: Some(lines.of(f.at)),
        reason: f.reason,
    };
    if let Some(f) = urdf_schema::vector_fault(&masked) {
        return Err(schema_err(f));
    }
    let index = TextIndex::new(&masked, &lines);
    let doc = urdf_rs::read_from_string(text).map_err(|e| {
        let msg = e.to_string().replace('\n', " ");
        // An XML syntax error carries its line ("Parse error; Line: 8, Column: 27, Reason: ..."),
        // and the text is then no tree to check; a schema error names no place, so the schema
        // check finds the element; else the parser's words are passed on.
        if let Some(line) = parser_line(&msg) {
            return document_err(Some(line), format!("malformed XML: {msg}"));
        }
        match urdf_schema::schema_fault(&masked) {
            Some(f) => schema_err(f),
            None => document_err(None, format!("malformed URDF: {msg}")),
        }
    })?;

    let mut links: HashMap<&str, &urdf_rs::Link> = HashMap::new();
    for l in &doc.links {
        if links.insert(l.name.as_str(), l).is_some() {
            return Err(index.link_err(&l.name, "", "is defined twice"));
        }
    }
    let mut parent_joint: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
    let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
    let mut joint_names = HashSet::new();
    for j in &doc.joints {
        if !joint_names.insert(j.name.as_str()) {
            return Err(index.joint_err(&j.name, "", "is defined twice"));
        }
        for (role, l) in [("parent", &j.parent.link), ("child", &j.child.link)] {
            if !links.contains_key(l.as_str()) {
                return Err(index.joint_err(
                    &j.name,
                    &format!(" <{role}>"),
                    format!("names link \"{l}\", which the document does not define"),
                ));
            }
        }
        if let Some(other) = parent_joint.insert(j.child.link.as_str(), j) {
            return Err(index.joint_err(
                &j.name,
                "",
                format!(
                    "makes link \"{}\" the child of a second joint (\"{}\" too): a loop, not a tree",
                    j.child.link, other.name
                ),
            ));
        }
        children.entry(j.parent.link.as_str()).or_default().push(j);
    }
    if doc.links.is_empty() {
        return Err(document_err(None, "defines no <link> elements"));
    }
    // A ring of joints gives each of its links one parent, which the check above lets through: walk
    // up from every link and look for a link met twice on the same walk.
    let mut done: HashSet<&str> = HashSet::new();
    for l in &doc.links {
        let mut walk: HashSet<&str> = HashSet::new();
        let mut at = l.name.as_str();
        while !done.contains(at) {
            if !walk.insert(at) {
                return Err(index.link_err(
                    at,
                    "",
                    "is its own ancestor: the joints form a loop, not a tree",
                ));
            }
            match parent_joint.get(at) {
                Some(j) => at = j.parent.link.as_str(),
                None => break,
            }
        }
        done.extend(walk);
    }

    // The base link.
    let base = match base_link {
        Some(b) => {
            if !links.contains_key(b) {
                return Err(document_err(
                    None,
                    format!("base link \"{b}\" is not a link of the document"),
                ));
            }
            b
        }
        None => {
            let mut roots: Vec<&str> = doc
                .links
                .iter()
                .map(|l| l.name.as_str())
                .filter(|l| !parent_joint.contains_key(l))
                .collect();
            roots.sort_unstable();
            match roots.as_slice() {
                [one] => *one,
                [] => {
                    return Err(document_err(
                        None,
                        "has no root link (every link has a parent)",
                    ));
                }
                many => {
                    return Err(document_err(
                        None,
                        format!(
                            "has several root links ({}); choose the base link ({BASE_LINK_KEYS})",
                            many.join(", ")
                        ),
                    ));
                }
            }
        }
    };

    // The path from a link up to the base (joints, tip first); `None` when the base is not above it.
    let path_to_base = |tip: &str| -> Option<Vec<&urdf_rs::Joint>> {
        let mut path = Vec::new();
        let mut at = tip;
        while at != base {
            let j = parent_joint.get(at)?;
            path.push(*j);
            at = j.parent.link.as_str();
            if path.len() > doc.joints.len() {
                return None;
            }
        }
        Some(path)
    };
    let moving = |j: &urdf_rs::Joint| j.joint_type != urdf_rs::JointType::Fixed;

    let tip = match tip_link {
        Some(t) => {
            if !links.contains_key(t) {
                return Err(document_err(
                    None,
                    format!("tip link \"{t}\" is not a link of the document"),
                ));
            }
            t
        }
        None => {
            // Leaves below the base, with their numbers of moving joints.
            let mut leaves: Vec<(&str, usize)> = Vec::new();
            let mut stack = vec![base];
            let mut seen = HashSet::new();
            while let Some(l) = stack.pop() {
                if !seen.insert(l) {
                    continue;
                }
                match children.get(l) {
                    Some(js) if !js.is_empty() => {
                        stack.extend(js.iter().map(|j| j.child.link.as_str()));
                    }
                    _ => {
                        let n =
                            path_to_base(l).map_or(0, |p| p.iter().filter(|j| moving(j)).count());
                        leaves.push((l, n));
                    }
                }
            }
            leaves.sort_unstable();
            let six: Vec<&str> = leaves
                .iter()
                .filter(|(_, n)| *n == DOF)
                .map(|(l, _)| *l)
                .collect();
            match six.as_slice() {
                [one] => *one,
                [] => {
                    let list: Vec<String> = leaves
                        .iter()
                        .map(|(l, n)| {
                            format!("{l} ({n} moving joint{})", if *n == 1 { "" } else { "s" })
                        })
                        .collect();
                    return Err(document_err(
                        None,
                        format!(
                            "no leaf link below \"{base}\" is six moving joints away (leaves: {}); \
                             choose the tip link ({TIP_LINK_KEYS})",
                            list.join(", ")
                        ),
                    ));
                }
                many => {
                    return Err(document_err(
                        None,
                        format!(
                            "several leaf links below \"{base}\" end a six-joint chain ({}); choose \
                             the tip link ({TIP_LINK_KEYS})",
                            many.join(", ")
                        ),
                    ));
                }
            }
        }
    };
    let mut path = path_to_base(tip).ok_or_else(|| {
        document_err(
            None,
            format!("tip link \"{tip}\" is not below base link \"{base}\""),
        )
    })?;
    path.reverse();

    // Checks per joint of the path.
    for j in &path {
        use urdf_rs::JointType as T;
        let kind = match j.joint_type {
            T::Revolute | T::Continuous | T::Fixed => None,
            T::Prismatic => Some("prismatic"),
            T::Floating => Some("floating"),
            T::Planar => Some("planar"),
            T::Spherical => Some("spherical"),
        };
        if let Some(kind) = kind {
            return Err(index.joint_err(
                &j.name,
                "",
                format!(
                    "is {kind}; between \"{base}\" and \"{tip}\" only revolute, continuous and fixed \
                     joints can be"
                ),
            ));
        }
        if moving(j) && j.mimic.is_some() {
            return Err(index.joint_err(
                &j.name,
                " <mimic>",
                "mimics another joint; Burnish needs six independent joints in the chain",
            ));
        }
        check_origin(&index, j)?;
    }
    let moving_joints: Vec<&&urdf_rs::Joint> = path.iter().filter(|j| moving(j)).collect();
    if moving_joints.len() != DOF {
        let names: Vec<&str> = moving_joints.iter().map(|j| j.name.as_str()).collect();
        return Err(document_err(
            None,
            format!(
                "the chain from \"{base}\" to \"{tip}\" has {} moving joints ({}); Burnish needs \
                 exactly six",
                names.len(),
                if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                }
            ),
        ));
    }

    // Fold fixed joints; collect limits.
    let mut acc = Pose::identity();
    let mut chain_base = Pose::identity();
    let mut joints: Vec<ChainJoint> = Vec::with_capacity(DOF);
    let mut limits = [JointLimit {
        min: 0.0,
        max: 0.0,
        max_speed: 1.0,
        max_accel: None,
        max_jerk: None,
        max_effort: None,
    }; DOF];
    for j in &path {
        let origin = urdf_pose(&j.origin);
        if !moving(j) {
            acc *= origin;
            continue;
        }
        let k = joints.len();
        let axis = Vec3::from(j.axis.xyz.0);
        let n = axis.norm();
        if !(n.is_finite() && n > 1e-12) {
            return Err(index.joint_err(
                &j.name,
                " <axis>",
                format!("must be a finite non-zero vector, got {:?}", j.axis.xyz.0),
            ));
        }
        if k == 0 {
            chain_base = acc;
            acc = Pose::identity();
        }
        joints.push(ChainJoint {
            name: j.name.clone(),
            link: j.child.link.clone(),
            origin: acc * origin,
            axis: axis / n,
        });
        acc = Pose::identity();
        let l = &j.limit;
        let lim_err = |attr: &str, reason: String| {
            index.joint_err(&j.name, &format!(" <limit {attr}>"), reason)
        };
        let (min, max) = if j.joint_type == urdf_rs::JointType::Continuous
            || (l.lower == Real::NEG_INFINITY && l.upper == Real::INFINITY)
        {
            (-CONTINUOUS_RANGE_RAD, CONTINUOUS_RANGE_RAD)
        } else {
            for (attr, v) in [("lower", l.lower), ("upper", l.upper)] {
                if !v.is_finite() {
                    return Err(lim_err(attr, format!("must be finite, got {v}")));
                }
                if v.abs() > super::MAX_RANGE_RAD {
                    return Err(lim_err(
                        attr,
                        format!(
                            "{v:e} rad is beyond +-{:.1} rad, the widest range a joint may have",
                            super::MAX_RANGE_RAD
                        ),
                    ));
                }
            }
            if l.lower > l.upper {
                return Err(lim_err(
                    "lower",
                    format!("{} is greater than upper {}", l.lower, l.upper),
                ));
            }
            (l.lower, l.upper)
        };
        if !(l.velocity.is_finite() && l.velocity > 0.0) {
            return Err(lim_err(
                "velocity",
                format!(
                    "must be finite and positive [rad/s], got {} (a missing <limit> reads as 0)",
                    l.velocity
                ),
            ));
        }
        let positive = |attr: &str, v: Real| -> Result<Option<Real>> {
            if v.is_nan() || v < 0.0 {
                Err(lim_err(attr, format!("must be >= 0 or absent, got {v}")))
            } else if v > 0.0 && v.is_finite() {
                Ok(Some(v))
            } else {
                Ok(None)
            }
        };
        limits[k] = JointLimit {
            min,
            max,
            max_speed: l.velocity,
            // ROS-Industrial writes effort="0" for "not given".
            max_effort: positive("effort", l.effort)?,
            max_accel: positive("acceleration", l.acceleration)?,
            max_jerk: positive("jerk", l.jerk)?,
        };
    }
    let flange = acc;
    let joints: [ChainJoint; DOF] = joints
        .try_into()
        .map_err(|_| document_err(None, "internal: joint count"))?;

    // Inertia: each moving link with every link fixed to it (off the chain too), in its frame. A
    // moving joint off the chain (a gripper's finger, a spindle) is held at its zero position, as
    // Pinocchio's reduced model locks it at the neutral configuration: the links beyond it are
    // counted too, unless it mimics a joint of the chain (then they move with the arm in a way a
    // six-joint model cannot carry, and are left out).
    // (The fixed joints of the path are followed: they fold into the link before them.)
    let on_chain: HashSet<&str> = moving_joints.iter().map(|j| j.name.as_str()).collect();
    let by_name: HashMap<&str, &urdf_rs::Joint> =
        doc.joints.iter().map(|j| (j.name.as_str(), j)).collect();
    // A moving joint that mimics a chain joint, directly or through other mimic joints (a `<mimic>`
    // on a fixed joint means nothing; a cycle of mimics, or an unknown leader, follows no chain joint).
    let follows_chain = |j: &urdf_rs::Joint| {
        let mut at = j;
        for _ in 0..doc.joints.len() {
            let Some(m) = at.mimic.as_ref().filter(|_| moving(at)) else {
                return false;
            };
            if on_chain.contains(m.joint.as_str()) {
                return true;
            }
            match by_name.get(m.joint.as_str()) {
                Some(leader) => at = leader,
                None => return false,
            }
        }
        false
    };
    let mut bodies: [Option<RigidBody>; DOF] = [None; DOF];
    for (k, cj) in joints.iter().enumerate() {
        let Some(own) = links.get(cj.link.as_str()) else {
            continue;
        };
        // The link's own inertia, if it has one: a link without `<inertial>` whose mass sits in a
        // link fixed to it (a flange or a tool mount carrying the inertia) still has that mass.
        let mut body = link_body(&index, own)?;
        // Links hanging on this one off the chain (through fixed joints, or moving ones held at
        // zero), with their poses in this link's frame.
        let mut stack: Vec<(&str, Pose)> = vec![(cj.link.as_str(), Pose::identity())];
        let mut seen = HashSet::new();
        while let Some((l, pose)) = stack.pop() {
            if !seen.insert(l) {
                continue;
            }
            for j in children.get(l).map_or(&[][..], |v| v.as_slice()) {
                if on_chain.contains(j.name.as_str()) || follows_chain(j) {
                    continue;
                }
                check_origin(&index, j)?;
                let child = j.child.link.as_str();
                let p = pose * urdf_pose(&j.origin);
                if let Some(link) = links.get(child)
                    && let Some(b) = link_body(&index, link)?
                {
                    let moved = b.transformed(
                        p.rotation.to_rotation_matrix().matrix(),
                        &p.translation.vector,
                    );
                    body = Some(match body {
                        Some(b) => merge(&b, &moved),
                        None => moved,
                    });
                }
                stack.push((child, p));
            }
        }
        bodies[k] = body;
    }

    Ok(UrdfChain {
        name: if doc.name.is_empty() {
            "URDF robot".to_string()
        } else {
            doc.name.clone()
        },
        base_link: base.to_string(),
        tip_link: tip.to_string(),
        chain: SerialChain {
            base: chain_base,
            joints,
            flange,
        },
        limits,
        bodies,
    })
}

impl Robot {
    /// A robot from the text of a URDF document, between `base_link` (default: the root link) and
    /// `tip_link` (default: the single leaf six moving joints below it); TCP at the tip link. See
    /// [`crate::robot::urdf`] for the rules.
    ///
    /// # Errors
    /// [`Error::Urdf`] as [`read_chain`]; the errors of [`Robot::from_chain`] and
    /// [`Robot::with_dynamics`].
    pub fn from_urdf_str(
        text: &str,
        base_link: Option<&str>,
        tip_link: Option<&str>,
    ) -> Result<Robot> {
        let u = read_chain(text, base_link, tip_link)?;
        let mut robot = Robot::from_chain(u.name, u.chain, u.limits, Pose::identity())?;
        robot.urdf = true;
        let dynamics = DynamicParams {
            links: u.bodies,
            ..DynamicParams::default()
        };
        robot.with_dynamics(dynamics)
    }

    /// [`Robot::from_urdf_str`] on a file.
    ///
    /// # Errors
    /// [`Error::Config`] naming the path when it cannot be read; as [`Robot::from_urdf_str`].
    pub fn from_urdf_file(
        path: &std::path::Path,
        base_link: Option<&str>,
        tip_link: Option<&str>,
    ) -> Result<Robot> {
        let text = read_text(path)?;
        // The file's name goes with every message about its content ("URDF arm.urdf joint ...").
        Robot::from_urdf_str(&text, base_link, tip_link).map_err(|e| match e {
            Error::Urdf {
                element,
                line,
                reason,
            } => Error::Urdf {
                element: format!("{} {element}", path.display()),
                line,
                reason,
            },
            other => other,
        })
    }
}

/// Reads a text file of at most [`MAX_URDF_BYTES`].
pub(crate) fn read_text(path: &std::path::Path) -> Result<String> {
    let shown = path.display().to_string();
    let meta = std::fs::metadata(path)
        .map_err(|e| Error::config(shown.clone(), format!("cannot read: {e}")))?;
    if meta.len() > MAX_URDF_BYTES as u64 {
        return Err(Error::config(
            shown,
            format!(
                "{} bytes exceeds the limit of {MAX_URDF_BYTES} bytes",
                meta.len()
            ),
        ));
    }
    // Bounded read as well: a device or a pipe reports no length (a symlink to /dev/zero).
    use std::io::Read;
    let mut text = String::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_URDF_BYTES as u64 + 1).read_to_string(&mut text))
        .map_err(|e| Error::config(shown.clone(), format!("cannot read: {e}")))?;
    if text.len() > MAX_URDF_BYTES {
        return Err(Error::config(
            shown,
            format!("longer than the limit of {MAX_URDF_BYTES} bytes"),
        ));
    }
    Ok(text)
}
