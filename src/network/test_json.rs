//! Test helper: reads a vector file with every JSON float exactly.
//!
//! serde_json without its `float_roundtrip` feature (the main crate does not enable it) parses
//! some decimal floats one ulp off: "125.99638888888889" comes back as 125.99638888888887.
//! Check values compared with `==` must be parsed correctly rounded, so every number literal
//! with a fraction or exponent is turned into a JSON string first and parsed with Rust's
//! correctly rounded `str::parse::<f64>` by [`f64_of`].

use serde_json::Value;

/// Parses `path` (relative to `tests/vectors/`) with float literals kept as strings.
pub fn read_vectors(relative: &str) -> Value {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/vectors")
        .join(relative);
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    serde_json::from_str(&quote_floats(&text)).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A float check value: a quoted literal (from [`read_vectors`]) or a plain JSON number.
pub fn f64_of(v: &Value) -> f64 {
    match v {
        Value::String(s) => s
            .parse()
            .unwrap_or_else(|e| panic!("not a float: {s:?}: {e}")),
        Value::Number(n) => n.as_f64().expect("number"),
        other => panic!("expected a float, got {other}"),
    }
}

/// Wraps number tokens containing '.', 'e' or 'E' (outside strings) in double quotes.
fn quote_floats(text: &str) -> String {
    let bytes = text.as_bytes();
    let mut out = String::with_capacity(text.len() + 64);
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes[i];
        if b == b'"' {
            // Copy the whole string literal, honouring backslash escapes.
            let start = i;
            i += 1;
            while i < bytes.len() && bytes[i] != b'"' {
                i += if bytes[i] == b'\\' { 2 } else { 1 };
            }
            i = (i + 1).min(bytes.len());
            out.push_str(&text[start..i]);
        } else if b == b'-' || b.is_ascii_digit() {
            let start = i;
            while i < bytes.len()
                && matches!(bytes[i], b'0'..=b'9' | b'-' | b'+' | b'.' | b'e' | b'E')
            {
                i += 1;
            }
            let token = &text[start..i];
            if token.contains(['.', 'e', 'E']) {
                out.push('"');
                out.push_str(token);
                out.push('"');
            } else {
                out.push_str(token);
            }
        } else {
            out.push(b as char);
            i += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_become_exact_strings_and_ints_stay_numbers() {
        let v: Value = serde_json::from_str(&quote_floats(
            r#"{"a": 125.99638888888889, "b": [-3, 1e-3], "s": "x\"1.5"}"#,
        ))
        .unwrap();
        assert_eq!(
            f64_of(&v["a"]),
            "125.99638888888889".parse::<f64>().unwrap()
        );
        assert_eq!(f64_of(&v["a"]).to_bits(), 125.99638888888889f64.to_bits());
        assert_eq!(v["b"][0].as_i64(), Some(-3));
        assert_eq!(f64_of(&v["b"][1]), 0.001);
        assert_eq!(v["s"].as_str(), Some("x\"1.5"));
    }
}
