//! A structural index of a RON document: for every value, its dotted path
//! (`interactions.0.restitution`), its byte span and its line. It serves two purposes:
//! error messages that name the line of a field that failed validation, and command-line
//! overrides (`--set path=value`), which splice the new value's text into the document so
//! that it is parsed, typed and checked exactly like the file itself.
//!
//! Paths: struct fields and map keys by name, sequence and tuple elements by index. Enum
//! variant names and `Some(…)` wrappers are not path segments: `particles.0.material` is the
//! `material` field of the first particle set whatever its kind.

use std::collections::BTreeMap;
use std::ops::Range;

/// Where a value sits in the text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Node {
    /// Byte span of the value (including a leading variant name).
    pub span: Range<usize>,
    /// 1-based line of the field name (or of the value, for elements).
    pub line: usize,
    /// For a struct body: the byte offset of its closing parenthesis (fields can be inserted).
    pub struct_end: Option<usize>,
}

/// The index of one document.
#[derive(Clone, Debug, Default)]
pub struct RonIndex {
    nodes: BTreeMap<String, Node>,
}

struct Scanner<'a> {
    s: &'a [u8],
    pos: usize,
    nodes: BTreeMap<String, Node>,
}

/// RON's whitespace among single bytes: ASCII whitespace and the vertical tab, which
/// `u8::is_ascii_whitespace` leaves out.
fn is_space(b: u8) -> bool {
    b.is_ascii_whitespace() || b == 0x0b
}

fn join(path: &str, seg: &str) -> String {
    if path.is_empty() {
        seg.to_string()
    } else {
        format!("{path}.{seg}")
    }
}

impl<'a> Scanner<'a> {
    fn line_at(&self, pos: usize) -> usize {
        1 + self.s[..pos.min(self.s.len())]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
    }

    fn peek(&self) -> Option<u8> {
        self.s.get(self.pos).copied()
    }

    fn skip_ws(&mut self) {
        loop {
            match self.peek() {
                Some(b) if is_space(b) => self.pos += 1,
                Some(b'/') if self.s.get(self.pos + 1) == Some(&b'/') => {
                    while let Some(b) = self.peek() {
                        self.pos += 1;
                        if b == b'\n' {
                            break;
                        }
                    }
                }
                Some(b'/') if self.s.get(self.pos + 1) == Some(&b'*') => {
                    self.pos += 2;
                    while self.pos < self.s.len()
                        && !(self.s[self.pos] == b'*' && self.s.get(self.pos + 1) == Some(&b'/'))
                    {
                        self.pos += 1;
                    }
                    self.pos = (self.pos + 2).min(self.s.len());
                }
                Some(b'#') if self.s.get(self.pos + 1) == Some(&b'!') => {
                    // Extension attribute: #![enable(...)]
                    while let Some(b) = self.peek() {
                        self.pos += 1;
                        if b == b']' {
                            break;
                        }
                    }
                }
                _ => return,
            }
        }
    }

    fn ident(&mut self) -> Option<Range<usize>> {
        let start = self.pos;
        while let Some(b) = self.peek() {
            if b.is_ascii_alphanumeric() || b == b'_' {
                self.pos += 1;
            } else {
                break;
            }
        }
        (self.pos > start).then_some(start..self.pos)
    }

    fn string(&mut self) {
        // Assumes the opening quote at pos.
        self.pos += 1;
        while let Some(b) = self.peek() {
            self.pos += 1;
            match b {
                b'\\' => self.pos += 1,
                b'"' => return,
                _ => {}
            }
        }
    }

    fn value(&mut self, path: &str, line: usize) {
        self.skip_ws();
        let start = self.pos;
        let mut struct_end = None;
        match self.peek() {
            Some(b'"') => self.string(),
            Some(b'\'') => {
                self.pos += 1;
                while let Some(b) = self.peek() {
                    self.pos += 1;
                    if b == b'\\' {
                        self.pos += 1;
                    } else if b == b'\'' {
                        break;
                    }
                }
            }
            Some(b'(') => struct_end = self.paren_body(path),
            Some(b'[') => self.seq_body(path),
            Some(b'{') => self.map_body(path),
            Some(b) if b.is_ascii_alphabetic() || b == b'_' => {
                self.ident();
                let save = self.pos;
                self.skip_ws();
                if self.peek() == Some(b'(') {
                    struct_end = self.paren_body(path);
                } else {
                    self.pos = save;
                }
            }
            Some(_) => {
                while let Some(b) = self.peek() {
                    if b == b',' || b == b')' || b == b']' || b == b'}' || is_space(b) {
                        break;
                    }
                    self.pos += 1;
                }
            }
            None => {}
        }
        // Text the scanner does not know (the parser reports it, if it is an error) is
        // stepped over, so that every loop over elements ends.
        if self.pos == start && self.pos < self.s.len() {
            self.pos += 1;
        }
        // A `Some(x)` wrapper or a one-field variant keeps the inner value's struct body.
        if struct_end.is_none() {
            if let Some(inner) = self.nodes.get(&join(path, "0")) {
                struct_end = inner.struct_end;
            }
        }
        self.nodes.insert(
            path.to_string(),
            Node {
                span: start..self.pos,
                line,
                struct_end,
            },
        );
    }

    /// Parses `( … )`; returns the offset of the closing parenthesis when it is a struct body.
    fn paren_body(&mut self, path: &str) -> Option<usize> {
        self.pos += 1; // '('
        self.skip_ws();
        // Struct fields look like `name:`; anything else is a tuple.
        let save = self.pos;
        let is_struct = match self.ident() {
            Some(_) => {
                self.skip_ws();
                let colon = self.peek() == Some(b':') && self.s.get(self.pos + 1) != Some(&b':');
                self.pos = save;
                colon
            }
            None => {
                self.pos = save;
                self.peek() == Some(b')')
            }
        };
        let mut index = 0;
        loop {
            self.skip_ws();
            match self.peek() {
                None => return None,
                Some(b')') => {
                    let end = self.pos;
                    self.pos += 1;
                    return is_struct.then_some(end);
                }
                Some(b',') => {
                    self.pos += 1;
                    continue;
                }
                _ => {}
            }
            if is_struct {
                let line = self.line_at(self.pos);
                let name = match self.ident() {
                    Some(r) => String::from_utf8_lossy(&self.s[r]).into_owned(),
                    None => return None,
                };
                self.skip_ws();
                if self.peek() == Some(b':') {
                    self.pos += 1;
                }
                self.value(&join(path, &name), line);
            } else {
                let line = self.line_at(self.pos);
                self.value(&join(path, &index.to_string()), line);
                index += 1;
            }
        }
    }

    fn seq_body(&mut self, path: &str) {
        self.pos += 1; // '['
        let mut index = 0;
        loop {
            self.skip_ws();
            match self.peek() {
                None => return,
                Some(b']') => {
                    self.pos += 1;
                    return;
                }
                Some(b',') => {
                    self.pos += 1;
                    continue;
                }
                _ => {}
            }
            let line = self.line_at(self.pos);
            self.value(&join(path, &index.to_string()), line);
            index += 1;
        }
    }

    fn map_body(&mut self, path: &str) {
        self.pos += 1; // '{'
        loop {
            self.skip_ws();
            match self.peek() {
                None => return,
                Some(b'}') => {
                    self.pos += 1;
                    return;
                }
                Some(b',') => {
                    self.pos += 1;
                    continue;
                }
                _ => {}
            }
            let line = self.line_at(self.pos);
            let kstart = self.pos;
            self.value("\u{0}key", line);
            let key = String::from_utf8_lossy(&self.s[kstart..self.pos])
                .trim_matches('"')
                .to_string();
            self.skip_ws();
            if self.peek() == Some(b':') {
                self.pos += 1;
            }
            self.value(&join(path, &key), line);
        }
    }
}

impl RonIndex {
    /// Indexes `text`. Malformed text gives a partial index (the parser reports the error).
    pub fn new(text: &str) -> Self {
        let mut sc = Scanner {
            s: text.as_bytes(),
            pos: 0,
            nodes: BTreeMap::new(),
        };
        sc.value("", 1);
        sc.nodes.retain(|k, _| !k.starts_with('\u{0}'));
        RonIndex { nodes: sc.nodes }
    }

    /// The node at a dotted path.
    pub fn get(&self, path: &str) -> Option<&Node> {
        self.nodes.get(path)
    }

    /// The line of the value at `path`, or of its nearest enclosing value.
    pub fn line(&self, path: &str) -> Option<usize> {
        let mut p = path;
        loop {
            if let Some(n) = self.nodes.get(p) {
                return Some(n.line);
            }
            match p.rfind('.') {
                Some(k) => p = &p[..k],
                None => return self.nodes.get("").map(|n| n.line),
            }
        }
    }
}

/// The string value at `path` (its quotes removed), if it is one.
fn string_at<'t>(index: &RonIndex, text: &'t str, path: &str) -> Option<&'t str> {
    let n = index.get(path)?;
    let v = text[n.span.clone()].trim();
    (v.len() >= 2 && v.starts_with('"') && v.ends_with('"')).then(|| &v[1..v.len() - 1])
}

/// `path` with its name-addressed segments turned into indices: `parts[drum]` is the element
/// of `parts` whose `name` is "drum", `interactions[shell,steel]` the element whose
/// `materials` are that pair (in either order). Other segments are kept.
pub fn resolve_names(text: &str, path: &str) -> Result<String, String> {
    if !path.contains('[') {
        return Ok(path.to_string());
    }
    let index = RonIndex::new(text);
    let mut out = String::new();
    for seg in path.split('.') {
        let Some((list, rest)) = seg.split_once('[') else {
            out = join(&out, seg);
            continue;
        };
        let key = rest
            .strip_suffix(']')
            .ok_or_else(|| format!("'{seg}': a name in brackets must close with ']'"))?;
        let list_path = join(&out, list);
        let names: Vec<&str> = key.split(',').map(str::trim).collect();
        let matches = |k: usize| -> bool {
            let at = |f: &str| string_at(&index, text, &join(&list_path, &format!("{k}.{f}")));
            match names.as_slice() {
                [name] => at("name") == Some(name),
                [a, b] => {
                    let (x, y) = (at("materials.0"), at("materials.1"));
                    (x == Some(a) && y == Some(b)) || (x == Some(b) && y == Some(a))
                }
                _ => false,
            }
        };
        let count = (0..).take_while(|k| index.get(&join(&list_path, &k.to_string())).is_some());
        match count.clone().find(|&k| matches(k)) {
            Some(k) => out = join(&list_path, &k.to_string()),
            None => {
                let what = if names.len() == 2 {
                    "has materials"
                } else {
                    "is named"
                };
                return Err(format!(
                    "no element of '{list_path}' {what} '{key}' ({} elements)",
                    count.count()
                ));
            }
        }
    }
    Ok(out)
}

/// Replaces (or inserts) the value at `path` in `text` by `value`. Returns the new text, or a
/// message when the path does not lead to a value or a struct that could take the field.
pub fn splice(text: &str, path: &str, value: &str) -> Result<String, String> {
    let index = RonIndex::new(text);
    if let Some(n) = index.get(path) {
        return Ok(format!(
            "{}{}{}",
            &text[..n.span.start],
            value,
            &text[n.span.end..]
        ));
    }
    let (parent, field) = match path.rfind('.') {
        Some(k) => (&path[..k], &path[k + 1..]),
        None => ("", path),
    };
    if field.parse::<usize>().is_ok() {
        return Err(format!("no element '{path}' (index out of range)"));
    }
    if !parent.is_empty() && index.get(parent).is_none() {
        // The enclosing struct is absent too (all its fields defaulted): add it with this one
        // field.
        return splice(text, parent, &format!("({field}: {value})"));
    }
    match index.get(parent).and_then(|n| n.struct_end) {
        Some(end) => {
            let before = text[..end].trim_end();
            let sep = if before.ends_with('(') || before.ends_with(',') {
                ""
            } else {
                ","
            };
            Ok(format!("{before}{sep} {field}: {value}{}", &text[end..]))
        }
        None => Err(format!(
            "no value at '{path}' and no struct '{parent}' to add it to"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = r#"Scenario(
    materials: [
        (name: "glass", density: 2500.0),
    ],
    interactions: [ (materials: ("glass", "glass"), restitution: 0.5) ],
    particles: [ Lattice(material: "glass", radius: Fixed(1e-3)) ],
    step: Some(1e-6),
    // a comment with (parens
    duration: 0.1,
)"#;

    #[test]
    fn paths_and_lines() {
        let ix = RonIndex::new(DOC);
        assert_eq!(ix.get("materials.0.density").unwrap().line, 3);
        assert_eq!(ix.line("interactions.0.restitution"), Some(5));
        assert_eq!(ix.line("interactions.0.materials.1"), Some(5));
        assert_eq!(ix.line("particles.0.radius"), Some(6));
        assert_eq!(ix.line("duration"), Some(9));
        assert_eq!(ix.line("particles.0.nothing"), Some(6));
    }

    #[test]
    fn a_vertical_tab_or_stray_bytes_end_the_scan() {
        // RON reads a vertical tab as whitespace; the index must too, and must finish on
        // anything (found by the fuzz run: it once looped here for ever).
        let ix = RonIndex::new(&DOC.replace("    particles", "\u{b}   particles"));
        assert_eq!(ix.line("particles.0.radius"), Some(6));
        for junk in ["[ ) ) ]", "( a: ] )", "{ ) : }", "Scenario(x: [\u{1}\u{1}"] {
            let _ = RonIndex::new(junk);
        }
    }

    #[test]
    fn names_in_brackets_resolve_to_indices() {
        assert_eq!(
            resolve_names(DOC, "interactions[glass,glass].restitution").unwrap(),
            "interactions.0.restitution"
        );
        assert_eq!(
            resolve_names(DOC, "materials[glass].density").unwrap(),
            "materials.0.density"
        );
        assert_eq!(resolve_names(DOC, "step").unwrap(), "step");
        let e = resolve_names(DOC, "materials[steel].density").unwrap_err();
        assert!(
            e.contains("no element of 'materials' is named 'steel' (1 elements)"),
            "{e}"
        );
        assert!(resolve_names(DOC, "materials[glass.density").is_err());
    }

    #[test]
    fn splice_replaces_and_inserts() {
        let t = splice(DOC, "interactions.0.restitution", "0.7").unwrap();
        assert!(t.contains("restitution: 0.7)"));
        let t = splice(DOC, "particles.0.radius", "Uniform(min: 1e-3, max: 2e-3)").unwrap();
        assert!(t.contains("radius: Uniform(min: 1e-3, max: 2e-3))"));
        let t = splice(DOC, "materials.0.poisson", "0.3").unwrap();
        assert!(t.contains("density: 2500.0, poisson: 0.3)"), "{t}");
        let t = splice(DOC, "gravity", "(0, 0, -9.81)").unwrap();
        assert!(t.trim_end().ends_with("gravity: (0, 0, -9.81))"), "{t}");
        assert!(splice(DOC, "materials.3.density", "1").is_err());
        let t = splice(DOC, "output.checkpoint.every", "5").unwrap();
        assert!(t.contains("output: (checkpoint: (every: 5))"), "{t}");
    }
}
