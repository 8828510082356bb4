//! A value as the user wrote it, for error messages: every configuration and command-line error
//! names the field and shows its value so, never a number parsed and printed back (`1e9` is
//! not `1000000000`, `-0.0` is not `-0`, `1_000` is not `1000`).
//!
//! "As written" is, for a command-line argument, the argument exactly as typed, and for a TOML
//! value, its slice of the document without the whitespace around it (quotes, underscores,
//! exponents and brackets kept). A value the user did not write (a default) is shown as the
//! default's TOML-like form followed by `(default)`.
//!
//! [`Written`] carries a parsed value with its text; [`TomlSource`] finds the text of any field
//! of a parsed TOML document by its dotted path (`sim.rate_hz`), for settings read through serde
//! into plain numbers.

use std::fmt;
use std::ops::Range;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

/// A value with the text it was written as; `Display` shows the text.
#[derive(Clone, Debug, PartialEq)]
pub struct Written<T> {
    value: T,
    text: String,
}

impl<T> Written<T> {
    /// `value`, written as `text` (a command-line argument, exactly as typed).
    pub fn new(value: T, text: &str) -> Self {
        Written {
            value,
            text: text.to_string(),
        }
    }

    /// A value of a TOML document (deserialized as [`Spanned`]) with its text in `document`.
    pub fn in_toml(document: &str, spanned: Spanned<T>) -> Self {
        let text = toml_text(document, spanned.span()).to_string();
        Written {
            value: spanned.into_inner(),
            text,
        }
    }

    /// The parsed value.
    pub fn value(&self) -> &T {
        &self.value
    }

    /// The text as written.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// `text` parsed by `parse`, kept as typed (for a clap `value_parser`: the error of `parse`
    /// is clap's message, which quotes the argument).
    pub fn parse<E>(text: &str, parse: impl FnOnce(&str) -> Result<T, E>) -> Result<Self, E> {
        parse(text).map(|value| Written::new(value, text))
    }
}

impl<T: Copy> Written<T> {
    /// The parsed value, by copy.
    pub fn get(&self) -> T {
        self.value
    }
}

impl<T> fmt::Display for Written<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

/// A TOML value's text: its `span` of `document`, trimmed.
fn toml_text(document: &str, span: Range<usize>) -> &str {
    document[span].trim()
}

/// How an error shows a value: as `written` when the user wrote it, else `default` in its
/// TOML-like form (`Debug`: `1000.0`, `10`, `"cubic"`) followed by `(default)`.
pub fn shown(written: Option<&str>, default: &dyn fmt::Debug) -> String {
    match written {
        Some(text) => text.to_string(),
        None => format!("{default:?} (default)"),
    }
}

/// A parsed TOML document that gives the text of its values by field path.
pub struct TomlSource<'d> {
    document: &'d str,
    root: DeTable<'d>,
}

impl<'d> TomlSource<'d> {
    /// Parses `document`.
    ///
    /// # Errors
    /// The parser's error (which names the line), for a document that is not TOML.
    pub fn parse(document: &'d str) -> Result<Self, toml::de::Error> {
        Ok(TomlSource {
            document,
            root: DeTable::parse(document)?.into_inner(),
        })
    }

    fn find(&self, path: &str) -> Option<&Spanned<DeValue<'d>>> {
        let mut keys = path.split('.');
        let mut value = self.root.get(keys.next()?)?;
        for key in keys {
            match value.get_ref() {
                DeValue::Table(t) => value = t.get(key)?,
                _ => return None,
            }
        }
        Some(value)
    }

    /// The text of the value at `path` (dotted keys, e.g. `sim.rate_hz`), if the document sets
    /// it.
    pub fn written(&self, path: &str) -> Option<&'d str> {
        self.find(path).map(|v| toml_text(self.document, v.span()))
    }

    /// The text of element `index` of the array at `path`, if the document sets it.
    pub fn written_element(&self, path: &str, index: usize) -> Option<&'d str> {
        match self.find(path)?.get_ref() {
            DeValue::Array(a) => a.get(index).map(|v| toml_text(self.document, v.span())),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_values_keep_their_text() {
        let doc = "top = 1_000 # a comment\n[sim]\nrate_hz =   1e9  \nname = 'quintic'\n\
                   [e6]\nsweep_n = [ 10.0, -0.0 ,inf ]\nt = { a = { b = +5e-1 } }\n";
        let s = TomlSource::parse(doc).unwrap();
        assert_eq!(s.written("top"), Some("1_000"));
        assert_eq!(s.written("sim.rate_hz"), Some("1e9"));
        assert_eq!(s.written("sim.name"), Some("'quintic'"));
        assert_eq!(s.written("e6.sweep_n"), Some("[ 10.0, -0.0 ,inf ]"));
        assert_eq!(s.written_element("e6.sweep_n", 1), Some("-0.0"));
        assert_eq!(s.written_element("e6.sweep_n", 2), Some("inf"));
        assert_eq!(s.written_element("e6.sweep_n", 3), None);
        assert_eq!(s.written("e6.t.a.b"), Some("+5e-1"));
        assert_eq!(s.written("e6.rate_hz"), None);
        assert_eq!(s.written("sim.rate_hz.x"), None);
        assert_eq!(s.written("e9"), None);
        // Dotted keys are the same fields as tables.
        let s = TomlSource::parse("sim.rate_hz = 2E3\n").unwrap();
        assert_eq!(s.written("sim.rate_hz"), Some("2E3"));
        assert!(TomlSource::parse("[sim\n").is_err());
    }

    #[test]
    fn spanned_values_and_arguments_keep_their_text() {
        #[derive(serde::Deserialize)]
        struct F {
            x: Spanned<f64>,
        }
        let doc = "x = -0.0\n";
        let f: F = toml::from_str(doc).unwrap();
        let w = Written::in_toml(doc, f.x);
        assert_eq!((w.text(), w.get().to_bits()), ("-0.0", (-0.0f64).to_bits()));
        assert_eq!(w.to_string(), "-0.0");
        let w = Written::parse("1e3", |s| s.parse::<f64>()).unwrap();
        assert_eq!((w.text(), *w.value()), ("1e3", 1000.0));
        assert!(Written::parse("x", |s| s.parse::<f64>()).is_err());
        assert_eq!(shown(Some("1e9"), &1000.0), "1e9");
        assert_eq!(shown(None, &1000.0), "1000.0 (default)");
        assert_eq!(shown(None, &"cubic"), "\"cubic\" (default)");
    }
}
