//! `--set path.to.field=value`: generic overrides of any serde value (the case struct).
//!
//! # How it works
//! The value is serialized into a small tree (`Node`) that keeps what `ron::Value` loses:
//! struct field names, enum variant names and whether a leaf was a string or an `Option`.
//! The path is walked through the tree, the target is replaced by the override's text
//! verbatim, the tree is printed as RON text and parsed back into `T` with `ron::from_str`,
//! so the override value is RON (`1e3`, `"text"`, `Some(3)`, `(a: 1)`, `Ergun(k: 2)`) and
//! `T`'s own `Deserialize` (with `deny_unknown_fields`, ranges of integers, enum variants)
//! checks it. Overrides are applied one after another, each to the result of the previous.
//!
//! # Path syntax
//! `step(.step)*`, a step being a field name (of a struct, of a struct-like enum variant, or a
//! string key of a map) optionally followed by `[index]`s, or a bare index (`points.0`).
//! - A name step applied to a **sequence steps into every element**: `hot_spots.temperature`
//!   sets the temperature of every hot spot; `hot_spots[0].temperature` only the first.
//! - `Some(..)`, newtype structs and newtype enum variants are stepped through transparently.
//! - Setting an `Option` field to a value that is not `None`/`Some(..)` wraps it in `Some`.
//! - Setting a string field to text that is not a RON string literal takes the text as the
//!   string (so the shell's quote removal does not matter: `--set title=run1`); where the
//!   tree cannot tell that the target is a string (an `Option<String>` that is `None`), text
//!   that does not fit as RON is retried as a string literal.
//!
//! Limits: fields skipped by `skip_serializing_if` when absent are not reachable (set their
//! parent instead); a path cannot step into a `None`.

use std::fmt::{self, Write as _};
use std::str::FromStr;

use serde::de::DeserializeOwned;
use serde::ser::{self, Serialize};

/// One step of an override path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PathStep {
    /// A struct field, variant field or map key.
    Field(String),
    /// An element of a sequence or tuple.
    Index(usize),
}

/// A parsed `path=value` override.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Override {
    /// The path as written.
    pub path_text: String,
    /// The parsed path.
    pub path: Vec<PathStep>,
    /// The value as written (RON text).
    pub value: String,
}

/// Why an override could not be applied.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum OverrideError {
    /// The override text is not `path=value` with a well-formed path.
    #[error("--set `{text}`: {reason}")]
    Syntax {
        /// The whole override text.
        text: String,
        /// What is wrong.
        reason: String,
    },
    /// A path step names nothing at that level.
    #[error("--set {path}: no `{step}` at `{at}`; valid keys there: {}", if valid.is_empty() { "(none)".to_owned() } else { valid.join(", ") })]
    UnknownPath {
        /// The full path as written.
        path: String,
        /// The step that failed.
        step: String,
        /// The part of the path that was walked (`<root>` at the top).
        at: String,
        /// The keys that exist there.
        valid: Vec<String>,
    },
    /// The path cannot be walked further (index out of range, stepping into `None`, an empty
    /// list, or a leaf value).
    #[error("--set {path}: {reason}")]
    Unreachable {
        /// The full path as written.
        path: String,
        /// What is wrong.
        reason: String,
    },
    /// The new value does not fit the field (wrong type, invalid RON, unknown variant...).
    #[error("--set {path}={value}: invalid value: {message}")]
    InvalidValue {
        /// The full path as written.
        path: String,
        /// The value as written.
        value: String,
        /// The parser's message.
        message: String,
    },
    /// The value to override could not be serialized (a defect of its type).
    #[error("cannot serialize the value to override: {0}")]
    Serialize(String),
}

impl FromStr for Override {
    type Err = OverrideError;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let syntax = |reason: &str| OverrideError::Syntax {
            text: text.to_owned(),
            reason: reason.to_owned(),
        };
        let (path_text, value) = text
            .split_once('=')
            .ok_or_else(|| syntax("expected `path.to.field=value`"))?;
        let path_text = path_text.trim();
        if value.trim().is_empty() {
            return Err(syntax("empty value"));
        }
        let path = parse_path(path_text).map_err(|r| syntax(&r))?;
        Ok(Self {
            path_text: path_text.to_owned(),
            path,
            value: value.trim().to_owned(),
        })
    }
}

fn parse_path(text: &str) -> Result<Vec<PathStep>, String> {
    if text.is_empty() {
        return Err("empty path".to_owned());
    }
    let mut steps = Vec::new();
    for part in text.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(k) => (&part[..k], &part[k..]),
            None => (part, ""),
        };
        if name.is_empty() && rest.is_empty() {
            return Err("empty step in path (two dots, or a leading/trailing dot)".to_owned());
        }
        if !name.is_empty() {
            if let Ok(i) = name.parse::<usize>() {
                steps.push(PathStep::Index(i));
            } else if name
                .chars()
                .all(|c| c.is_alphanumeric() || c == '_' || c == '-')
            {
                steps.push(PathStep::Field(name.to_owned()));
            } else {
                return Err(format!("`{name}` is not a field name"));
            }
        } else if steps.is_empty() {
            return Err("a path cannot start with an index".to_owned());
        }
        while !rest.is_empty() {
            let close = rest
                .find(']')
                .ok_or_else(|| format!("unclosed `[` in `{part}`"))?;
            let idx = rest[1..close]
                .trim()
                .parse::<usize>()
                .map_err(|_| format!("`{}` is not an index", &rest[1..close]))?;
            steps.push(PathStep::Index(idx));
            rest = &rest[close + 1..];
            if !rest.is_empty() && !rest.starts_with('[') {
                return Err(format!("unexpected `{rest}` after `]`"));
            }
        }
    }
    Ok(steps)
}

/// Parses and applies `--set` texts in order (see the module documentation).
pub fn apply_set_args<T, S>(value: &T, sets: &[S]) -> Result<T, OverrideError>
where
    T: Serialize + DeserializeOwned,
    S: AsRef<str>,
{
    let parsed = sets
        .iter()
        .map(|s| s.as_ref().parse::<Override>())
        .collect::<Result<Vec<_>, _>>()?;
    apply_overrides(value, &parsed)
}

/// Applies parsed overrides in order and returns the new value.
pub fn apply_overrides<T>(value: &T, overrides: &[Override]) -> Result<T, OverrideError>
where
    T: Serialize + DeserializeOwned,
{
    let mut text = to_node(value)?.to_ron();
    for o in overrides {
        let current: T = ron::from_str(&text).map_err(|e| {
            OverrideError::Serialize(format!("value does not read back from RON: {e}"))
        })?;
        let tree = to_node(&current)?;
        text = match apply_one::<T>(&tree, o, &o.value) {
            Ok(t) => t,
            // The target may be a string the tree cannot show as one (e.g. an `Option<String>`
            // that is `None`): retry with the text as a string literal before giving up.
            Err(e @ OverrideError::InvalidValue { .. }) if !is_ron_string_literal(&o.value) => {
                let quoted = ron::to_string(&o.value).map_err(|_| e.clone())?;
                apply_one::<T>(&tree, o, &quoted).map_err(|_| e)?
            }
            Err(e) => return Err(e),
        };
    }
    ron::from_str(&text).map_err(|e| OverrideError::Serialize(e.to_string()))
}

/// Applies one override to a copy of `tree` with `value` as the new text; returns the RON
/// text of the result once it deserializes as `T`.
fn apply_one<T: DeserializeOwned>(
    tree: &Node,
    o: &Override,
    value: &str,
) -> Result<String, OverrideError> {
    let mut tree = tree.clone();
    set_path(
        &mut tree,
        &o.path,
        0,
        &o.path_text,
        &mut String::new(),
        &mut |n| n.replace_with(value),
    )?;
    let text = tree.to_ron();
    ron::from_str::<T>(&text).map_err(|e| OverrideError::InvalidValue {
        path: o.path_text.clone(),
        value: o.value.clone(),
        message: e.code.to_string(),
    })?;
    Ok(text)
}

/// Every valid override path of `value` (leaves and inner nodes), with sequences shown once
/// as `name[*]`; useful for error messages and documentation.
pub fn list_paths<T: Serialize>(value: &T) -> Result<Vec<String>, OverrideError> {
    let tree = to_node(value)?;
    let mut out = Vec::new();
    tree.collect_paths(String::new(), &mut out);
    Ok(out)
}

// ---------------------------------------------------------------------------------------------
// The tree
// ---------------------------------------------------------------------------------------------

/// Kind of a leaf, for the convenience rules of string targets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum LeafKind {
    Str,
    Other,
}

/// A serialized value that keeps names (the RON data model, printable as RON).
#[derive(Clone, Debug, PartialEq)]
enum Node {
    /// A primitive, already as RON text.
    Leaf(LeafKind, String),
    /// Replacement text given by the user (RON).
    Raw(String),
    None,
    Some(Box<Node>),
    Unit,
    UnitVariant(String),
    Newtype(Box<Node>),
    NewtypeVariant(String, Box<Node>),
    Seq(Vec<Node>),
    Tuple(Vec<Node>),
    TupleVariant(String, Vec<Node>),
    Map(Vec<(Node, Node)>),
    Struct(Vec<(String, Node)>),
    StructVariant(String, Vec<(String, Node)>),
}

fn to_node<T: Serialize + ?Sized>(value: &T) -> Result<Node, OverrideError> {
    value
        .serialize(TreeSerializer)
        .map_err(|e| OverrideError::Serialize(e.0))
}

impl Node {
    fn replace_with(&mut self, text: &str) {
        let t = text.trim();
        *self = match self {
            Node::None | Node::Some(_) if t != "None" && !t.starts_with("Some") => {
                Node::Raw(format!("Some({t})"))
            }
            Node::Leaf(LeafKind::Str, _) if !is_ron_string_literal(t) => {
                Node::Raw(ron::to_string(&text).unwrap_or_else(|_| format!("{text:?}")))
            }
            _ => Node::Raw(t.to_owned()),
        };
    }

    fn kind(&self) -> &'static str {
        match self {
            Node::Leaf(LeafKind::Str, _) => "a string",
            Node::Leaf(..) | Node::Raw(_) => "a plain value",
            Node::None => "None",
            Node::Some(_) => "an option",
            Node::Unit => "a unit value",
            Node::UnitVariant(_) => "an enum variant without fields",
            Node::Newtype(_) | Node::NewtypeVariant(..) => "a wrapper",
            Node::Seq(_) => "a list",
            Node::Tuple(_) | Node::TupleVariant(..) => "a tuple",
            Node::Map(_) => "a map",
            Node::Struct(_) | Node::StructVariant(..) => "a struct",
        }
    }

    fn to_ron(&self) -> String {
        let mut s = String::new();
        self.write_ron(&mut s);
        s
    }

    fn write_ron(&self, out: &mut String) {
        fn list(out: &mut String, open: char, close: char, items: &[Node]) {
            out.push(open);
            for (k, n) in items.iter().enumerate() {
                if k > 0 {
                    out.push(',');
                }
                n.write_ron(out);
            }
            out.push(close);
        }
        fn fields(out: &mut String, items: &[(String, Node)]) {
            out.push('(');
            for (k, (name, n)) in items.iter().enumerate() {
                if k > 0 {
                    out.push(',');
                }
                if is_ident(name) {
                    out.push_str(name);
                } else {
                    let _ = write!(out, "r#{name}");
                }
                out.push(':');
                n.write_ron(out);
            }
            out.push(')');
        }
        match self {
            Node::Leaf(_, t) | Node::Raw(t) => out.push_str(t),
            Node::None => out.push_str("None"),
            Node::Some(n) => {
                out.push_str("Some(");
                n.write_ron(out);
                out.push(')');
            }
            Node::Unit => out.push_str("()"),
            Node::UnitVariant(v) => out.push_str(v),
            Node::Newtype(n) => {
                out.push('(');
                n.write_ron(out);
                out.push(')');
            }
            Node::NewtypeVariant(v, n) => {
                out.push_str(v);
                out.push('(');
                n.write_ron(out);
                out.push(')');
            }
            Node::Seq(items) => list(out, '[', ']', items),
            Node::Tuple(items) => list(out, '(', ')', items),
            Node::TupleVariant(v, items) => {
                out.push_str(v);
                list(out, '(', ')', items);
            }
            Node::Map(entries) => {
                out.push('{');
                for (k, (key, val)) in entries.iter().enumerate() {
                    if k > 0 {
                        out.push(',');
                    }
                    key.write_ron(out);
                    out.push(':');
                    val.write_ron(out);
                }
                out.push('}');
            }
            Node::Struct(items) => fields(out, items),
            Node::StructVariant(v, items) => {
                out.push_str(v);
                fields(out, items);
            }
        }
    }

    /// Names reachable by a field step at this node (looking through wrappers).
    fn keys(&self) -> Vec<String> {
        match self {
            Node::Struct(f) | Node::StructVariant(_, f) => {
                f.iter().map(|(k, _)| k.clone()).collect()
            }
            Node::Map(e) => e.iter().filter_map(|(k, _)| map_key_name(k)).collect(),
            Node::Some(n) | Node::Newtype(n) | Node::NewtypeVariant(_, n) => n.keys(),
            Node::Seq(items) => items.first().map(Node::keys).unwrap_or_default(),
            _ => Vec::new(),
        }
    }

    fn collect_paths(&self, prefix: String, out: &mut Vec<String>) {
        let join = |k: &str| {
            if prefix.is_empty() {
                k.to_owned()
            } else {
                format!("{prefix}.{k}")
            }
        };
        match self {
            Node::Struct(f) | Node::StructVariant(_, f) => {
                for (k, n) in f {
                    let p = join(k);
                    out.push(p.clone());
                    n.collect_paths(p, out);
                }
            }
            Node::Map(e) => {
                for (k, n) in e {
                    if let Some(name) = map_key_name(k) {
                        let p = join(&name);
                        out.push(p.clone());
                        n.collect_paths(p, out);
                    }
                }
            }
            Node::Some(n) | Node::Newtype(n) | Node::NewtypeVariant(_, n) => {
                n.collect_paths(prefix, out)
            }
            Node::Seq(items) => {
                if let Some(first) = items.first() {
                    first.collect_paths(format!("{prefix}[*]"), out);
                }
            }
            _ => {}
        }
    }
}

fn map_key_name(key: &Node) -> Option<String> {
    match key {
        Node::Leaf(LeafKind::Str, t) => ron::from_str::<String>(t).ok(),
        Node::Leaf(LeafKind::Other, t) => Some(t.clone()),
        _ => None,
    }
}

fn is_ident(s: &str) -> bool {
    let mut c = s.chars();
    matches!(c.next(), Some(f) if f.is_alphabetic() || f == '_')
        && c.all(|ch| ch.is_alphanumeric() || ch == '_')
}

fn is_ron_string_literal(t: &str) -> bool {
    (t.starts_with('"') || t.starts_with("r\"") || t.starts_with("r#"))
        && ron::from_str::<String>(t).is_ok()
}

fn display_path(walked: &str) -> String {
    if walked.is_empty() {
        "<root>".to_owned()
    } else {
        walked.to_owned()
    }
}

/// Walks `steps[k..]` from `node` and calls `f` on every target.
fn set_path(
    node: &mut Node,
    steps: &[PathStep],
    k: usize,
    path: &str,
    walked: &mut String,
    f: &mut dyn FnMut(&mut Node),
) -> Result<(), OverrideError> {
    let Some(step) = steps.get(k) else {
        f(node);
        return Ok(());
    };
    let unreachable = |reason: String| OverrideError::Unreachable {
        path: path.to_owned(),
        reason,
    };
    let here = display_path(walked);
    match (step, node) {
        // Transparent wrappers.
        (_, Node::Some(inner) | Node::Newtype(inner) | Node::NewtypeVariant(_, inner)) => {
            set_path(inner, steps, k, path, walked, f)
        }
        (_, Node::None) => Err(unreachable(format!(
            "`{here}` is None; set it as a whole, e.g. --set {here}=Some(...)"
        ))),
        (PathStep::Field(name), Node::Struct(fields) | Node::StructVariant(_, fields)) => {
            let valid: Vec<String> = fields.iter().map(|(k, _)| k.clone()).collect();
            match fields.iter_mut().find(|(k, _)| k == name) {
                Some((_, child)) => {
                    let len = walked.len();
                    push_field(walked, name);
                    let r = set_path(child, steps, k + 1, path, walked, f);
                    walked.truncate(len);
                    r
                }
                None => Err(OverrideError::UnknownPath {
                    path: path.to_owned(),
                    step: name.clone(),
                    at: here,
                    valid,
                }),
            }
        }
        (PathStep::Field(name), Node::Map(entries)) => {
            let valid: Vec<String> = entries
                .iter()
                .filter_map(|(k, _)| map_key_name(k))
                .collect();
            match entries
                .iter_mut()
                .find(|(key, _)| map_key_name(key).as_deref() == Some(name.as_str()))
            {
                Some((_, child)) => {
                    let len = walked.len();
                    push_field(walked, name);
                    let r = set_path(child, steps, k + 1, path, walked, f);
                    walked.truncate(len);
                    r
                }
                None => Err(OverrideError::UnknownPath {
                    path: path.to_owned(),
                    step: name.clone(),
                    at: here,
                    valid,
                }),
            }
        }
        // A name step into a list applies to every element.
        (PathStep::Field(_), Node::Seq(items)) => {
            if items.is_empty() {
                return Err(unreachable(format!(
                    "`{here}` is an empty list: there is nothing to set"
                )));
            }
            let len = walked.len();
            walked.push_str("[*]");
            let mut result = Ok(());
            for item in items.iter_mut() {
                result = set_path(item, steps, k, path, walked, f);
                if result.is_err() {
                    break;
                }
            }
            walked.truncate(len);
            result
        }
        (
            PathStep::Index(i),
            Node::Seq(items) | Node::Tuple(items) | Node::TupleVariant(_, items),
        ) => {
            let n = items.len();
            match items.get_mut(*i) {
                Some(child) => {
                    let len = walked.len();
                    let _ = write!(walked, "[{i}]");
                    let r = set_path(child, steps, k + 1, path, walked, f);
                    walked.truncate(len);
                    r
                }
                None => Err(unreachable(format!(
                    "index {i} is out of range: `{here}` has {n} element(s)"
                ))),
            }
        }
        (PathStep::Index(i), other) => Err(unreachable(format!(
            "`{here}` is {}, it has no element [{i}]",
            other.kind()
        ))),
        (PathStep::Field(name), other) => Err(OverrideError::UnknownPath {
            path: path.to_owned(),
            step: name.clone(),
            at: format!("{here} ({})", other.kind()),
            valid: other.keys(),
        }),
    }
}

fn push_field(walked: &mut String, name: &str) {
    if !walked.is_empty() {
        walked.push('.');
    }
    walked.push_str(name);
}

// ---------------------------------------------------------------------------------------------
// serde::Serializer producing a Node
// ---------------------------------------------------------------------------------------------

#[derive(Debug)]
struct TreeError(String);

impl fmt::Display for TreeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for TreeError {}

impl ser::Error for TreeError {
    fn custom<M: fmt::Display>(msg: M) -> Self {
        TreeError(msg.to_string())
    }
}

struct TreeSerializer;

fn leaf<T: Serialize + ?Sized>(kind: LeafKind, v: &T) -> Result<Node, TreeError> {
    ron::to_string(v)
        .map(|t| Node::Leaf(kind, t))
        .map_err(|e| TreeError(e.to_string()))
}

struct SeqBuilder {
    items: Vec<Node>,
    variant: Option<&'static str>,
    tuple: bool,
}

struct MapBuilder {
    entries: Vec<(Node, Node)>,
    pending_key: Option<Node>,
}

struct StructBuilder {
    fields: Vec<(String, Node)>,
    variant: Option<&'static str>,
}

impl ser::Serializer for TreeSerializer {
    type Ok = Node;
    type Error = TreeError;
    type SerializeSeq = SeqBuilder;
    type SerializeTuple = SeqBuilder;
    type SerializeTupleStruct = SeqBuilder;
    type SerializeTupleVariant = SeqBuilder;
    type SerializeMap = MapBuilder;
    type SerializeStruct = StructBuilder;
    type SerializeStructVariant = StructBuilder;

    fn serialize_bool(self, v: bool) -> Result<Node, TreeError> {
        leaf(LeafKind::Other, &v)
    }
    fn serialize_i8(self, v: i8) -> Result<Node, TreeError> {
        leaf(LeafKind::Other, &v)
    }
    fn serialize_i16(self, v: i16) -> Result<Node, TreeError> {
        leaf(LeafKind::Other, &v)
    }
    fn serialize_i32(self, v: i32) -> Result<Node, TreeError> {
        leaf(LeafKind::Other, &v)
    }
    fn serialize_i64(self, v: i64) -> Result<Node, TreeError> {
        leaf(LeafKind::Other, &v)
    }
    fn serialize_i128(self, v: i128) -> Result<Node, TreeError> {
        leaf(LeafKind::Other, &v)
    }
    fn serialize_u8(self, v: u8) -> Result<Node, TreeError> {
        leaf(LeafKind::Other, &v)
    }
    fn serialize_u16(self, v: u16) -> Result<Node, TreeError> {
        leaf(LeafKind::Other, &v)
    }
    fn serialize_u32(self, v: u32) -> Result<Node, TreeError> {
        leaf(LeafKind::Other, &v)
    }
    fn serialize_u64(self, v: u64) -> Result<Node, TreeError> {
        leaf(LeafKind::Other, &v)
    }
    fn serialize_u128(self, v: u128) -> Result<Node, TreeError> {
        leaf(LeafKind::Other, &v)
    }
    fn serialize_f32(self, v: f32) -> Result<Node, TreeError> {
        leaf(LeafKind::Other, &v)
    }
    fn serialize_f64(self, v: f64) -> Result<Node, TreeError> {
        leaf(LeafKind::Other, &v)
    }
    fn serialize_char(self, v: char) -> Result<Node, TreeError> {
        leaf(LeafKind::Other, &v)
    }
    fn serialize_str(self, v: &str) -> Result<Node, TreeError> {
        leaf(LeafKind::Str, v)
    }
    fn serialize_bytes(self, v: &[u8]) -> Result<Node, TreeError> {
        leaf(LeafKind::Other, &serde_bytes_ref(v))
    }
    fn serialize_none(self) -> Result<Node, TreeError> {
        Ok(Node::None)
    }
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Result<Node, TreeError> {
        Ok(Node::Some(Box::new(v.serialize(TreeSerializer)?)))
    }
    fn serialize_unit(self) -> Result<Node, TreeError> {
        Ok(Node::Unit)
    }
    fn serialize_unit_struct(self, _name: &'static str) -> Result<Node, TreeError> {
        Ok(Node::Unit)
    }
    fn serialize_unit_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
    ) -> Result<Node, TreeError> {
        Ok(Node::UnitVariant(variant.to_owned()))
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _name: &'static str,
        v: &T,
    ) -> Result<Node, TreeError> {
        Ok(Node::Newtype(Box::new(v.serialize(TreeSerializer)?)))
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        v: &T,
    ) -> Result<Node, TreeError> {
        Ok(Node::NewtypeVariant(
            variant.to_owned(),
            Box::new(v.serialize(TreeSerializer)?),
        ))
    }
    fn serialize_seq(self, len: Option<usize>) -> Result<SeqBuilder, TreeError> {
        Ok(SeqBuilder {
            items: Vec::with_capacity(len.unwrap_or(0)),
            variant: None,
            tuple: false,
        })
    }
    fn serialize_tuple(self, len: usize) -> Result<SeqBuilder, TreeError> {
        Ok(SeqBuilder {
            items: Vec::with_capacity(len),
            variant: None,
            tuple: true,
        })
    }
    fn serialize_tuple_struct(
        self,
        _name: &'static str,
        len: usize,
    ) -> Result<SeqBuilder, TreeError> {
        self.serialize_tuple(len)
    }
    fn serialize_tuple_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        len: usize,
    ) -> Result<SeqBuilder, TreeError> {
        Ok(SeqBuilder {
            items: Vec::with_capacity(len),
            variant: Some(variant),
            tuple: true,
        })
    }
    fn serialize_map(self, _len: Option<usize>) -> Result<MapBuilder, TreeError> {
        Ok(MapBuilder {
            entries: Vec::new(),
            pending_key: None,
        })
    }
    fn serialize_struct(self, _name: &'static str, len: usize) -> Result<StructBuilder, TreeError> {
        Ok(StructBuilder {
            fields: Vec::with_capacity(len),
            variant: None,
        })
    }
    fn serialize_struct_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        len: usize,
    ) -> Result<StructBuilder, TreeError> {
        Ok(StructBuilder {
            fields: Vec::with_capacity(len),
            variant: Some(variant),
        })
    }
}

/// `serialize_bytes` through ron: wrap in a type whose `Serialize` calls `serialize_bytes`.
fn serde_bytes_ref(v: &[u8]) -> impl Serialize + '_ {
    struct B<'a>(&'a [u8]);
    impl Serialize for B<'_> {
        fn serialize<S: ser::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            s.serialize_bytes(self.0)
        }
    }
    B(v)
}

impl SeqBuilder {
    fn push<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), TreeError> {
        self.items.push(v.serialize(TreeSerializer)?);
        Ok(())
    }
    fn finish(self) -> Node {
        match (self.variant, self.tuple) {
            (Some(v), _) => Node::TupleVariant(v.to_owned(), self.items),
            (None, true) => Node::Tuple(self.items),
            (None, false) => Node::Seq(self.items),
        }
    }
}

impl ser::SerializeSeq for SeqBuilder {
    type Ok = Node;
    type Error = TreeError;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), TreeError> {
        self.push(v)
    }
    fn end(self) -> Result<Node, TreeError> {
        Ok(self.finish())
    }
}

impl ser::SerializeTuple for SeqBuilder {
    type Ok = Node;
    type Error = TreeError;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), TreeError> {
        self.push(v)
    }
    fn end(self) -> Result<Node, TreeError> {
        Ok(self.finish())
    }
}

impl ser::SerializeTupleStruct for SeqBuilder {
    type Ok = Node;
    type Error = TreeError;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), TreeError> {
        self.push(v)
    }
    fn end(self) -> Result<Node, TreeError> {
        Ok(self.finish())
    }
}

impl ser::SerializeTupleVariant for SeqBuilder {
    type Ok = Node;
    type Error = TreeError;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), TreeError> {
        self.push(v)
    }
    fn end(self) -> Result<Node, TreeError> {
        Ok(self.finish())
    }
}

impl ser::SerializeMap for MapBuilder {
    type Ok = Node;
    type Error = TreeError;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), TreeError> {
        self.pending_key = Some(key.serialize(TreeSerializer)?);
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), TreeError> {
        let key = self
            .pending_key
            .take()
            .ok_or_else(|| TreeError("map value without key".to_owned()))?;
        self.entries.push((key, v.serialize(TreeSerializer)?));
        Ok(())
    }
    fn end(self) -> Result<Node, TreeError> {
        Ok(Node::Map(self.entries))
    }
}

impl ser::SerializeStruct for StructBuilder {
    type Ok = Node;
    type Error = TreeError;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        v: &T,
    ) -> Result<(), TreeError> {
        self.fields
            .push((key.to_owned(), v.serialize(TreeSerializer)?));
        Ok(())
    }
    fn end(self) -> Result<Node, TreeError> {
        Ok(match self.variant {
            Some(v) => Node::StructVariant(v.to_owned(), self.fields),
            None => Node::Struct(self.fields),
        })
    }
}

impl ser::SerializeStructVariant for StructBuilder {
    type Ok = Node;
    type Error = TreeError;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        v: &T,
    ) -> Result<(), TreeError> {
        ser::SerializeStruct::serialize_field(self, key, v)
    }
    fn end(self) -> Result<Node, TreeError> {
        ser::SerializeStruct::end(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn path_parsing() {
        let o: Override = "hot_spots[0].temperature = 650".parse().unwrap();
        assert_eq!(
            o.path,
            [
                PathStep::Field("hot_spots".into()),
                PathStep::Index(0),
                PathStep::Field("temperature".into())
            ]
        );
        assert_eq!(o.value, "650");
        let o: Override = "points.1.x=2".parse().unwrap();
        assert_eq!(o.path[1], PathStep::Index(1));
        for bad in [
            "novalue", "=3", "a..b=1", "a.=1", "a[=1", "a[x]=1", "a b=1", "a=", "[0]=1",
        ] {
            assert!(bad.parse::<Override>().is_err(), "{bad}");
        }
    }

    #[test]
    fn value_with_equals_sign_keeps_it() {
        let o: Override = "title=\"a=b\"".parse().unwrap();
        assert_eq!(o.value, "\"a=b\"");
    }
}
