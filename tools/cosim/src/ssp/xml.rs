//! A small XML tree read with quick-xml: elements with their resolved namespace, local
//! name, attributes and the line they start on (for error messages), enough for SSP's
//! .ssd and .ssv files; and text escaping for the writer.

use quick_xml::events::{BytesStart, Event};
use quick_xml::name::ResolveResult;
use quick_xml::NsReader;

use crate::error::{Error, Result};

/// One element.
#[derive(Debug, Clone)]
pub struct Element {
    /// Namespace URI ("" when unbound).
    pub ns: String,
    /// Local name.
    pub name: String,
    /// Attributes without namespace declarations, by local name.
    pub attrs: Vec<(String, String)>,
    /// Child elements in document order.
    pub children: Vec<Element>,
    /// Line (1-based) of the start tag's end.
    pub line: usize,
}

impl Element {
    /// Attribute `key`.
    pub fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// Child elements named `name` in namespace `ns`.
    pub fn all<'a>(&'a self, ns: &'a str, name: &'a str) -> impl Iterator<Item = &'a Element> {
        self.children
            .iter()
            .filter(move |c| c.ns == ns && c.name == name)
    }

    /// The first child named `name` in namespace `ns`.
    pub fn first<'a>(&'a self, ns: &str, name: &str) -> Option<&'a Element> {
        self.children.iter().find(|c| c.ns == ns && c.name == name)
    }
}

/// Counts lines up to byte offsets, incrementally.
struct Lines<'a> {
    text: &'a [u8],
    pos: usize,
    line: usize,
}

impl Lines<'_> {
    fn at(&mut self, offset: usize) -> usize {
        let end = offset.min(self.text.len());
        if end > self.pos {
            self.line += self.text[self.pos..end]
                .iter()
                .filter(|&&b| b == b'\n')
                .count();
            self.pos = end;
        }
        self.line
    }
}

fn element(ns: String, e: &BytesStart, line: usize, origin: &str) -> Result<Element> {
    let mut attrs = Vec::new();
    for a in e.attributes() {
        let a = a.map_err(|err| Error::Config(format!("{origin} line {line}: {err}")))?;
        let key = a.key;
        if key.as_ref() == b"xmlns" || key.prefix().is_some_and(|p| p.as_ref() == b"xmlns") {
            continue;
        }
        let value = a
            .unescape_value()
            .map_err(|err| Error::Config(format!("{origin} line {line}: {err}")))?;
        let local = String::from_utf8_lossy(key.local_name().as_ref()).into_owned();
        attrs.push((local, value.into_owned()));
    }
    Ok(Element {
        ns,
        name: String::from_utf8_lossy(e.local_name().as_ref()).into_owned(),
        attrs,
        children: Vec::new(),
        line,
    })
}

/// Parses `text` into its root element; `origin` names the file in errors.
pub fn parse(text: &str, origin: &str) -> Result<Element> {
    let mut reader = NsReader::from_str(text);
    reader.config_mut().trim_text(true);
    let mut lines = Lines {
        text: text.as_bytes(),
        pos: 0,
        line: 1,
    };
    let mut stack: Vec<Element> = Vec::new();
    loop {
        let (ns, event) = match reader.read_resolved_event() {
            Ok((ResolveResult::Bound(n), ev)) => (
                String::from_utf8_lossy(n.as_ref()).into_owned(),
                ev.into_owned(),
            ),
            Ok((_, ev)) => (String::new(), ev.into_owned()),
            Err(e) => {
                let line = lines.at(reader.error_position() as usize);
                return Err(Error::Config(format!(
                    "{origin} line {line}: malformed XML: {e}"
                )));
            }
        };
        let line = lines.at(reader.buffer_position() as usize);
        match event {
            Event::Start(e) => stack.push(element(ns, &e, line, origin)?),
            Event::Empty(e) => {
                let el = element(ns, &e, line, origin)?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(el),
                    None => return Ok(el),
                }
            }
            Event::End(_) => {
                let el = stack.pop().expect("quick-xml checks end tags");
                match stack.last_mut() {
                    Some(parent) => parent.children.push(el),
                    None => return Ok(el),
                }
            }
            Event::Eof => {
                return Err(Error::Config(format!("{origin}: no root element")));
            }
            _ => {}
        }
    }
}

/// `s` escaped for an attribute value or text.
pub fn esc(s: &str) -> String {
    quick_xml::escape::escape(s).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn namespaces_attributes_and_lines() {
        let text = "<?xml version=\"1.0\"?>\n<a:root xmlns:a=\"urn:a\" x=\"1 &amp; 2\">\n  \
                    <a:child y=\"2\"/>\n  <other/>\n</a:root>\n";
        let root = parse(text, "t.xml").unwrap();
        assert_eq!((root.ns.as_str(), root.name.as_str()), ("urn:a", "root"));
        assert_eq!(root.attr("x"), Some("1 & 2"));
        assert_eq!(root.line, 2);
        let c = root.first("urn:a", "child").unwrap();
        assert_eq!((c.attr("y"), c.line), (Some("2"), 3));
        assert_eq!(root.children[1].ns, "");
        assert_eq!(root.children[1].line, 4);
    }

    #[test]
    fn malformed_xml_names_file_and_line() {
        let e = parse("<a>\n<b></c>\n</a>", "bad.ssd")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("bad.ssd line 2: malformed XML"), "{e}");
    }
}
