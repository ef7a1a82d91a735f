//! docs/config.md documents what the code does: every config key with its current default.

use crate::common;

fn leaf_keys(v: &toml::Value, prefix: &str, out: &mut Vec<(String, toml::Value)>) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                leaf_keys(x, &p, out);
            }
        }
        other => out.push((prefix.to_string(), other.clone())),
    }
}

#[test]
fn readme_config_table_lists_every_key_with_its_default() {
    let root = common::repo_root();
    let config: toml::Value =
        toml::from_str(&std::fs::read_to_string(root.join("pipeline.toml")).unwrap()).unwrap();
    let mut keys = Vec::new();
    leaf_keys(&config, "", &mut keys);
    let readme = std::fs::read_to_string(root.join("docs/config.md")).unwrap();
    let table = readme
        .split("<!-- config:start -->")
        .nth(1)
        .unwrap()
        .split("<!-- config:end -->")
        .next()
        .unwrap();
    let mut documented = std::collections::BTreeMap::new();
    for line in table.lines().filter(|l| l.starts_with("| `")) {
        let cells: Vec<&str> = line
            .trim_matches('|')
            .split('|')
            .map(|c| c.trim().trim_matches('`'))
            .collect();
        documented.insert(
            cells[0].to_string(),
            (cells[1].to_string(), cells[2].to_string()),
        );
    }
    for (key, value) in &keys {
        let (default, meaning) = documented
            .get(key)
            .unwrap_or_else(|| panic!("docs/config.md config table lacks `{key}`"));
        assert!(
            !meaning.is_empty(),
            "docs/config.md gives no meaning for `{key}`"
        );
        if default != "[…]" {
            let parsed: toml::Value =
                toml::from_str::<toml::Table>(&format!("x = {default}")).unwrap()["x"].clone();
            assert_eq!(
                &parsed, value,
                "docs/config.md default of `{key}` is {default}, pipeline.toml has {value}"
            );
        }
    }
    assert_eq!(
        documented.len(),
        keys.len(),
        "docs/config.md documents keys that pipeline.toml does not have"
    );
}
