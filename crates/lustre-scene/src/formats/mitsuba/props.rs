//! Mitsuba 3 XML values: the property elements (`float`, `integer`, `boolean`, `string`,
//! `rgb`, `spectrum`, `point`, `vector`, `transform`), `$name` substitution from `default`
//! parameters, and transforms composed as Mitsuba composes them (each operation applied
//! after the ones above it).

use crate::limits::echo;
use glam::{DMat4, DVec3};
use roxmltree::Node;
use std::cell::RefCell;
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

/// One XML file being read: its name and text, for `file:line:column` messages.
#[derive(Clone, Copy)]
pub struct Src<'a> {
    pub name: &'a str,
    pub doc: &'a roxmltree::Document<'a>,
}

impl Src<'_> {
    /// `file:line:column` of an element.
    pub fn at(&self, node: Node) -> String {
        let p = self.doc.text_pos_at(node.range().start);
        format!("{}:{}:{}", self.name, p.row, p.col)
    }

    pub fn err(&self, node: Node, message: impl AsRef<str>) -> String {
        format!(
            "{}: <{}>: {}",
            self.at(node),
            node.tag_name().name(),
            message.as_ref()
        )
    }

    /// The canonical path of a file that `node` names, or the error naming the node when
    /// the file cannot be read.
    pub fn readable(&self, node: Node, path: &Path) -> Result<PathBuf, String> {
        std::fs::canonicalize(path).map_err(|e| {
            self.err(
                node,
                format!(
                    "cannot read '{}': {}",
                    path.display(),
                    lustre_core::io::os_reason(&e)
                ),
            )
        })
    }
}

/// An attribute with every `$name` replaced by its `default` value.
pub fn attr(
    src: Src,
    node: Node,
    key: &str,
    defaults: &HashMap<String, String>,
) -> Result<Option<String>, String> {
    let Some(raw) = node.attribute(key) else {
        return Ok(None);
    };
    if !raw.contains('$') {
        return Ok(Some(raw.to_string()));
    }
    let mut out = String::new();
    let mut rest = raw;
    while let Some(i) = rest.find('$') {
        out.push_str(&rest[..i]);
        let after = &rest[i + 1..];
        let len = after
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .unwrap_or(after.len());
        let key_name = &after[..len];
        match defaults.get(key_name) {
            Some(v) => out.push_str(v),
            None => {
                return Err(src.err(
                    node,
                    format!(
                        "attribute \"{key}\": ${} has no <default name=\"{}\" .../>",
                        echo(key_name),
                        echo(key_name)
                    ),
                ))
            }
        }
        rest = &after[len..];
    }
    out.push_str(rest);
    Ok(Some(out))
}

/// A property value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Float(f64),
    Integer(i64),
    Boolean(bool),
    Text(String),
    Rgb([f64; 3]),
    Vector([f64; 3]),
    Transform(DMat4),
    /// A `<texture>` element, read where a parameter takes one (texture.rs).
    Texture,
    /// `<ref id="..." name="...">`: a texture defined at the top level.
    TextureRef(String),
    /// A spectrum given by wavelengths: named, not read.
    Unread(String),
}

/// The named properties of one plugin element, with the place of each and a record of
/// which were read, so that the rest can be named in a warning.
pub struct Props<'a, 'input> {
    pub values: Vec<(String, Value, Node<'a, 'input>)>,
    used: RefCell<HashSet<String>>,
}

/// Numbers separated by commas and/or spaces.
pub fn numbers(src: Src, node: Node, text: &str) -> Result<Vec<f64>, String> {
    text.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|w| !w.is_empty())
        .map(|w| {
            w.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| src.err(node, format!("\"{}\" is not a finite number", echo(w))))
        })
        .collect()
}

impl<'a, 'input> Props<'a, 'input> {
    pub fn read(
        src: Src<'a>,
        parent: Node<'a, 'input>,
        defaults: &HashMap<String, String>,
    ) -> Result<Self, String> {
        let mut values = Vec::new();
        for n in parent.children().filter(Node::is_element) {
            let tag = n.tag_name().name();
            let value = match tag {
                "float" | "integer" | "boolean" | "string" | "rgb" | "spectrum" | "point"
                | "vector" | "transform" => property(src, n, defaults)?,
                "texture" => Value::Texture,
                "ref" if n.attribute("name").is_some() => Value::TextureRef(
                    attr(src, n, "id", defaults)?
                        .ok_or_else(|| src.err(n, "a <ref> needs an \"id\""))?,
                ),
                _ => continue,
            };
            let name = attr(src, n, "name", defaults)?
                .ok_or_else(|| src.err(n, "a property needs a \"name\""))?;
            values.push((name, value, n));
        }
        Ok(Props {
            values,
            used: RefCell::new(HashSet::new()),
        })
    }

    pub fn get(&self, name: &str) -> Option<&(String, Value, Node<'a, 'input>)> {
        self.used.borrow_mut().insert(name.to_string());
        self.values.iter().find(|(n, _, _)| n == name)
    }

    pub fn float(&self, src: Src, name: &str, default: f64) -> Result<f64, String> {
        match self.get(name) {
            None => Ok(default),
            Some((_, Value::Float(x), _)) => Ok(*x),
            Some((_, Value::Integer(x), _)) => Ok(*x as f64),
            Some((_, _, n)) => Err(src.err(*n, format!("property \"{name}\" must be a number"))),
        }
    }

    pub fn integer(&self, src: Src, name: &str, default: i64) -> Result<i64, String> {
        match self.get(name) {
            None => Ok(default),
            Some((_, Value::Integer(x), _)) => Ok(*x),
            Some((_, _, n)) => {
                Err(src.err(*n, format!("property \"{name}\" must be an <integer>")))
            }
        }
    }

    pub fn text(&self, src: Src, name: &str) -> Result<Option<String>, String> {
        match self.get(name) {
            None => Ok(None),
            Some((_, Value::Text(x), _)) => Ok(Some(x.clone())),
            Some((_, _, n)) => Err(src.err(*n, format!("property \"{name}\" must be a <string>"))),
        }
    }

    /// A colour: `rgb`, a uniform `spectrum`, or a number.
    pub fn color(
        &self,
        src: Src,
        name: &str,
        default: [f64; 3],
        warnings: &mut Vec<String>,
    ) -> Result<[f64; 3], String> {
        match self.get(name) {
            None => Ok(default),
            Some((_, Value::Rgb(c), _)) => Ok(*c),
            Some((_, Value::Float(x), _)) => Ok([*x; 3]),
            Some((_, Value::Unread(what), n)) => {
                warnings.push(format!(
                    "{}: property \"{name}\": a {what} is not read; the default {default:?} is used",
                    src.at(*n)
                ));
                Ok(default)
            }
            Some((_, Value::Texture | Value::TextureRef(_), n)) => {
                warnings.push(format!(
                    "{}: property \"{name}\": a texture is not applied to this parameter; the default {default:?} is used",
                    src.at(*n)
                ));
                Ok(default)
            }
            Some((_, _, n)) => Err(src.err(
                *n,
                format!("property \"{name}\" must be a colour (<rgb> or <spectrum>)"),
            )),
        }
    }

    pub fn vector(&self, src: Src, name: &str) -> Result<Option<DVec3>, String> {
        match self.get(name) {
            None => Ok(None),
            Some((_, Value::Vector(v), _)) => Ok(Some(DVec3::from_array(*v))),
            Some((_, _, n)) => Err(src.err(
                *n,
                format!("property \"{name}\" must be a <point> or <vector>"),
            )),
        }
    }

    pub fn transform(&self, src: Src, name: &str) -> Result<Option<DMat4>, String> {
        match self.get(name) {
            None => Ok(None),
            Some((_, Value::Transform(m), _)) => Ok(Some(*m)),
            Some((_, _, n)) => {
                Err(src.err(*n, format!("property \"{name}\" must be a <transform>")))
            }
        }
    }

    /// The properties given but never read, by name and place.
    pub fn unread(&self, src: Src) -> Vec<String> {
        let used = self.used.borrow();
        self.values
            .iter()
            .filter(|(n, _, _)| !used.contains(n))
            .map(|(n, _, node)| format!("\"{}\" ({})", echo(n), src.at(*node)))
            .collect()
    }
}

fn property(src: Src, n: Node, defaults: &HashMap<String, String>) -> Result<Value, String> {
    let tag = n.tag_name().name();
    let value = |key: &str| -> Result<String, String> {
        attr(src, n, key, defaults)?
            .ok_or_else(|| src.err(n, format!("needs a \"{key}\" attribute")))
    };
    Ok(match tag {
        "float" => {
            let v = numbers(src, n, &value("value")?)?;
            match v.as_slice() {
                [x] => Value::Float(*x),
                _ => return Err(src.err(n, "\"value\" must be one number")),
            }
        }
        "integer" => Value::Integer(
            value("value")?
                .trim()
                .parse()
                .map_err(|_| src.err(n, "\"value\" must be a whole number"))?,
        ),
        "boolean" => Value::Boolean(match value("value")?.trim() {
            "true" => true,
            "false" => false,
            other => return Err(src.err(n, format!("\"{}\" is not true or false", echo(other)))),
        }),
        "string" => Value::Text(value("value")?),
        "rgb" => {
            let v = numbers(src, n, &value("value")?)?;
            match v.as_slice() {
                [x] => Value::Rgb([*x; 3]),
                [r, g, b] => Value::Rgb([*r, *g, *b]),
                _ => return Err(src.err(n, "\"value\" must be one or three numbers")),
            }
        }
        "spectrum" => {
            if n.attribute("filename").is_some() {
                return Ok(Value::Unread("spectrum file".into()));
            }
            let text = value("value")?;
            if text.contains(':') {
                return Ok(Value::Unread("spectrum given by wavelengths".into()));
            }
            match numbers(src, n, &text)?.as_slice() {
                [x] => Value::Rgb([*x; 3]),
                _ => return Err(src.err(n, "a uniform spectrum has one value")),
            }
        }
        "point" | "vector" => {
            let v = match attr(src, n, "value", defaults)? {
                Some(t) => numbers(src, n, &t)?,
                None => {
                    let mut v = Vec::new();
                    for k in ["x", "y", "z"] {
                        v.push(match attr(src, n, k, defaults)? {
                            Some(t) => one(src, n, &t)?,
                            None => 0.0,
                        });
                    }
                    v
                }
            };
            match v.as_slice() {
                [x, y, z] => Value::Vector([*x, *y, *z]),
                _ => return Err(src.err(n, "needs three numbers")),
            }
        }
        "transform" => Value::Transform(transform(src, n, defaults)?),
        _ => unreachable!("property() is called for property tags only"),
    })
}

fn one(src: Src, n: Node, text: &str) -> Result<f64, String> {
    match numbers(src, n, text)?.as_slice() {
        [x] => Ok(*x),
        _ => Err(src.err(n, format!("\"{}\" must be one number", echo(text)))),
    }
}

fn triple(
    src: Src,
    n: Node,
    key: &str,
    defaults: &HashMap<String, String>,
) -> Result<Option<DVec3>, String> {
    match attr(src, n, key, defaults)? {
        None => Ok(None),
        Some(t) => match numbers(src, n, &t)?.as_slice() {
            [x, y, z] => Ok(Some(DVec3::new(*x, *y, *z))),
            _ => Err(src.err(n, format!("\"{key}\" must be three numbers"))),
        },
    }
}

/// A `<transform>`: its operations in order, each applied after the ones before it.
pub fn transform(
    src: Src,
    node: Node,
    defaults: &HashMap<String, String>,
) -> Result<DMat4, String> {
    let mut m = DMat4::IDENTITY;
    for op in node.children().filter(Node::is_element) {
        let xyz = |default: f64| -> Result<DVec3, String> {
            let mut v = [default; 3];
            for (i, k) in ["x", "y", "z"].iter().enumerate() {
                if let Some(t) = attr(src, op, k, defaults)? {
                    v[i] = one(src, op, &t)?;
                }
            }
            Ok(DVec3::from_array(v))
        };
        let step = match op.tag_name().name() {
            "translate" => DMat4::from_translation(match triple(src, op, "value", defaults)? {
                Some(v) => v,
                None => xyz(0.0)?,
            }),
            "scale" => {
                let v = match attr(src, op, "value", defaults)? {
                    Some(t) => match numbers(src, op, &t)?.as_slice() {
                        [s] => DVec3::splat(*s),
                        [x, y, z] => DVec3::new(*x, *y, *z),
                        _ => return Err(src.err(op, "\"value\" must be one or three numbers")),
                    },
                    None => xyz(1.0)?,
                };
                DMat4::from_scale(v)
            }
            "rotate" => {
                let axis = match triple(src, op, "value", defaults)? {
                    Some(v) => v,
                    None => xyz(0.0)?,
                };
                let angle = one(
                    src,
                    op,
                    &attr(src, op, "angle", defaults)?
                        .ok_or_else(|| src.err(op, "needs an \"angle\" (degrees)"))?,
                )?;
                let axis = axis
                    .try_normalize()
                    .ok_or_else(|| src.err(op, "the rotation axis is zero"))?;
                DMat4::from_axis_angle(axis, angle.to_radians())
            }
            "matrix" => {
                let v = numbers(
                    src,
                    op,
                    &attr(src, op, "value", defaults)?
                        .ok_or_else(|| src.err(op, "needs a \"value\""))?,
                )?;
                match v.len() {
                    16 => DMat4::from_cols_array(&v.try_into().expect("16 numbers")).transpose(),
                    9 => {
                        let mut a = [0.0; 16];
                        for r in 0..3 {
                            for c in 0..3 {
                                a[4 * r + c] = v[3 * r + c];
                            }
                        }
                        a[15] = 1.0;
                        DMat4::from_cols_array(&a).transpose()
                    }
                    n => {
                        return Err(src.err(op, format!("a matrix has 16 (or 9) numbers, not {n}")))
                    }
                }
            }
            "lookat" => {
                let origin = triple(src, op, "origin", defaults)?
                    .ok_or_else(|| src.err(op, "needs \"origin\""))?;
                let target = triple(src, op, "target", defaults)?
                    .ok_or_else(|| src.err(op, "needs \"target\""))?;
                let up = triple(src, op, "up", defaults)?.unwrap_or(DVec3::Y);
                look_at(origin, target, up).ok_or_else(|| {
                    src.err(
                        op,
                        "origin and target coincide, or up is parallel to the view direction",
                    )
                })?
            }
            other => {
                return Err(src.err(
                    op,
                    format!(
                    "unknown transform operation <{}> (translate, rotate, scale, matrix, lookat)",
                    echo(other)
                ),
                ))
            }
        };
        m = step * m;
        if !m.is_finite() {
            return Err(src.err(op, "the transform is not finite"));
        }
    }
    Ok(m)
}

/// Mitsuba's look-at frame: columns (left, up, forward, origin), forward = +z.
pub fn look_at(origin: DVec3, target: DVec3, up: DVec3) -> Option<DMat4> {
    let dir = (target - origin).try_normalize()?;
    let left = up.cross(dir).try_normalize()?;
    let new_up = dir.cross(left);
    Some(DMat4::from_cols(
        left.extend(0.0),
        new_up.extend(0.0),
        dir.extend(0.0),
        origin.extend(1.0),
    ))
}
