//! Finds the line of a dotted key (`loihi.random.vth_mant`) in the config text, so validation
//! errors can point at it. A small scanner is enough: our config uses `[table]` headers and
//! `key = value` lines (multi-line arrays are skipped over, never matched as keys).

use std::collections::HashMap;

#[derive(Debug)]
pub struct KeyLocator {
    lines: HashMap<String, usize>,
}

impl KeyLocator {
    /// The dotted key defined on 1-based `line`, if any.
    pub fn key_at(&self, line: usize) -> Option<&str> {
        self.lines
            .iter()
            .find(|(_, &l)| l == line)
            .map(|(k, _)| k.as_str())
    }
}

impl KeyLocator {
    pub fn new(text: &str) -> Self {
        let mut lines = HashMap::new();
        let mut table = String::new();
        let mut open_brackets = 0i32;
        for (i, raw) in text.lines().enumerate() {
            let line = strip_comment(raw).trim();
            if open_brackets > 0 {
                open_brackets += bracket_balance(line);
                continue;
            }
            if line.starts_with('[') && !line.contains('=') {
                table = line
                    .trim_matches(|c| c == '[' || c == ']')
                    .trim()
                    .to_string();
                lines.insert(table.clone(), i + 1);
                continue;
            }
            if let Some((key, value)) = line.split_once('=') {
                let key = key.trim().trim_matches('"');
                let full = if table.is_empty() {
                    key.to_string()
                } else {
                    format!("{table}.{key}")
                };
                lines.insert(full, i + 1);
                open_brackets = bracket_balance(value).max(0);
            }
        }
        KeyLocator { lines }
    }

    /// 1-based line of `key`, if it appears in the text.
    pub fn line(&self, key: &str) -> Option<usize> {
        self.lines.get(key).copied()
    }

    /// "`key` (line N)" or "`key`" when the key is absent from the text.
    pub fn describe(&self, key: &str) -> String {
        match self.line(key) {
            Some(n) => format!("line {n}: `{key}`"),
            None => format!("`{key}`"),
        }
    }
}

fn strip_comment(line: &str) -> &str {
    // '#' inside a quoted string is not a comment.
    let mut in_str = false;
    for (i, c) in line.char_indices() {
        match c {
            '"' => in_str = !in_str,
            '#' if !in_str => return &line[..i],
            _ => {}
        }
    }
    line
}

fn bracket_balance(s: &str) -> i32 {
    s.chars().fold(0, |acc, c| match c {
        '[' => acc + 1,
        ']' => acc - 1,
        _ => acc,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_keys_in_tables_and_skips_arrays() {
        let text = "[a]\nx = 1 # c\nlist = [\n  \"p\",\n  \"q = r\",\n]\n[a.b]\ny = 2\n";
        let loc = KeyLocator::new(text);
        assert_eq!(loc.line("a.x"), Some(2));
        assert_eq!(loc.line("a.list"), Some(3));
        assert_eq!(loc.line("a.b.y"), Some(8));
        assert_eq!(loc.line("a.q"), None);
        assert_eq!(loc.line("a.b"), Some(7));
    }
}
