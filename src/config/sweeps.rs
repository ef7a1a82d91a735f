//! `[sweeps.NAME]` and `[ensemble]`: families of networks as *variants* of the base config.
//!
//! A variant is the base config with a few keys overridden (dotted key → TOML value). The seed
//! ensemble is one variant per seed; a sweep is one variant per (point, seed), where a point sets
//! every axis key to one of its values (the full grid, or the axes paired with `zip = true`).
//! Every variant is built and validated when the config is loaded, so a bad axis value stops the
//! run before anything is computed, with the axis's line.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::{Config, Generator, KeyLocator, Net};

/// How far each chain of a sweep runs.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[serde(rename_all = "lowercase")]
pub enum ChainStage {
    Connectivity,
    Spikes,
    Stability,
    Readout,
}

impl ChainStage {
    pub fn as_str(self) -> &'static str {
        match self {
            ChainStage::Connectivity => "connectivity",
            ChainStage::Spikes => "spikes",
            ChainStage::Stability => "stability",
            ChainStage::Readout => "readout",
        }
    }
}

fn pelenet() -> Generator {
    Generator::Pelenet
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SweepSection {
    /// Seeds per point: `seeds.ensemble_first`, `+1`, … (both networks get the same seed).
    pub seeds: u32,
    /// Generator of the sweep's networks (default: the authors' `pelenet`).
    #[serde(default = "pelenet")]
    pub generator: Generator,
    pub networks: Vec<Net>,
    pub stages: Vec<ChainStage>,
    /// Pair the axes' values (all axes equally long) instead of taking the full grid.
    #[serde(default)]
    pub zip: bool,
    /// Dotted config key → the values it takes.
    pub axes: toml::Table,
    /// An analysis across the points besides the per-point metrics: `"locations"` (every point
    /// an input location; docs/sweeps.md, "Input locations").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub study: Option<Study>,
    /// `study = "locations"`: whether the input patches of two points may overlap.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub allow_overlap: bool,
    /// `study = "locations"`: the numbers K of locations one read-out is trained on (location k →
    /// trajectory k; docs/sweeps.md, "Several trajectories from several inputs"); empty: none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub readout_locations: Vec<u32>,
}

/// The cross-point analyses a sweep can carry.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Study {
    /// How different the activity from two input locations is against their torus distance.
    Locations,
}

/// Where every point of a locations study puts its input patch, per network: (row, column) of
/// the corner, with the E grid side and the patch size.
#[derive(Clone, Debug, PartialEq)]
pub struct LocationLayout {
    pub net: Net,
    pub side: u32,
    pub patch_size: u32,
    pub corners: Vec<(u32, u32)>,
    /// The first point that keeps a network's base patch (the paper's patch of the anisotropic
    /// network): where the read-out's location sets start, for every network. `None` if none.
    pub reference: Option<usize>,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EnsembleSection {
    pub seeds: u32,
    /// Generator of the ensemble's networks (default: the authors' `pelenet`).
    #[serde(default = "pelenet")]
    pub generator: Generator,
}

/// One point of a sweep: a value for every axis, in axis order.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    pub index: usize,
    pub values: Vec<(String, toml::Value)>,
}

impl SweepPoint {
    /// `shift_grid_units=2, omitted_per_trial=4`: the last part of each key and its value.
    pub fn label(&self) -> String {
        self.values
            .iter()
            .map(|(k, v)| format!("{}={}", k.rsplit('.').next().unwrap_or(k), show(v)))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// A TOML scalar as a user wrote it (strings without quotes).
pub fn show(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// A sweep with its axes in the order the config file lists them.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    pub name: String,
    pub def: SweepSection,
    pub axes: Vec<(String, Vec<toml::Value>)>,
    pub points: Vec<SweepPoint>,
    /// The point whose values equal the base config's (what "against the default" compares with).
    pub default_point: Option<usize>,
    /// What does not fit this base config in its points' values (e.g. a pool window at another
    /// base size): empty for a sweep that can run. Such a sweep is left out of the graph; running
    /// it reports these.
    pub invalid: Vec<String>,
}

impl Sweep {
    /// Point `p` by the axes that vary (`movement_s=4.0`): an axis of one value fixes a key for
    /// the whole sweep and is said once, in the section's header. A sweep of one point keeps
    /// every axis.
    pub fn point_label(&self, p: usize) -> String {
        let varying: Vec<bool> = self.axes.iter().map(|(_, v)| v.len() > 1).collect();
        let point = &self.points[p];
        if !varying.contains(&true) {
            return point.label();
        }
        SweepPoint {
            index: point.index,
            values: point
                .values
                .iter()
                .zip(&varying)
                .filter(|(_, &v)| v)
                .map(|(kv, _)| kv.clone())
                .collect(),
        }
        .label()
    }

    pub fn seeds(&self, cfg: &Config) -> Vec<u64> {
        (0..self.def.seeds as u64)
            .map(|i| cfg.seeds.ensemble_first + i)
            .collect()
    }
}

/// The overrides that give both networks seed `seed` from `generator`.
pub fn seed_overrides(generator: Generator, seed: u64) -> Vec<(String, toml::Value)> {
    vec![
        (
            "network.generator".into(),
            toml::Value::String(generator.as_str().into()),
        ),
        (
            "seeds.network_anisotropic".into(),
            toml::Value::Integer(seed as i64),
        ),
        (
            "seeds.network_random".into(),
            toml::Value::Integer(seed as i64),
        ),
    ]
}

/// Sections an axis may not vary: they name files, define the families themselves, or are set
/// per variant by the seeds.
const NOT_AN_AXIS: [&str; 4] = ["paths.", "sweeps.", "ensemble.", "seeds."];

/// Looks up a dotted key in a TOML document.
pub fn get_dotted<'a>(doc: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let mut parts = key.split('.');
    let mut cur = doc.get(parts.next()?)?;
    for p in parts {
        cur = cur.as_table()?.get(p)?;
    }
    Some(cur)
}

/// Sets an existing dotted key in a TOML document.
pub fn set_dotted(doc: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    let (last, path) = parts.split_last().ok_or("empty key")?;
    let mut cur = doc;
    for p in path {
        cur = cur
            .get_mut(*p)
            .and_then(|v| v.as_table_mut())
            .ok_or_else(|| format!("`{key}` is not a key of the config"))?;
    }
    match cur.get(*last) {
        Some(v) if !v.is_table() => {
            cur.insert(last.to_string(), value);
            Ok(())
        }
        Some(_) => Err(format!("`{key}` is a table, not a value")),
        None => Err(format!("`{key}` is not a key of the config")),
    }
}

/// The base config with `overrides` applied, deserialized and validated. Errors are plain
/// messages; the caller says which sweep point they belong to.
pub fn apply_overrides(
    doc: &toml::Table,
    overrides: &[(String, toml::Value)],
    loc: &KeyLocator,
) -> Result<Config, Vec<String>> {
    apply_overrides_by_kind(doc, overrides, loc).map_err(|e| match e {
        OverrideError::Structure(p) | OverrideError::Values(p) => p,
    })
}

/// Why a variant is invalid: a key or type that cannot be (an error for every command), or values
/// that do not fit this base config (a sweep's point at another base size: an error only when the
/// sweep runs).
pub enum OverrideError {
    Structure(Vec<String>),
    Values(Vec<String>),
}

fn apply_overrides_by_kind(
    doc: &toml::Table,
    overrides: &[(String, toml::Value)],
    loc: &KeyLocator,
) -> Result<Config, OverrideError> {
    let mut doc = doc.clone();
    for (k, v) in overrides {
        set_dotted(&mut doc, k, v.clone()).map_err(|e| OverrideError::Structure(vec![e]))?;
    }
    let derived = super::derived_keys(&doc, loc);
    if !derived.is_empty() {
        return Err(OverrideError::Structure(
            derived.iter().map(|p| p.trim().to_string()).collect(),
        ));
    }
    let mut config: Config = toml::Value::Table(doc)
        .try_into()
        .map_err(|e: toml::de::Error| {
            OverrideError::Structure(vec![e.message().trim().to_string()])
        })?;
    let problems = config.finish(loc);
    if problems.is_empty() {
        Ok(config)
    } else {
        Err(OverrideError::Values(
            problems.iter().map(|p| p.trim().to_string()).collect(),
        ))
    }
}

fn numeric(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(f) => Some(*f),
        _ => None,
    }
}

/// Equal as config values: numbers by value (1 == 1.0), everything else structurally.
pub fn same_value(a: &toml::Value, b: &toml::Value) -> bool {
    match (numeric(a), numeric(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

/// Builds every sweep of `config`, checking each definition and every point's config. Problems
/// are `line N: `key`: …` lines like the rest of validation.
pub fn build_sweeps(
    config: &Config,
    doc: &toml::Table,
    loc: &KeyLocator,
) -> Result<Vec<Sweep>, Vec<String>> {
    let mut problems = Vec::new();
    let mut sweeps = Vec::new();
    for (name, def) in &config.sweeps {
        match build_sweep(name, def, doc, loc) {
            Ok(s) => sweeps.push(s),
            Err(p) => problems.extend(p),
        }
    }
    if problems.is_empty() {
        Ok(sweeps)
    } else {
        Err(problems)
    }
}

fn build_sweep(
    name: &str,
    def: &SweepSection,
    doc: &toml::Table,
    loc: &KeyLocator,
) -> Result<Sweep, Vec<String>> {
    let base = format!("sweeps.{name}");
    let mut p = Vec::new();
    let mut fail = |key: &str, msg: String| p.push(format!("  {}: {msg}", loc.describe(key)));
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        fail(
            &base,
            format!(
                "sweep name `{name}` may use only letters, digits, `_` and `-` (it names files)"
            ),
        );
    }
    if def.seeds == 0 || def.seeds > 1000 {
        fail(
            &format!("{base}.seeds"),
            format!("{} is outside 1..=1000 (seeds per point)", def.seeds),
        );
    }
    if def.networks.is_empty() || has_duplicates(&def.networks) {
        fail(
            &format!("{base}.networks"),
            "must list `anisotropic` and/or `random`, each once".into(),
        );
    }
    if def.stages.is_empty() || has_duplicates(&def.stages) {
        fail(
            &format!("{base}.stages"),
            "must list chain stages (connectivity, spikes, stability, readout), each once".into(),
        );
    }
    // Axes in the order of their lines in the file (toml tables are sorted by key).
    let mut axes: Vec<(String, Vec<toml::Value>)> = Vec::new();
    let axis_key = |k: &str| format!("{base}.axes.{k}");
    let mut keyed: Vec<(&String, &toml::Value)> = def.axes.iter().collect();
    keyed.sort_by_key(|(k, _)| loc.line(&axis_key(k)).unwrap_or(usize::MAX));
    if keyed.is_empty() {
        fail(
            &format!("{base}.axes"),
            "a sweep needs at least one axis (`\"section.key\" = [values]`)".into(),
        );
    }
    for (key, values) in keyed {
        let at = axis_key(key);
        if NOT_AN_AXIS.iter().any(|s| key.starts_with(s)) {
            fail(
                &at,
                format!(
                    "`{key}` cannot be an axis (paths, seeds, ensemble and sweeps are not swept)"
                ),
            );
            continue;
        }
        let Some(current) = get_dotted(doc, key) else {
            fail(&at, format!("`{key}` is not a key of the config"));
            continue;
        };
        // A list-valued key can be swept to a scalar its section accepts instead (e.g.
        // `readout.trajectories = "synthetic"`); every point's config is validated below.
        if current.is_table() {
            fail(
                &at,
                format!("`{key}` is a table; only numbers and strings can be swept"),
            );
            continue;
        }
        let Some(list) = values.as_array() else {
            fail(&at, "an axis is a list of values, e.g. `[0, 1, 2]`".into());
            continue;
        };
        if list.is_empty() {
            fail(&at, "the axis has no values".into());
            continue;
        }
        if let Some(bad) = list
            .iter()
            .find(|v| !(v.is_integer() || v.is_float() || v.is_str()))
        {
            fail(&at, format!("{bad} is not a number or string"));
            continue;
        }
        axes.push((key.clone(), list.clone()));
    }
    let longest = axes.iter().map(|a| a.1.len()).max().unwrap_or(0);
    if def.zip && axes.iter().any(|a| a.1.len() != longest && a.1.len() != 1) {
        fail(
            &format!("{base}.zip"),
            format!(
                "zip = true pairs the axes' values, so they must be equally long or of one value, which every point shares (lengths {})",
                axes.iter()
                    .map(|a| a.1.len().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        );
    }
    if !p.is_empty() {
        return Err(p);
    }
    let points = points(&axes, def.zip);
    let mut problems = Vec::new();
    let mut invalid = Vec::new();
    let mut configs: Vec<Option<Config>> = Vec::with_capacity(points.len());
    for (i, a) in points.iter().enumerate() {
        if let Some(b) = points[..i].iter().find(|b| {
            a.values
                .iter()
                .zip(&b.values)
                .all(|((_, x), (_, y))| same_value(x, y))
        }) {
            problems.push(format!(
                "  {}: duplicate point: points {} and {} are both ({})",
                loc.describe(&format!("{base}.axes")),
                b.index,
                a.index,
                a.label()
            ));
        }
        let line = loc.describe(&axis_key(&a.values[0].0));
        match apply_overrides_by_kind(doc, &a.values, loc) {
            Ok(c) => configs.push(Some(c)),
            Err(OverrideError::Structure(errs)) => {
                configs.push(None);
                for e in errs {
                    problems.push(format!("  {line}: point {} ({}): {e}", a.index, a.label()));
                }
            }
            Err(OverrideError::Values(errs)) => {
                configs.push(None);
                for e in errs {
                    invalid.push(format!("  {line}: point {} ({}): {e}", a.index, a.label()));
                }
            }
        }
    }
    if !problems.is_empty() {
        return Err(problems);
    }
    // Points that do not fit this base config: the sweep is kept, to say so when it runs.
    let unfit = |axes, points, invalid| {
        Ok(Sweep {
            name: name.to_string(),
            def: def.clone(),
            axes,
            points,
            default_point: None,
            invalid,
        })
    };
    if !invalid.is_empty() {
        return unfit(axes, points, invalid);
    }
    if def.study == Some(Study::Locations) {
        if let Err(p) = location_layouts(name, def, &points, doc, loc) {
            return unfit(axes, points, p);
        }
    } else if !def.readout_locations.is_empty() {
        return Err(vec![format!(
            "  {}: a read-out over several input locations needs `study = \"locations\"`",
            loc.describe(&format!("{base}.readout_locations"))
        )]);
    }
    // The default point: the one at the base config's values, or else the one that builds the
    // base config's networks and protocol — `size.side` at the stated side (the paper's 60),
    // where every size rule is the identity, is the paper's network however the `[size]`
    // section reads.
    let base_config = apply_overrides(doc, &[], loc).ok();
    let same_networks = |c: &Config| {
        base_config.as_ref().is_some_and(|b| {
            let mut c = c.clone();
            c.size = b.size.clone();
            &c == b
        })
    };
    let default_point = points
        .iter()
        .position(|pt| {
            pt.values
                .iter()
                .all(|(k, v)| get_dotted(doc, k).is_some_and(|cur| same_value(cur, v)))
        })
        .or_else(|| {
            configs
                .iter()
                .position(|c| c.as_ref().is_some_and(&same_networks))
        });
    Ok(Sweep {
        name: name.to_string(),
        def: def.clone(),
        axes,
        points,
        default_point,
        invalid: Vec::new(),
    })
}

/// The input patches of a locations study, one layout per network; problems name the key.
pub fn location_layouts(
    name: &str,
    def: &SweepSection,
    points: &[SweepPoint],
    doc: &toml::Table,
    loc: &KeyLocator,
) -> Result<Vec<LocationLayout>, Vec<String>> {
    let base = format!("sweeps.{name}");
    let at = |k: &str| loc.describe(&format!("{base}.{k}"));
    let mut problems = Vec::new();
    if points.len() < 3 {
        problems.push(format!(
            "  {}: a locations study needs at least 3 points (input locations), got {}",
            at("axes"),
            points.len()
        ));
    }
    if !def.stages.iter().any(|s| *s != ChainStage::Connectivity) {
        problems.push(format!(
            "  {}: a locations study reads the spikes: list `spikes` (or a stage after it)",
            at("stages")
        ));
    }
    let configs: Vec<Config> = points
        .iter()
        .filter_map(|p| apply_overrides(doc, &p.values, loc).ok())
        .collect();
    // The read-out's reference: the first point whose patch axes of a network (in the sweep's
    // order of networks) keep the base config's values — the paper's patch of the anisotropic
    // network; every network's sets start there.
    let reference = def.networks.iter().find_map(|net| {
        points.iter().position(|p| {
            p.values.iter().all(|(k, v)| {
                let prefix = format!("protocol.{}", net.as_str());
                let patch_key = [".patch_row", ".patch_col"]
                    .iter()
                    .any(|s| k.strip_suffix(s) == Some(prefix.as_str()));
                !patch_key || get_dotted(doc, k).is_some_and(|cur| same_value(cur, v))
            })
        })
    });
    let mut layouts = Vec::new();
    for &net in &def.networks {
        let sides: Vec<u32> = configs.iter().map(|c| c.exc_side(net)).collect();
        if sides.windows(2).any(|w| w[0] != w[1]) {
            problems.push(format!(
                "  {}: the points of a locations study must share one E grid ({} network: sides {sides:?})",
                at("axes"),
                net.as_str()
            ));
            continue;
        }
        let ps = configs.first().map_or(0, |c| c.protocol.patch_size);
        let corners: Vec<(u32, u32)> = configs
            .iter()
            .map(|c| {
                let p = c.protocol.patch(net);
                (p.patch_row, p.patch_col)
            })
            .collect();
        for i in 0..corners.len() {
            for j in 0..i {
                let (a, b) = (corners[j], corners[i]);
                if a == b {
                    problems.push(format!(
                        "  {}: points {j} and {i} put the {} network's input patch at the same corner {a:?}",
                        at("axes"),
                        net.as_str()
                    ));
                } else if !def.allow_overlap && a.0.abs_diff(b.0) < ps && a.1.abs_diff(b.1) < ps {
                    problems.push(format!(
                        "  {}: the {} network's {ps} × {ps} input patches of points {j} {a:?} and {i} {b:?} overlap; set `allow_overlap = true` if that is meant",
                        at("allow_overlap"),
                        net.as_str()
                    ));
                }
            }
        }
        layouts.push(LocationLayout {
            net,
            side: sides.first().copied().unwrap_or(0),
            patch_size: ps,
            corners,
            reference,
        });
    }
    if !def.readout_locations.is_empty() {
        problems.extend(readout_problems(
            def,
            &configs,
            points.len(),
            reference,
            &at,
        ));
    }
    if problems.is_empty() {
        Ok(layouts)
    } else {
        Err(problems)
    }
}

/// What is wrong with `readout_locations` for one network's layout.
fn readout_problems(
    def: &SweepSection,
    configs: &[Config],
    n_points: usize,
    reference: Option<usize>,
    at: &dyn Fn(&str) -> String,
) -> Vec<String> {
    let mut problems = Vec::new();
    let ks = &def.readout_locations;
    let trajectories = configs
        .first()
        .map_or(7, |c| c.readout.trajectories.count());
    let most = trajectories.min(n_points);
    if let Some(&k) = ks.iter().find(|&&k| k == 0 || k as usize > most) {
        problems.push(format!(
            "  {}: K = {k} locations, but a read-out over locations trains location k on trajectory k: K must be in 1..={most} ({trajectories} trajectories, {n_points} locations)",
            at("readout_locations")
        ));
    }
    if ks.windows(2).any(|w| w[0] >= w[1]) {
        problems.push(format!(
            "  {}: the numbers of locations must increase ({ks:?})",
            at("readout_locations")
        ));
    }
    if reference.is_none() {
        problems.push(format!(
            "  {}: the read-out's location sets start at the base config's input patch, but no point keeps a network's `protocol.<network>.patch_row` and `patch_col`",
            at("readout_locations"),
        ));
    }
    problems
}

fn has_duplicates<T: Ord + Clone>(v: &[T]) -> bool {
    let mut s = v.to_vec();
    s.sort();
    s.windows(2).any(|w| w[0] == w[1])
}

/// The full grid (first axis varying slowest) or, with `zip`, the i-th value of every axis (an
/// axis of one value gives it to every point).
fn points(axes: &[(String, Vec<toml::Value>)], zip: bool) -> Vec<SweepPoint> {
    let combos: Vec<Vec<usize>> = if zip {
        (0..axes.iter().map(|a| a.1.len()).max().unwrap_or(0))
            .map(|i| {
                axes.iter()
                    .map(|a| if a.1.len() == 1 { 0 } else { i })
                    .collect()
            })
            .collect()
    } else {
        axes.iter().fold(vec![vec![]], |acc, (_, vals)| {
            acc.into_iter()
                .flat_map(|prefix| {
                    (0..vals.len()).map(move |i| {
                        let mut p = prefix.clone();
                        p.push(i);
                        p
                    })
                })
                .collect()
        })
    };
    combos
        .into_iter()
        .enumerate()
        .map(|(index, idx)| SweepPoint {
            index,
            values: axes
                .iter()
                .zip(idx)
                .map(|((k, vals), i)| (k.clone(), vals[i].clone()))
                .collect(),
        })
        .collect()
}

/// The ensemble's seeds (`[ensemble] seeds` from `seeds.ensemble_first`).
pub fn ensemble_seeds(cfg: &Config) -> Vec<u64> {
    (0..cfg.ensemble.seeds as u64)
        .map(|i| cfg.seeds.ensemble_first + i)
        .collect()
}

/// Groups of values by key, for the few places that want a map.
pub fn as_map(values: &[(String, toml::Value)]) -> BTreeMap<String, toml::Value> {
    values.iter().cloned().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(i: i64) -> toml::Value {
        toml::Value::Integer(i)
    }

    #[test]
    fn grid_varies_the_first_axis_slowest_and_zip_pairs() {
        let axes = vec![
            ("a.x".to_string(), vec![v(1), v(2)]),
            ("a.y".to_string(), vec![v(10), v(20)]),
        ];
        let grid = points(&axes, false);
        assert_eq!(grid.len(), 4);
        assert_eq!(grid[1].values[0].1, v(1));
        assert_eq!(grid[1].values[1].1, v(20));
        let zipped = points(&axes, true);
        assert_eq!(zipped.len(), 2);
        assert_eq!(zipped[1].label(), "x=2, y=20");
        // An axis of one value is every point's.
        let mut three = axes.clone();
        three.push(("b.z".to_string(), vec![v(7)]));
        let zipped = points(&three, true);
        assert_eq!(zipped.len(), 2);
        assert_eq!(zipped[1].label(), "x=2, y=20, z=7");
    }

    #[test]
    fn points_are_named_by_the_axes_that_vary() {
        let sweep = |axes: Vec<(String, Vec<toml::Value>)>| Sweep {
            name: "s".into(),
            def: SweepSection {
                seeds: 1,
                generator: Generator::Pelenet,
                networks: vec![],
                stages: vec![],
                zip: false,
                axes: Default::default(),
                study: None,
                allow_overlap: false,
                readout_locations: Vec::new(),
            },
            points: points(&axes, false),
            axes,
            default_point: None,
            invalid: Vec::new(),
        };
        let two = sweep(vec![
            ("size.side".into(), vec![v(30), v(60)]),
            (
                "size.rule".into(),
                vec![toml::Value::String("full_model".into())],
            ),
        ]);
        assert_eq!(two.point_label(1), "side=60");
        assert_eq!(two.points[1].label(), "side=60, rule=full_model");
        let one = sweep(vec![("size.side".into(), vec![v(30)])]);
        assert_eq!(one.point_label(0), "side=30");
    }

    #[test]
    fn the_paper_side_of_a_size_sweep_is_its_default_point() {
        // The shipped config: its size sweeps' side-60 points build the paper's networks under
        // every rule (no key of theirs equals the base's `size.side = 0`); a duration sweep's
        // 2-s point reads synthetic targets, not the base config's files, so it has none.
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("pipeline.toml");
        let loaded = crate::config::load(&path).unwrap();
        for name in ["size_full", "size_fixed_degree", "size_full_240"] {
            let s = loaded.sweep(name).unwrap();
            assert_eq!(s.default_point, Some(1), "{name}");
            assert_eq!(s.point_label(1), "side=60");
        }
        assert_eq!(loaded.sweep("duration").unwrap().default_point, None);
        assert_eq!(loaded.sweep("anisotropy").unwrap().default_point, Some(1));
    }

    #[test]
    fn dotted_keys_are_set_only_where_they_exist() {
        let mut doc: toml::Table = toml::from_str("[a]\nx = 1\n[a.b]\ny = 2\n").unwrap();
        set_dotted(&mut doc, "a.b.y", v(5)).unwrap();
        assert_eq!(get_dotted(&doc, "a.b.y"), Some(&v(5)));
        assert!(set_dotted(&mut doc, "a.z", v(1)).is_err());
        assert!(set_dotted(&mut doc, "a.b", v(1)).is_err());
        assert!(same_value(&v(1), &toml::Value::Float(1.0)));
    }
}
