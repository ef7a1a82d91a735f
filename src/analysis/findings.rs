//! FINDINGS.md: what the studies answer, one section per open question of the paper, each
//! sentence made from a sweep's numbers by the rules SWEEPS.md prints (two-sided tests, paired by
//! seed where the values share network and seed, Benjamini–Hochberg q over each sweep,
//! "cannot decide" where the seeds cannot reach the level, silence named as silence).
//!
//! A sweep stage writes its part (`findings.json`: its blocks, one per question it answers, from
//! [`sweep_findings`]); the CLI assembles the file ([`findings_markdown`]) from the current
//! sweeps' parts and, for a sweep not current here, the block the committed file holds (so one
//! `aniso sweep` never erases another sweep's findings), and writes README.md's summary block
//! from it ([`readme_summary`]).

use std::collections::BTreeMap;
use std::fmt::Write;

use serde::{Deserialize, Serialize};

use super::sweep::{sentence, series, silent_drive_sentence, SummaryRow, SILENT};
use crate::config::{Net, Study, Sweep};

/// The paper's open questions (and a place for any other sweep), in FINDINGS.md's order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Question {
    Anisotropy,
    InputNoise,
    Size,
    Duration,
    Pooling,
    Locations,
    SeveralTrajectories,
    Other,
}

impl Question {
    pub const ALL: [Question; 8] = [
        Question::Anisotropy,
        Question::InputNoise,
        Question::Size,
        Question::Duration,
        Question::Pooling,
        Question::Locations,
        Question::SeveralTrajectories,
        Question::Other,
    ];

    pub fn id(self) -> &'static str {
        match self {
            Question::Anisotropy => "anisotropy",
            Question::InputNoise => "input_noise",
            Question::Size => "size",
            Question::Duration => "duration",
            Question::Pooling => "pooling",
            Question::Locations => "locations",
            Question::SeveralTrajectories => "several_trajectories",
            Question::Other => "other",
        }
    }

    pub fn parse(id: &str) -> Option<Question> {
        Question::ALL.into_iter().find(|q| q.id() == id)
    }

    pub fn title(self) -> &'static str {
        match self {
            Question::Anisotropy => "Is it the anisotropy, or locality?",
            Question::InputNoise => "Robustness to input noise",
            Question::Size => "Network size: do more neurons make the network more stable?",
            Question::Duration => "Movement length: beyond 2 seconds?",
            Question::Pooling => "The pooling layout: does pooling help?",
            Question::Locations => "Input locations: similar near, distinct far?",
            Question::SeveralTrajectories => {
                "Several inputs, several trajectories: one read-out for K locations?"
            }
            Question::Other => "Other sweeps",
        }
    }

    /// The headline metrics of a question's sweeps, lead first (the README quotes the lead).
    fn metrics(self) -> &'static [&'static str] {
        match self {
            Question::Anisotropy | Question::InputNoise => &[
                "pca_nmse_common",
                "trialdiff_sd_t150",
                "nrmse_generalisation_reservoir",
                "nrmse_generalisation_pool",
            ],
            Question::Size | Question::Duration | Question::Other => &[
                "nrmse_generalisation_reservoir",
                "nrmse_generalisation_pool",
                "pca_nmse_common",
                "trialdiff_sd_t150",
                "spikes_per_neuron_trial",
            ],
            Question::Pooling => &["nrmse_generalisation_pool", "nrmse_representation_pool"],
            Question::Locations | Question::SeveralTrajectories => &[],
        }
    }
}

/// The questions a sweep answers: by the axis it varies (the first of those that vary), and a
/// locations study's two.
pub fn questions_of(sweep: &Sweep) -> Vec<Question> {
    if sweep.def.study == Some(Study::Locations) {
        let mut q = vec![Question::Locations];
        if !sweep.def.readout_locations.is_empty() {
            q.push(Question::SeveralTrajectories);
        }
        return q;
    }
    let varying: Vec<&str> = sweep
        .axes
        .iter()
        .filter(|(_, v)| v.len() > 1)
        .map(|(k, _)| k.as_str())
        .collect();
    let has = |f: &dyn Fn(&str) -> bool| varying.iter().any(|k| f(k));
    let q = if has(&|k| k == "size.side") {
        Question::Size
    } else if has(&|k| k == "protocol.movement_s") {
        Question::Duration
    } else if has(&|k| k.starts_with("pooling.")) {
        Question::Pooling
    } else if has(&|k| k.ends_with("shift_grid_units")) {
        Question::Anisotropy
    } else if has(&|k| k == "protocol.omitted_per_trial") {
        Question::InputNoise
    } else {
        Question::Other
    };
    vec![q]
}

/// One sweep's block of one question.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Block {
    pub question: Question,
    /// The block's Markdown: a heading line naming the sweep, then one bullet per finding.
    pub text: String,
}

/// What a locations study found ([`crate::stages`] hands its sentences over).
#[derive(Clone, Debug, Default)]
pub struct Studies {
    /// One sentence per network (the dissimilarity study).
    pub locations: Vec<String>,
    /// One sentence per network and read-out (the read-out over K locations).
    pub readout: Vec<String>,
}

/// The sweep's blocks, one per question it answers.
pub fn sweep_findings(sweep: &Sweep, summary: &[SummaryRow], studies: &Studies) -> Vec<Block> {
    let varying: Vec<String> = sweep
        .axes
        .iter()
        .filter(|(_, v)| v.len() > 1 || sweep.axes.len() == 1)
        .map(|(k, v)| {
            let shown: Vec<String> = v.iter().map(crate::config::sweeps::show).collect();
            if shown.len() > 6 {
                format!("`{k}` ({} values)", shown.len())
            } else {
                format!("`{k}` = {}", shown.join(", "))
            }
        })
        .collect();
    let fixed: Vec<String> = sweep
        .axes
        .iter()
        .filter(|(_, v)| v.len() == 1 && sweep.axes.len() > 1)
        .map(|(k, v)| format!("`{k}` = {}", crate::config::sweeps::show(&v[0])))
        .collect();
    let heading = format!(
        "### `{}`: {}{}; {} seeds; networks {}",
        sweep.name,
        varying.join(if sweep.def.zip { " with " } else { " × " }),
        if fixed.is_empty() {
            String::new()
        } else {
            format!(" ({})", fixed.join(", "))
        },
        sweep.def.seeds,
        sweep
            .def
            .networks
            .iter()
            .map(|n| n.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    );
    questions_of(sweep)
        .into_iter()
        .map(|question| {
            let mut bullets: Vec<String> = Vec::new();
            match question {
                Question::Locations => bullets.extend(studies.locations.iter().cloned()),
                Question::SeveralTrajectories => bullets.extend(studies.readout.iter().cloned()),
                _ => {
                    for &name in question.metrics() {
                        let rows = series(summary, name, Net::Anisotropic);
                        if rows.is_empty() {
                            continue;
                        }
                        bullets.extend(sentence(sweep, name, Net::Anisotropic, &rows, summary));
                    }
                    // Pooling: the random network's pool too (does it help there?).
                    if question == Question::Pooling {
                        for &name in question.metrics() {
                            let rows = series(summary, name, Net::Random);
                            if !rows.is_empty() {
                                bullets.extend(sentence(sweep, name, Net::Random, &rows, summary));
                            }
                        }
                    }
                    // Silence, where any chain is silent.
                    for net in Net::ALL {
                        let rows = series(summary, SILENT, net);
                        if rows.iter().any(|r| r.silent_seeds > 0) {
                            bullets.extend(sentence(sweep, SILENT, net, &rows, summary));
                            // and the drive it is silent at (a size rule's question).
                            bullets.extend(silent_drive_sentence(sweep, summary, net));
                        }
                    }
                }
            }
            let mut text = heading.clone();
            text.push_str("\n\n");
            if bullets.is_empty() {
                text.push_str(
                    "- Nothing to report: the sweep has none of this question's metrics.\n",
                );
            }
            for b in bullets {
                let _ = writeln!(text, "- {b}");
            }
            Block { question, text }
        })
        .collect()
}

/// The header of FINDINGS.md.
pub const HEADER: &str = "# FINDINGS — what the studies answer

Generated by `aniso sweep NAME` (and kept by `aniso all`) from the studies' tables; do not edit by \
hand. One section per open question of the paper, one block per sweep that asks it. Every \
sentence is made by the rules printed at the top of [SWEEPS.md](SWEEPS.md) — two-sided tests, \
paired by seed (Wilcoxon signed-rank) where the values share network and seed and Mann–Whitney \
where they do not, Benjamini–Hochberg q-values over each sweep's comparisons, a difference claimed \
only at q < 0.05, \"cannot decide\" where the seeds cannot reach p < 0.05, silent networks named \
as silent and left out of every other measure — and each number comes with its seeds, test and \
q. SWEEPS.md has every metric of every sweep.";

/// The line before each sweep's block: sweep, question and the key of the artifact it came from.
const MARKER: &str = "<!-- findings ";

fn marker(sweep: &str, question: Question, key: &str) -> String {
    format!("{MARKER}{sweep} {} key {key} -->", question.id())
}

/// The whole FINDINGS.md from each defined sweep's blocks with its artifact's key (`None`: not
/// computed yet), in question order and, within a question, in the config's sweep order.
pub fn findings_markdown(sweeps: &[(String, Option<(String, Vec<Block>)>)]) -> String {
    let mut out = String::from(HEADER);
    out.push_str("\n\n");
    for q in Question::ALL {
        let blocks: Vec<(&str, Option<(&str, &Block)>)> = sweeps
            .iter()
            .flat_map(|(name, part)| match part {
                Some((key, blocks)) => blocks
                    .iter()
                    .filter(|b| b.question == q)
                    .map(|b| (name.as_str(), Some((key.as_str(), b))))
                    .collect::<Vec<_>>(),
                None => Vec::new(),
            })
            .collect();
        let missing: Vec<&str> = sweeps
            .iter()
            .filter(|(_, part)| part.is_none())
            .map(|(n, _)| n.as_str())
            .collect();
        if blocks.is_empty() && (q != Question::Other || missing.is_empty()) {
            continue;
        }
        let _ = writeln!(out, "## {}\n", q.title());
        for (name, block) in blocks {
            if let Some((key, b)) = block {
                let _ = writeln!(out, "{}", marker(name, q, key));
                out.push_str(b.text.trim_end());
                out.push_str("\n\n");
            }
        }
        if q == Question::Other {
            for name in &missing {
                let _ = writeln!(
                    out,
                    "- `{name}`: not computed yet for the current config: run `aniso sweep {name}`.\n"
                );
            }
        }
    }
    let trimmed = out.trim_end().to_string();
    trimmed + "\n"
}

/// The blocks of a FINDINGS.md that [`findings_markdown`] wrote: sweep → (key, blocks).
pub fn parse_findings_markdown(text: &str) -> BTreeMap<String, (String, Vec<Block>)> {
    let mut out: BTreeMap<String, (String, Vec<Block>)> = BTreeMap::new();
    let lines: Vec<&str> = text.lines().collect();
    let mut i = 0;
    while i < lines.len() {
        let Some(rest) = lines[i].trim_end().strip_prefix(MARKER) else {
            i += 1;
            continue;
        };
        let parts: Vec<&str> = rest.trim_end_matches("-->").split_whitespace().collect();
        i += 1;
        let [name, question, "key", key] = parts[..] else {
            continue;
        };
        let Some(question) = Question::parse(question) else {
            continue;
        };
        // A block runs to the next marker or section heading.
        let start = i;
        while i < lines.len() && !lines[i].starts_with(MARKER) && !lines[i].starts_with("## ") {
            i += 1;
        }
        let body = lines[start..i].join("\n").trim_end().to_string() + "\n";
        let e = out
            .entry(name.to_string())
            .or_insert_with(|| (key.to_string(), Vec::new()));
        e.1.push(Block {
            question,
            text: body,
        });
    }
    out
}

/// README.md's findings summary: per question, the lead sentence of its first block (the
/// block's sweep named), and where the rest is.
pub fn readme_summary(findings: &str) -> String {
    let parsed = parse_findings_markdown(findings);
    // Blocks in the order FINDINGS.md lists them.
    let mut order: Vec<(usize, Question, String, String)> = Vec::new();
    for (name, (_, blocks)) in &parsed {
        for b in blocks {
            let at = findings
                .find(&format!("{MARKER}{name} {} key", b.question.id()))
                .unwrap_or(usize::MAX);
            let lead = b
                .text
                .lines()
                .find_map(|l| l.strip_prefix("- "))
                .unwrap_or("")
                .to_string();
            order.push((at, b.question, name.clone(), lead));
        }
    }
    order.sort();
    let mut out = String::new();
    let mut seen = Vec::new();
    for (_, q, name, lead) in order {
        if seen.contains(&q) {
            continue;
        }
        seen.push(q);
        let others = parsed
            .iter()
            .filter(|(n, (_, bs))| *n != &name && bs.iter().any(|b| b.question == q))
            .count();
        let more = if others > 0 {
            format!(
                " ({others} more sweep{} in FINDINGS.md)",
                if others > 1 { "s" } else { "" }
            )
        } else {
            String::new()
        };
        let _ = writeln!(out, "- *{}* `{name}`{more}: {lead}", q.title());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn block(q: Question, text: &str) -> Block {
        Block {
            question: q,
            text: text.to_string(),
        }
    }

    #[test]
    fn blocks_are_read_back_with_their_keys_and_summarised() {
        let sweeps = vec![
            (
                "a".to_string(),
                Some((
                    "k1".to_string(),
                    vec![block(
                        Question::Size,
                        "### `a`: x\n\n- lead of a.\n- second.\n",
                    )],
                )),
            ),
            ("b".to_string(), None),
            (
                "c".to_string(),
                Some((
                    "k3".to_string(),
                    vec![
                        block(Question::Locations, "### `c`: loc\n\n- lead of c.\n"),
                        block(
                            Question::SeveralTrajectories,
                            "### `c`: loc\n\n- readout of c.\n",
                        ),
                    ],
                )),
            ),
            (
                "d".to_string(),
                Some((
                    "k4".to_string(),
                    vec![block(Question::Size, "### `d`: y\n\n- lead of d.\n")],
                )),
            ),
        ];
        let text = findings_markdown(&sweeps);
        assert!(text.starts_with(HEADER));
        assert!(text.contains("`b`: not computed yet"));
        let back = parse_findings_markdown(&text);
        assert_eq!(back.len(), 3);
        assert_eq!(back["a"], sweeps[0].1.clone().unwrap());
        assert_eq!(back["c"].1.len(), 2);
        // Written again from what was read, the file is the same.
        let again: Vec<(String, Option<(String, Vec<Block>)>)> = ["a", "b", "c", "d"]
            .iter()
            .map(|n| (n.to_string(), back.get(*n).cloned()))
            .collect();
        assert_eq!(findings_markdown(&again), text);
        let summary = readme_summary(&text);
        let lines: Vec<&str> = summary.lines().collect();
        assert_eq!(lines.len(), 3, "{summary}");
        assert!(lines[0].contains("`a` (1 more sweep in FINDINGS.md): lead of a."));
        assert!(lines[1].contains("`c`: lead of c."));
        assert!(lines[2].contains("`c`: readout of c."));
    }
}
