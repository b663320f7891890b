//! The claims ledger: each reproduced paper's own statements held against ridelab's numbers,
//! one entry per statement with the paper's value, ridelab's, a verdict computed from the two
//! (never written by hand) and why they differ or cannot be compared. Written by the report
//! generator as `claims.json` and a "Claims" section; the numbers come from `analysis` and
//! `time`, the rules of each verdict live beside its claim, one file per paper.

use std::fmt::Write as _;

use serde::Serialize;

use crate::paper_runs::RunSet;

/// Whether a claim is a number or a statement about a trend or a comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// A number.
    Quantitative,
    /// A trend or a comparison.
    Qualitative,
}

/// What ridelab's numbers say about a claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// ridelab's numbers support it.
    Agrees,
    /// They do not (the explanation says how far and why).
    Differs,
    /// It is not a thing ridelab computes (hardware, a test rig).
    CannotCheck,
}

impl Verdict {
    /// The verdict as JSON spells it.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Agrees => "agrees",
            Verdict::Differs => "differs",
            Verdict::CannotCheck => "cannot_check",
        }
    }

    fn of(holds: bool) -> Verdict {
        if holds {
            Verdict::Agrees
        } else {
            Verdict::Differs
        }
    }
}

/// One statement of a paper and what ridelab finds.
#[derive(Debug, Clone, Serialize)]
pub struct Claim {
    /// Stable name, pinned by the tests (`zhang.kc_value`).
    pub id: &'static str,
    /// The claim, in the paper's words or close to them.
    pub claim: String,
    /// Where in the paper.
    pub source: String,
    /// A number or a statement.
    pub kind: Kind,
    /// What the paper says.
    pub paper_value: String,
    /// What ridelab computes.
    pub ridelab_value: String,
    /// Whether they agree.
    pub verdict: Verdict,
    /// Why, and what the difference means.
    pub explanation: String,
}

/// The ledgers of one report directory as `claims.json`: `{"papers": [{"paper", "counts",
/// "claims": [...]}]}` (one entry per paper the directory reproduces).
pub fn claims_json(ledgers: &[(&str, &[Claim])]) -> serde_json::Value {
    let papers: Vec<serde_json::Value> = ledgers
        .iter()
        .map(|(paper, claims)| {
            let count = |v: Verdict| claims.iter().filter(|c| c.verdict == v).count();
            serde_json::json!({
                "paper": paper,
                "counts": {
                    "agrees": count(Verdict::Agrees),
                    "differs": count(Verdict::Differs),
                    "cannot_check": count(Verdict::CannotCheck),
                },
                "claims": claims,
            })
        })
        .collect();
    serde_json::json!({ "papers": papers })
}

/// The "Claims" section of a summary.
pub fn claims_markdown(paper: &str, claims: &[Claim]) -> String {
    let count = |v: Verdict| claims.iter().filter(|c| c.verdict == v).count();
    let mut s = format!(
        "\n## Claims of {paper}, checked\n\n{} agree, {} differ, {} cannot be checked (`claims.json` has each with its explanation).\n\n| verdict | claim | source | paper | ridelab | why |\n|---|---|---|---|---|---|\n",
        count(Verdict::Agrees),
        count(Verdict::Differs),
        count(Verdict::CannotCheck)
    );
    for c in claims {
        let cell = |t: &str| t.replace('|', "\\|").replace('\n', " ");
        let _ = writeln!(
            s,
            "| **{}** | {} | {} | {} | {} | {} |",
            c.verdict.name(),
            cell(&c.claim),
            cell(&c.source),
            cell(&c.paper_value),
            cell(&c.ridelab_value),
            cell(&c.explanation)
        );
    }
    s
}

/// The "Claims" section of an index.html.
pub fn claims_html(paper: &str, claims: &[Claim]) -> String {
    let esc = ridelab::report::html::escape;
    let mut s = format!(
        "<h2>Claims of {}, checked</h2>\n<table class=\"claims\">\n<tr><th>verdict</th><th>claim</th><th>source</th><th>paper</th><th>ridelab</th><th>why</th></tr>\n",
        esc(paper)
    );
    for c in claims {
        let _ = writeln!(
            s,
            "<tr class=\"{v}\"><td><b>{v}</b></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&c.claim),
            esc(&c.source),
            esc(&c.paper_value),
            esc(&c.ridelab_value),
            esc(&c.explanation),
            v = c.verdict.name()
        );
    }
    s.push_str("</table>\n");
    s
}

mod ali2023;
mod patil2012;
mod thuan;
mod zhang2016;

pub use ali2023::ali2023;
pub use patil2012::patil2012;
pub use thuan::thuan;
pub use zhang2016::{zhang2016, ZhangEvidence};

// Readings of a run set the ledgers share.

pub(crate) fn peak(set: &RunSet, run: &str, output: &str) -> f64 {
    set.extreme(run, output)
        .map_or(f64::NAN, |e| e.max.abs().max(e.min.abs()))
}

pub(crate) fn range(set: &RunSet, run: &str, output: &str) -> (f64, f64) {
    set.extreme(run, output)
        .map_or((f64::NAN, f64::NAN), |e| (e.min, e.max))
}

/// The last time `output` of `run` is above `fraction` of its peak magnitude: when it settles.
pub(crate) fn settling_time_s(set: &RunSet, run: &str, output: &str, fraction: f64) -> f64 {
    let Some((_, r)) = set.runs.iter().find(|(l, _)| l == run) else {
        return f64::NAN;
    };
    let Ok(y) = r.series(output) else {
        return f64::NAN;
    };
    let top = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    y.iter()
        .rposition(|v| v.abs() > fraction * top)
        .map_or(0.0, |k| r.time_s[k])
}

pub(crate) fn change_pct(value: f64, base: f64) -> f64 {
    100.0 * (value / base - 1.0)
}
