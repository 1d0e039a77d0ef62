//! Find the line of a dotted key in the TOML text, for error messages.

/// Line numbers (1-based) of keys and tables in one TOML document.
pub struct Locator {
    doc: Option<toml_edit::Document<String>>,
    text: String,
}

impl Locator {
    pub fn new(text: &str) -> Locator {
        Locator {
            doc: toml_edit::Document::parse(text.to_string()).ok(),
            text: text.to_string(),
        }
    }

    pub fn line_of_offset(&self, offset: usize) -> usize {
        let end = offset.min(self.text.len());
        self.text.as_bytes()[..end]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1
    }

    /// Line of the value of `key` (e.g. "camera.resolution"), else of its nearest existing
    /// parent table, else None.
    pub fn line(&self, key: &str) -> Option<usize> {
        let doc = self.doc.as_ref()?;
        let parts: Vec<&str> = key.split('.').collect();
        let mut best: Option<usize> = None;
        let mut item: &toml_edit::Item = doc.as_item();
        for part in &parts {
            let next = match item {
                toml_edit::Item::Table(t) => t.get(part),
                toml_edit::Item::Value(toml_edit::Value::InlineTable(t)) => t.get(part).map(|_| {
                    // inline tables: use the parent's span
                    item
                }),
                _ => None,
            };
            let Some(next) = next else { break };
            if let toml_edit::Item::Table(t) = item {
                if let Some((k, _)) = t.get_key_value(part) {
                    if let Some(span) = k.span() {
                        best = Some(self.line_of_offset(span.start));
                    }
                }
            }
            if let Some(span) = next.span() {
                best = Some(self.line_of_offset(span.start));
            }
            item = next;
        }
        best
    }

    /// The dotted key whose value (or key) spans byte `offset`, if any.
    pub fn key_at(&self, offset: usize) -> Option<String> {
        let doc = self.doc.as_ref()?;
        fn walk(t: &toml_edit::Table, prefix: &str, offset: usize) -> Option<String> {
            for (k, item) in t.iter() {
                let path = if prefix.is_empty() {
                    k.to_string()
                } else {
                    format!("{prefix}.{k}")
                };
                if let toml_edit::Item::Table(sub) = item {
                    if let Some(p) = walk(sub, &path, offset) {
                        return Some(p);
                    }
                    continue;
                }
                let key_span = t.key(k).and_then(|key| key.span());
                let hit = |s: Option<std::ops::Range<usize>>| {
                    s.is_some_and(|s| s.start <= offset && offset < s.end.max(s.start + 1))
                };
                if hit(item.span()) || hit(key_span) {
                    return Some(path);
                }
            }
            None
        }
        walk(doc.as_table(), "", offset)
    }

    /// The dotted path of the innermost table whose header or body spans byte `offset`
    /// ("" for the top level).
    pub fn table_at(&self, offset: usize) -> String {
        let Some(doc) = self.doc.as_ref() else {
            return String::new();
        };
        fn walk(t: &toml_edit::Table, prefix: &str, offset: usize, best: &mut String) {
            for (k, item) in t.iter() {
                if let toml_edit::Item::Table(sub) = item {
                    let path = if prefix.is_empty() {
                        k.to_string()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    let header = t.key(k).and_then(|key| key.span());
                    let body = sub.span();
                    let within = |s: Option<std::ops::Range<usize>>| {
                        s.is_some_and(|s| s.start <= offset && offset <= s.end)
                    };
                    if within(header) || within(body) {
                        *best = path.clone();
                    }
                    walk(sub, &path, offset, best);
                }
            }
        }
        let mut best = String::new();
        walk(doc.as_table(), "", offset, &mut best);
        best
    }

    /// The whole source text.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The source text of a byte range (for naming a duplicate key).
    pub fn text_of(&self, span: std::ops::Range<usize>) -> &str {
        self.text.get(span).unwrap_or("")
    }
}
