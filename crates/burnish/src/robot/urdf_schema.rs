//! A check of a URDF's elements against the part of the URDF schema that `urdf-rs` reads, so that a
//! bad value or a missing attribute is reported with its element and line.
//!
//! `urdf-rs` (through serde) reports such faults without a place ("missing field `name`", "invalid
//! float literal"), and it reads a vector attribute by dropping the words that are not numbers, so
//! `xyz="0 abc 0 0.3"` loads as `0 0 0.3`. [`vector_fault`] catches the latter on every document;
//! [`schema_fault`] runs when the parser has failed, to say where.
//!
//! Only elements in the schema's places are checked (`robot > joint > origin`, not a `<joint>` inside
//! a `<transmission>`, nor anything inside `<gazebo>`), as the parser ignores the rest.

use super::urdf::unescape;

/// One tag of the text: its byte offsets, element name, attribute text and kind.
pub(super) struct Tag<'a> {
    /// Where the tag starts (its `<`) and ends (after its `>`).
    pub at: usize,
    pub end: usize,
    pub name: &'a str,
    pub attrs: &'a str,
    pub kind: Kind,
}

#[derive(Clone, Copy, PartialEq)]
pub(super) enum Kind {
    /// A processing instruction `<? ... ?>` or a declaration `<! ... >`.
    Other,
    /// A tag that does not end before the end of the text (the last tag read).
    Unended,
    /// `<a ...>`
    Open,
    /// `<a .../>`
    Empty,
    /// `</a>`
    Close,
}

/// The tags of `text` (comments and CDATA already blanked); a `>` inside a quoted attribute value
/// does not end a tag. A tag that does not end is the last one read ([`Kind::Unended`]).
pub(super) fn tags(text: &str) -> impl Iterator<Item = Tag<'_>> + '_ {
    let b = text.as_bytes();
    let mut i = 0;
    std::iter::from_fn(move || {
        let start = i + text.get(i..)?.find('<')?;
        let rest = &b[start..];
        if rest.starts_with(b"<?") || rest.starts_with(b"<!") {
            let close = if rest.starts_with(b"<?") { "?>" } else { ">" };
            let (end, kind) = text[start..]
                .find(close)
                .map_or((b.len(), Kind::Unended), |k| {
                    (start + k + close.len(), Kind::Other)
                });
            i = end;
            return Some(Tag {
                at: start,
                end,
                name: "",
                attrs: "",
                kind,
            });
        }
        let mut quote = None;
        let mut j = start + 1;
        while j < b.len() {
            match (quote, b[j]) {
                (None, b'"' | b'\'') => quote = Some(b[j]),
                (Some(q), c) if c == q => quote = None,
                (None, b'>') => break,
                _ => {}
            }
            j += 1;
        }
        if j >= b.len() {
            i = b.len();
            return Some(Tag {
                at: start,
                end: b.len(),
                name: "",
                attrs: "",
                kind: Kind::Unended,
            });
        }
        i = j + 1;
        let inner = &text[start + 1..j];
        let (kind, inner) = if let Some(s) = inner.strip_prefix('/') {
            (Kind::Close, s)
        } else if let Some(s) = inner.strip_suffix('/') {
            (Kind::Empty, s)
        } else {
            (Kind::Open, inner)
        };
        let end = inner
            .find(|c: char| c.is_whitespace())
            .unwrap_or(inner.len());
        Some(Tag {
            at: start,
            end: i,
            name: &inner[..end],
            attrs: &inner[end..],
            kind,
        })
    })
}

/// The `name="value"` pairs of a tag's attribute text (values as written, entities not decoded); stops
/// at text that is not an attribute (the parser reports it).
fn attributes(mut s: &str) -> Vec<(&str, &str)> {
    let mut out = Vec::new();
    loop {
        s = s.trim_start();
        let Some(eq) = s.find('=') else { break };
        let name = s[..eq].trim();
        let after = s[eq + 1..].trim_start();
        let Some(q) = after.chars().next().filter(|&c| c == '"' || c == '\'') else {
            break;
        };
        let Some(e) = after[1..].find(q) else { break };
        out.push((name, &after[1..1 + e]));
        s = &after[e + 2..];
    }
    out
}

/// What the schema asks of one element.
struct Spec {
    /// The element and the parents it may appear under.
    name: &'static str,
    parents: &'static [&'static str],
    /// Attributes the parser requires.
    required: &'static [&'static str],
    /// Attributes that hold one number.
    scalars: &'static [&'static str],
    /// Attributes that hold a vector, with its length.
    vectors: &'static [(&'static str, usize)],
    /// Children the parser requires.
    children: &'static [&'static str],
    /// Children that may appear at most once.
    single: &'static [&'static str],
}

const NONE: &[&str] = &[];

const fn spec(name: &'static str, parents: &'static [&'static str]) -> Spec {
    Spec {
        name,
        parents,
        required: NONE,
        scalars: NONE,
        vectors: &[],
        children: NONE,
        single: NONE,
    }
}

/// The joint types `urdf-rs` knows.
const JOINT_TYPES: [&str; 7] = [
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "spherical",
];

/// The geometry shapes, of which a `<geometry>` holds exactly one.
const SHAPES: [&str; 5] = ["box", "cylinder", "capsule", "sphere", "mesh"];

/// The elements `urdf-rs` reads (its `deserialize.rs`), with their places.
const SCHEMA: &[Spec] = &[
    Spec {
        required: &["name"],
        single: &["inertial"],
        ..spec("link", &["robot"])
    },
    Spec {
        children: &["mass", "inertia"],
        single: &["origin", "mass", "inertia"],
        ..spec("inertial", &["link"])
    },
    Spec {
        vectors: &[("xyz", 3), ("rpy", 3)],
        ..spec("origin", &["joint", "inertial", "visual", "collision"])
    },
    Spec {
        required: &["value"],
        scalars: &["value"],
        ..spec("mass", &["inertial"])
    },
    Spec {
        required: &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"],
        scalars: &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"],
        ..spec("inertia", &["inertial"])
    },
    Spec {
        children: &["geometry"],
        single: &["origin", "geometry", "material"],
        ..spec("visual", &["link"])
    },
    Spec {
        children: &["geometry"],
        single: &["origin", "geometry"],
        ..spec("collision", &["link"])
    },
    spec("geometry", &["visual", "collision"]),
    Spec {
        required: &["size"],
        vectors: &[("size", 3)],
        ..spec("box", &["geometry"])
    },
    Spec {
        required: &["radius", "length"],
        scalars: &["radius", "length"],
        ..spec("cylinder", &["geometry"])
    },
    Spec {
        required: &["radius", "length"],
        scalars: &["radius", "length"],
        ..spec("capsule", &["geometry"])
    },
    Spec {
        required: &["radius"],
        scalars: &["radius"],
        ..spec("sphere", &["geometry"])
    },
    Spec {
        required: &["filename"],
        vectors: &[("scale", 3)],
        ..spec("mesh", &["geometry"])
    },
    Spec {
        required: &["name"],
        single: &["color", "texture"],
        ..spec("material", &["robot", "visual"])
    },
    Spec {
        required: &["rgba"],
        vectors: &[("rgba", 4)],
        ..spec("color", &["material"])
    },
    Spec {
        required: &["filename"],
        ..spec("texture", &["material"])
    },
    Spec {
        required: &["name", "type"],
        children: &["parent", "child"],
        single: &[
            "origin",
            "parent",
            "child",
            "axis",
            "limit",
            "calibration",
            "dynamics",
            "mimic",
            "safety_controller",
        ],
        ..spec("joint", &["robot"])
    },
    Spec {
        required: &["link"],
        ..spec("parent", &["joint"])
    },
    Spec {
        required: &["link"],
        ..spec("child", &["joint"])
    },
    Spec {
        required: &["xyz"],
        vectors: &[("xyz", 3)],
        ..spec("axis", &["joint"])
    },
    Spec {
        required: &["velocity"],
        scalars: &[
            "lower",
            "upper",
            "effort",
            "velocity",
            "acceleration",
            "deceleration",
            "jerk",
        ],
        ..spec("limit", &["joint"])
    },
    Spec {
        scalars: &["rising", "falling"],
        ..spec("calibration", &["joint"])
    },
    Spec {
        scalars: &["damping", "friction"],
        ..spec("dynamics", &["joint"])
    },
    Spec {
        required: &["joint"],
        scalars: &["multiplier", "offset"],
        ..spec("mimic", &["joint"])
    },
    Spec {
        required: &["k_velocity"],
        scalars: &[
            "soft_lower_limit",
            "soft_upper_limit",
            "k_position",
            "k_velocity",
        ],
        ..spec("safety_controller", &["joint"])
    },
];

fn spec_of(name: &str, parent: &str) -> Option<&'static Spec> {
    SCHEMA
        .iter()
        .find(|s| s.name == name && s.parents.contains(&parent))
}

/// A fault found: the byte offset of the element's tag, the element as messages name it (`joint
/// "j2" <origin>`), and what is wrong.
pub(super) struct Fault {
    pub at: usize,
    pub element: String,
    pub reason: String,
}

/// An open element on the walk: its name, whether it is in the schema's places, the name of the
/// link or joint it belongs to (for messages), and the children seen so far.
struct Open<'a> {
    name: &'a str,
    spec: Option<&'static Spec>,
    at: usize,
    owner: String,
    children: Vec<&'a str>,
}

/// How a fault in a vector attribute reads, if `value` is not `n` numbers.
fn vector_reason(attr: &str, value: &str, n: usize) -> Option<String> {
    // An entity (`&#48;`, or one a DOCTYPE defines) is the parser's to expand or refuse.
    if value.contains('&') {
        return None;
    }
    let words: Vec<&str> = value.split_whitespace().collect();
    if let Some(bad) = words.iter().find(|w| w.parse::<f64>().is_err()) {
        return Some(format!("{attr}=\"{value}\": \"{bad}\" is not a number"));
    }
    (words.len() != n).then(|| {
        format!(
            "{attr}=\"{value}\" has {} numbers; it needs {n}",
            words.len()
        )
    })
}

/// Walks the elements of `text` (comments blanked) that are in the schema's places and returns the
/// first fault: with `strict` false, only vector attributes that are not all numbers or have the
/// wrong count (which the parser reads wrongly or reports without a place); with `strict` true also
/// missing required attributes and children, attributes that are not one number, repeated single
/// children, unknown joint types and geometries without exactly one shape.
fn walk(text: &str, strict: bool) -> Option<Fault> {
    let mut stack: Vec<Open> = Vec::new();
    for tag in tags(text) {
        match tag.kind {
            Kind::Other => {}
            Kind::Unended if strict => {
                let shown: String = text[tag.at..].chars().take(40).collect();
                return Some(Fault {
                    at: tag.at,
                    element: "document".into(),
                    reason: format!(
                        "malformed XML: the tag {:?} does not end (no closing >)",
                        shown.trim_end()
                    ),
                });
            }
            Kind::Unended => {}
            Kind::Close => {
                let open = stack.pop()?;
                if strict && open.name != tag.name {
                    return Some(unclosed(&open, &format!("before </{}>", tag.name)));
                }
                if strict && let Some(f) = close_fault(&open) {
                    return Some(f);
                }
            }
            Kind::Open | Kind::Empty => {
                let depth = stack.len();
                let (spec, owner) = match stack.last_mut() {
                    None => (None, String::new()),
                    Some(parent) => {
                        let in_schema =
                            parent.spec.is_some() || (depth == 1 && parent.name == "robot");
                        let spec = in_schema.then(|| spec_of(tag.name, parent.name)).flatten();
                        if spec.is_some() {
                            parent.children.push(tag.name);
                        }
                        (spec, parent.owner.clone())
                    }
                };
                let root = stack.is_empty() && tag.name == "robot";
                let attrs = attributes(tag.attrs);
                let get = |k: &str| attrs.iter().find(|(n, _)| *n == k).map(|&(_, v)| v);
                let owner = match (tag.name, spec) {
                    ("link" | "joint", Some(_)) => match get("name") {
                        Some(n) => format!("{} \"{}\"", tag.name, unescape(n)),
                        None => format!("<{}>", tag.name),
                    },
                    (_, Some(_)) if owner.is_empty() => format!("<{}>", tag.name),
                    (_, Some(_)) => format!("{owner} <{}>", tag.name),
                    _ => owner,
                };
                let open = Open {
                    name: tag.name,
                    spec: if root { None } else { spec },
                    at: tag.at,
                    owner,
                    children: Vec::new(),
                };
                if let Some(s) = open.spec
                    && let Some(reason) = attribute_fault(s, &attrs, strict)
                {
                    return Some(Fault {
                        at: tag.at,
                        element: open.owner,
                        reason,
                    });
                }
                if tag.kind == Kind::Open {
                    stack.push(open);
                } else if strict && let Some(f) = close_fault(&open) {
                    return Some(f);
                }
            }
        }
    }
    match stack.last() {
        Some(open) if strict => Some(unclosed(open, "before the end of the document")),
        _ => None,
    }
}

/// An element whose end tag is missing.
fn unclosed(open: &Open, before: &str) -> Fault {
    Fault {
        at: open.at,
        element: if open.spec.is_some() {
            open.owner.clone()
        } else {
            format!("<{}>", open.name)
        },
        reason: format!("is not closed {before}"),
    }
}

/// A fault in the attributes of an element of spec `s`.
fn attribute_fault(s: &Spec, attrs: &[(&str, &str)], strict: bool) -> Option<String> {
    let get = |k: &str| attrs.iter().find(|(n, _)| *n == k).map(|&(_, v)| v);
    for &(a, n) in s.vectors {
        if let Some(v) = get(a)
            && let Some(r) = vector_reason(a, v, n)
        {
            return Some(r);
        }
    }
    if !strict {
        return None;
    }
    if let Some(a) = s.required.iter().find(|a| get(a).is_none()) {
        return Some(format!(
            "lacks the attribute {a}, which the parser requires"
        ));
    }
    for &a in s.scalars {
        if let Some(v) = get(a)
            && !v.contains('&')
            && v.trim().parse::<f64>().is_err()
        {
            return Some(format!("{a}=\"{v}\" is not a number"));
        }
    }
    if s.name == "joint"
        && let Some(t) = get("type")
        && !JOINT_TYPES.contains(&t)
    {
        return Some(format!(
            "type=\"{t}\" is not a joint type (one of {})",
            JOINT_TYPES.join(", ")
        ));
    }
    None
}

/// A fault in the children of a closed element.
fn close_fault(open: &Open) -> Option<Fault> {
    let s = open.spec?;
    let fault = |reason: String| Fault {
        at: open.at,
        element: open.owner.clone(),
        reason,
    };
    if let Some(c) = s.children.iter().find(|c| !open.children.contains(c)) {
        return Some(fault(format!(
            "lacks the element <{c}>, which the parser requires"
        )));
    }
    if let Some(c) = s
        .single
        .iter()
        .find(|c| open.children.iter().filter(|x| x == c).count() > 1)
    {
        return Some(fault(format!("has more than one <{c}>")));
    }
    if s.name == "geometry" {
        let shapes = open.children.iter().filter(|c| SHAPES.contains(c)).count();
        if shapes != 1 {
            return Some(fault(format!(
                "holds {shapes} shapes; it needs exactly one of <{}>",
                SHAPES.join(">, <")
            )));
        }
    }
    None
}

/// A vector attribute in `text` (comments blanked) that is not all numbers, or has the wrong count:
/// the parser drops words that are not numbers, so this runs on every document.
pub(super) fn vector_fault(text: &str) -> Option<Fault> {
    walk(text, false)
}

/// The first schema fault of `text` (comments blanked): run when the parser has failed, to name the
/// element and line it did not.
pub(super) fn schema_fault(text: &str) -> Option<Fault> {
    walk(text, true)
}
