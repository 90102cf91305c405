//! Load errors that point into the scene file: `scene.toml:12:9: material "red" field "ks": ...`.
//!
//! The loader works with byte spans (from TOML's `Spanned` values and syntax errors); this
//! module turns a span into a 1-based line and column, counted in characters, so that every
//! message names the file, the place and the field.

use std::ops::Range;

/// Why a scene could not be loaded. Every variant names the scene file (or `example:NAME`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// The scene file itself could not be read.
    #[error("{file}: cannot read the scene file: {reason}")]
    Read { file: String, reason: String },
    /// A glTF, Mitsuba or mesh file that could not be imported; the message begins with the
    /// file and, where the format has them, the line and column or the byte offset.
    #[error("{message}")]
    Import { file: String, message: String },
    /// A problem at a known place in the file.
    #[error("{file}:{line}:{column}: {message}")]
    At {
        file: String,
        line: usize,
        column: usize,
        message: String,
    },
}

impl SceneError {
    /// The 1-based line of the problem, when it has one.
    pub fn line(&self) -> Option<usize> {
        match self {
            SceneError::At { line, .. } => Some(*line),
            SceneError::Read { .. } | SceneError::Import { .. } => None,
        }
    }

    /// The message without the file and position prefix.
    pub fn message(&self) -> &str {
        match self {
            SceneError::At { message, .. } => message,
            SceneError::Read { reason, .. } => reason,
            SceneError::Import { message, .. } => message,
        }
    }
}

/// The scene text and its name, for turning spans into positions.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SourceText<'a> {
    pub name: &'a str,
    pub text: &'a str,
}

impl SourceText<'_> {
    /// 1-based (line, column) of a byte offset; offsets past the end clamp to the end and
    /// offsets inside a multi-byte character count as that character.
    pub fn position(&self, offset: usize) -> (usize, usize) {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &self.text[..offset];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = before[line_start..].chars().count() + 1;
        (line, column)
    }

    /// An error at the start of `span`.
    pub fn error(&self, span: Range<usize>, message: impl Into<String>) -> SceneError {
        let (line, column) = self.position(span.start);
        SceneError::At {
            file: self.name.to_string(),
            line,
            column,
            message: message.into(),
        }
    }

    /// A warning string with the same `file:line:column: ` prefix as errors.
    pub fn warning(&self, span: Range<usize>, message: impl AsRef<str>) -> String {
        let (line, column) = self.position(span.start);
        format!("{}:{line}:{column}: {}", self.name, message.as_ref())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_are_one_based_and_count_characters() {
        let src = SourceText {
            name: "s.toml",
            text: "a = 1\nbé = 2\n",
        };
        assert_eq!(src.position(0), (1, 1));
        assert_eq!(src.position(4), (1, 5));
        assert_eq!(src.position(6), (2, 1));
        // 'é' is two bytes; the '=' after it is the 4th character of line 2.
        assert_eq!(src.position(10), (2, 4));
        assert_eq!(src.position(1000), (3, 1));
        let e = src.error(6..7, "boom");
        assert_eq!(e.to_string(), "s.toml:2:1: boom");
        assert_eq!(e.line(), Some(2));
    }
}
