//! Line checks of OBJ and MTL text before `tobj` parses it.
//!
//! `tobj` reports a malformed file without a line number, and panics on an MTL colour line
//! with fewer than three numbers (`Kd` alone). Every line `tobj` would refuse, or panic on,
//! is checked here first, so the error names the file, the line and the field, and the text
//! `tobj` then sees is one it accepts. The rules are `tobj`'s own: a vertex `v x y z` with
//! an optional `w` or `r g b`, `vt u v`, `vn x y z`, faces of `v`, `v/vt`, `v//vn` or
//! `v/vt/vn` references to elements already defined (negative ones count back from the
//! last); MTL colours `Ka`, `Kd`, `Ks`, `Ke` of three numbers, `Ns`, `Ni`, `d` of one and
//! `illum` an integer 0-255.

use std::str::SplitWhitespace;

/// `file:line: field "key": message`.
fn at(file: &str, line: usize, key: &str, message: impl std::fmt::Display) -> String {
    format!(
        "{file}:{line}: field \"{}\": {message}",
        crate::limits::echo(key)
    )
}

/// Each line that is not blank: its number (from 1), its keyword and the words after it.
fn statements(text: &str) -> impl Iterator<Item = (usize, &str, SplitWhitespace<'_>)> {
    text.lines().enumerate().filter_map(|(i, line)| {
        let mut words = line.split_whitespace();
        let key = words.next()?;
        Some((i + 1, key, words))
    })
}

/// The first `n` words as numbers, or what is wrong with them.
fn numbers<'a>(words: &mut impl Iterator<Item = &'a str>, n: usize) -> Result<Vec<f32>, String> {
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        match words.next() {
            Some(w) => match w.parse::<f32>() {
                Ok(x) => out.push(x),
                Err(_) => return Err(format!("\"{}\" is not a number", crate::limits::echo(w))),
            },
            None => {
                return Err(format!(
                    "expected {n} number{}, found {}",
                    if n == 1 { "" } else { "s" },
                    out.len()
                ))
            }
        }
    }
    Ok(out)
}

/// Check an MTL file's text; `file` names it in messages.
pub fn check_mtl(text: &str, file: &str) -> Result<(), String> {
    for (line_no, key, mut words) in statements(text) {
        let fail = |message: String| at(file, line_no, key, message);
        match key {
            "Ka" | "Kd" | "Ks" | "Ke" => {
                numbers(&mut words, 3).map_err(|m| fail(format!("{m} (a colour: r g b)")))?;
            }
            "Ns" | "Ni" | "d" => {
                numbers(&mut words, 1).map_err(fail)?;
            }
            "illum" => match words.next().map(str::parse::<u8>) {
                Some(Ok(_)) | None => {}
                Some(Err(_)) => return Err(fail("expected an integer 0-255".into())),
            },
            "newmtl" if words.next().is_none() => {
                return Err(fail("a material needs a name".into()));
            }
            "map_Ka" | "map_Kd" | "map_Ks" | "map_Bump" | "map_bump" | "map_Ns" | "map_ns"
            | "map_NS" | "bump" | "map_d"
                if words.next().is_none() =>
            {
                return Err(fail("needs a texture file name".into()));
            }
            _ => {}
        }
    }
    Ok(())
}

/// Counts of what an OBJ file has defined so far, for checking face references.
#[derive(Default)]
struct Defined {
    positions: usize,
    texcoords: usize,
    normals: usize,
    /// Whether the vertices carry colours: all of them or none, as `tobj` needs.
    colored: Option<bool>,
    /// Whether the file has any `vt` / `vn` line at all, anywhere: `tobj` ignores a face's
    /// texture and normal indices only in a file without them.
    file_has_texcoords: bool,
    file_has_normals: bool,
}

/// One face reference (`3`, `3/1`, `3//2`, `3/1/2`, negatives relative) checked against
/// what is defined.
fn check_reference(token: &str, d: &Defined) -> Result<(), String> {
    let parts: Vec<&str> = token.split('/').collect();
    if parts.len() > 3 {
        return Err(format!(
            "\"{}\" has more than three parts (v/vt/vn)",
            crate::limits::echo(token)
        ));
    }
    let kinds = [
        ("position", d.positions),
        ("texture coordinate", d.texcoords),
        ("normal", d.normals),
    ];
    for (k, part) in parts.iter().enumerate() {
        let (what, count) = kinds[k];
        if part.is_empty() {
            if k == 0 {
                return Err(format!(
                    "\"{}\" has no position index",
                    crate::limits::echo(token)
                ));
            }
            continue;
        }
        let Ok(x) = part.parse::<i64>() else {
            return Err(format!("\"{}\" is not an index", crate::limits::echo(part)));
        };
        // `tobj` ignores texture and normal indices when the file has none of them; once
        // the file has some, an index must name one defined above (a later one would reach
        // `tobj`'s overflowing index arithmetic).
        let file_has = [true, d.file_has_texcoords, d.file_has_normals][k];
        if !file_has {
            continue;
        }
        let resolved = if x < 0 { count as i64 + x } else { x - 1 };
        if !(0..count as i64).contains(&resolved) {
            return Err(format!(
                "{what} index {x} does not name one of the {count} {what}s defined above"
            ));
        }
    }
    Ok(())
}

/// Check an OBJ file's text; `file` names it in messages.
pub fn check_obj(text: &str, file: &str) -> Result<(), String> {
    let declares = |key: &str| {
        text.lines()
            .any(|l| l.split_whitespace().next() == Some(key))
    };
    let mut d = Defined {
        file_has_texcoords: declares("vt"),
        file_has_normals: declares("vn"),
        ..Defined::default()
    };
    for (line_no, key, mut words) in statements(text) {
        let fail = |message: String| at(file, line_no, key, message);
        match key {
            "v" => {
                numbers(&mut words, 3).map_err(|m| fail(format!("{m} (a position: x y z)")))?;
                let rest: Vec<&str> = words.collect();
                let colored = match rest.len() {
                    0 => false,
                    1 => {
                        let w = numbers(&mut rest.iter().copied(), 1).map_err(&fail)?[0];
                        if w == 0.0 {
                            return Err(fail("the weight w must not be 0".into()));
                        }
                        false
                    }
                    3 => {
                        numbers(&mut rest.iter().copied(), 3)
                            .map_err(|m| fail(format!("{m} (a colour: r g b)")))?;
                        true
                    }
                    n => {
                        return Err(fail(format!(
                            "expected x y z, then nothing, a weight w or a colour r g b; found {} numbers",
                            3 + n
                        )))
                    }
                };
                if *d.colored.get_or_insert(colored) != colored {
                    return Err(fail(
                        "vertex colours must be given for every vertex or for none".into(),
                    ));
                }
                d.positions += 1;
            }
            "vt" => {
                numbers(&mut words, 2)
                    .map_err(|m| fail(format!("{m} (texture coordinates: u v)")))?;
                d.texcoords += 1;
            }
            "vn" => {
                numbers(&mut words, 3).map_err(|m| fail(format!("{m} (a normal: x y z)")))?;
                d.normals += 1;
            }
            "f" | "l" => {
                for token in words {
                    check_reference(token, &d).map_err(&fail)?;
                }
            }
            _ => {}
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_mtl_colours_are_located_errors() {
        for key in ["Kd", "Ka", "Ks", "Ke"] {
            for numbers in ["", " 0.5", " 0.5 0.5"] {
                let text = format!("newmtl a\n{key}{numbers}\n");
                let e = check_mtl(&text, "m.mtl").unwrap_err();
                assert!(e.starts_with(&format!("m.mtl:2: field \"{key}\"")), "{e}");
            }
            assert!(check_mtl(&format!("newmtl a\n{key} 1 0.5 0\n"), "m.mtl").is_ok());
        }
        let e = check_mtl("newmtl a\nNs shiny\n", "m.mtl").unwrap_err();
        assert!(
            e.contains("m.mtl:2: field \"Ns\": \"shiny\" is not a number"),
            "{e}"
        );
        assert!(check_mtl("newmtl\n", "m.mtl").is_err());
    }

    #[test]
    fn obj_errors_carry_their_line() {
        let e = check_obj("v 0 0 0\nv 1 0\n", "a.obj").unwrap_err();
        assert!(
            e.starts_with("a.obj:2: field \"v\": expected 3 numbers, found 2"),
            "{e}"
        );
        let e = check_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "a.obj").unwrap_err();
        assert!(
            e.starts_with("a.obj:4: field \"f\": position index 4"),
            "{e}"
        );
        let e = check_obj("v 0 0 0\nf 1 -2 1\n", "a.obj").unwrap_err();
        assert!(e.contains("a.obj:2:"), "{e}");
        let e = check_obj("v 0 0 0\nvn 0 0 1\nf 1//2 1//1 1//1\n", "a.obj").unwrap_err();
        assert!(e.contains("normal index 2"), "{e}");
        let e = check_obj("v 0 0 0 0\n", "a.obj").unwrap_err();
        assert!(
            e.contains("a.obj:1:") && e.contains("w must not be 0"),
            "{e}"
        );
        let good = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 -1/1/-1\n";
        assert!(check_obj(good, "a.obj").is_ok());
    }
}
