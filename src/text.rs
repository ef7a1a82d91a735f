//! Text that must fit: digit grouping, and names and note lists shortened to a width by whole
//! words and whole items (never cut inside a word unless one word alone is too wide).

/// `1234567` → `1,234,567`.
pub fn group_digits(n: u64) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// `text` within `width` characters: whole, or as many whole words as fit followed by `…`. Only a
/// first word wider than `width` is cut inside.
pub fn fit(text: &str, width: usize) -> String {
    if text.chars().count() <= width {
        return text.to_string();
    }
    let budget = width.saturating_sub(1);
    let mut end = 0;
    for (i, c) in text.char_indices() {
        if text[..i].chars().count() > budget {
            break;
        }
        if c == ' ' {
            end = i;
        }
    }
    let head = if end > 0 {
        text[..end].trim_end_matches([',', ';', ' '])
    } else {
        &text[..text
            .char_indices()
            .nth(budget)
            .map_or(text.len(), |(i, _)| i)]
    };
    format!("{head}…")
}

/// `text` broken at spaces into lines of at most `width` characters (a word wider than that
/// stands alone on its line, whole); lines after the first start with `indent`.
pub fn wrap(text: &str, width: usize, indent: &str) -> Vec<String> {
    let len = |s: &str| s.chars().count();
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    // The first line keeps the text's own leading spaces.
    let own = &text[..text.len() - text.trim_start_matches(' ').len()];
    for word in text.split(' ').filter(|w| !w.is_empty()) {
        let lead = if lines.is_empty() { own } else { indent };
        if line.is_empty() {
            line = format!("{lead}{word}");
        } else if len(&line) + 1 + len(word) <= width {
            line.push(' ');
            line.push_str(word);
        } else {
            lines.push(std::mem::take(&mut line));
            line = format!("{indent}{word}");
        }
    }
    if !line.is_empty() || lines.is_empty() {
        lines.push(line);
    }
    lines
}

/// `items` joined by `", "` after `head` (padding kept, so columns line up), within `width` characters: every item that fits whole, in
/// order; the ones left out are counted at the end (`+2 more`) so nothing is cut mid-word.
pub fn fit_items(head: &str, items: &[String], width: usize) -> String {
    let len = |s: &str| s.chars().count();
    let mut out = head.to_string();
    for (i, item) in items.iter().enumerate() {
        let sep = if i == 0 { " " } else { ", " };
        let rest = items.len() - i - 1;
        let tail = if rest > 0 {
            format!(", +{rest} more")
        } else {
            String::new()
        };
        if len(&out) + len(sep) + len(item) + len(&tail) <= width {
            out.push_str(sep);
            out.push_str(item);
            continue;
        }
        let more = format!("{}+{} more", sep, items.len() - i);
        if len(&out) + len(&more) <= width {
            out.push_str(&more);
        }
        break;
    }
    out.trim_end().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrapped_text_keeps_every_word_whole() {
        let text = "kept the committed lines of sweep[size_fixed_degree_240]'s (not current)";
        let lines = wrap(text, 30, "  ");
        assert!(lines
            .iter()
            .all(|l| l.chars().count() <= 30 || !l.trim().contains(' ')));
        assert_eq!(
            lines
                .join(" ")
                .split_whitespace()
                .collect::<Vec<_>>()
                .join(" "),
            text
        );
        assert!(lines[1..].iter().all(|l| l.starts_with("  ")));
        assert_eq!(wrap("short", 30, "  "), vec!["short".to_string()]);
        assert_eq!(wrap("  lead", 30, "    "), vec!["  lead".to_string()]);
        assert_eq!(wrap("", 30, "  "), vec![String::new()]);
    }

    #[test]
    fn digits_are_grouped_in_threes() {
        assert_eq!(group_digits(0), "0");
        assert_eq!(group_digits(999), "999");
        assert_eq!(group_digits(1000), "1,000");
        assert_eq!(group_digits(11_520_000), "11,520,000");
    }

    #[test]
    fn fit_keeps_whole_words() {
        assert_eq!(fit("abc", 4), "abc");
        assert_eq!(
            fit("readout[anisotropic, seed 1003]", 40),
            "readout[anisotropic, seed 1003]"
        );
        assert_eq!(
            fit("spikes[random, anisotropy p2 seed 1003]", 30),
            "spikes[random, anisotropy p2…"
        );
        // One word wider than the width is the only thing cut inside.
        assert_eq!(fit("abcdef", 4), "abc…");
        assert!(fit("a bb ccc dddd", 9).chars().count() <= 9);
    }

    #[test]
    fn fit_items_leaves_out_whole_items_and_counts_them() {
        let items: Vec<String> = ["E rate 0.1453", "pool rate 0.1960", "synapses 1,013,281"]
            .map(String::from)
            .to_vec();
        assert_eq!(
            fit_items("spikes", &items, 100),
            "spikes E rate 0.1453, pool rate 0.1960, synapses 1,013,281"
        );
        assert_eq!(
            fit_items("spikes", &items, 40),
            "spikes E rate 0.1453, +2 more"
        );
        assert_eq!(fit_items("spikes", &items, 12), "spikes");
        for w in 0..70 {
            let line = fit_items("spikes", &items, w.max(6));
            assert!(line.chars().count() <= w.max(6), "{line:?} wider than {w}");
            assert!(!line.contains('…'));
        }
    }
}
