//! Replay and what-if (`pile replay`): every decision of a trace made again on its recorded
//! context, by the recorded strategy (which must reproduce it exactly) or by another one.
//!
//! A replay re-decides; it does not re-run the episode: each cycle sees the context that was
//! recorded, whatever the new strategy would have done before it.

use super::reload::StrategySource;
use super::trace::{Event, FORMAT};
use crate::check::program::{Literal, Strategy};
use crate::check::{self, Program};
use crate::diagnostic::Diagnostics;
use crate::eval::{ContextSnapshot, Decision, Explanation, Interpreter, RuntimeError};

/// A strategy an episode ran: the one it started with, or one a `reload` brought in.
#[derive(Debug, Clone)]
pub struct RecordedStrategy {
    /// Its name.
    pub strategy: String,
    /// Its param values, `name=value`.
    pub params: Vec<String>,
    /// Its file.
    pub source: StrategySource,
}

impl RecordedStrategy {
    /// The program of the recorded file, checked again; its `use`d modules are found as
    /// when it ran (beside the recorded file, as seen from here, then in `libs` and
    /// `PILE_LIB`).
    pub fn program(&self, libs: &[std::path::PathBuf]) -> Result<Program, Diagnostics> {
        let resolver =
            check::ModuleResolver::for_file(std::path::Path::new(&self.source.file), libs);
        check::check_file(&self.source.file, &self.source.text, &resolver)
    }

    /// The recorded param values for `strategy` (the same file's, checked again).
    pub fn param_values(&self, strategy: &Strategy) -> Result<Vec<Literal>, String> {
        let mut values: Vec<Literal> = strategy.params.iter().map(|p| p.default).collect();
        for text in &self.params {
            let (name, value) = text
                .split_once('=')
                .ok_or_else(|| format!("param `{text}` is not name=value"))?;
            let index = strategy
                .params
                .iter()
                .position(|p| p.name == name)
                .ok_or_else(|| format!("strategy {} has no param `{name}`", strategy.name))?;
            values[index] = match value {
                "true" => Literal::Bool(true),
                "false" => Literal::Bool(false),
                v => Literal::Number(
                    v.parse()
                        .map_err(|_| format!("param `{text}`: not a number"))?,
                ),
            };
        }
        Ok(values)
    }
}

/// One recorded decision.
#[derive(Debug, Clone)]
pub struct RecordedDecision {
    /// Its cycle.
    pub cycle: u32,
    /// Which strategy made it (an index into [`Recorded::strategies`]).
    pub strategy: usize,
    /// What it read.
    pub context: ContextSnapshot,
    /// What it decided.
    pub decision: Decision,
    /// Why.
    pub explanation: Explanation,
}

/// What a trace holds for a replay.
#[derive(Debug, Clone)]
pub struct Recorded {
    /// The strategy of `start`, then one per `reload`, in order.
    pub strategies: Vec<RecordedStrategy>,
    /// Every decision, in order.
    pub decisions: Vec<RecordedDecision>,
}

impl Recorded {
    /// Reads a JSON-lines trace (of this [`FORMAT`]). Errors name the line.
    pub fn read(text: &str) -> Result<Recorded, String> {
        let mut strategies = Vec::new();
        let mut decisions = Vec::new();
        for (i, line) in text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
        {
            let at = |e: String| format!("line {}: {e}", i + 1);
            if strategies.is_empty() {
                // The format first: an older trace fails here with its version named.
                let value: serde_json::Value =
                    serde_json::from_str(line).map_err(|e| at(e.to_string()))?;
                if value["event"] != "start" {
                    return Err(at("a trace starts with a `start` event".into()));
                }
                let format = value["format"].as_u64().unwrap_or(1);
                if format != u64::from(FORMAT) {
                    return Err(at(format!(
                        "trace format {format}: replay needs format {FORMAT} (recorded \
                         decision contexts); record the episode again"
                    )));
                }
            }
            let event: Event = serde_json::from_str(line).map_err(|e| at(e.to_string()))?;
            match event {
                Event::Start {
                    strategy,
                    params,
                    source,
                    ..
                }
                | Event::Reload {
                    strategy,
                    params,
                    source,
                    ..
                } => strategies.push(RecordedStrategy {
                    strategy,
                    params,
                    source,
                }),
                Event::Decide {
                    cycle,
                    context,
                    decision,
                    explanation,
                } => decisions.push(RecordedDecision {
                    cycle,
                    strategy: strategies.len() - 1,
                    context: *context,
                    decision,
                    explanation,
                }),
                _ => {}
            }
        }
        if strategies.is_empty() {
            return Err("the trace is empty".into());
        }
        Ok(Recorded {
            strategies,
            decisions,
        })
    }
}

/// A recorded decision made again.
#[derive(Debug)]
pub struct Redecided<'r> {
    /// The recorded one.
    pub recorded: &'r RecordedDecision,
    /// The new decision and its explanation, or the run-time error it met.
    pub new: Result<(Decision, Explanation), RuntimeError>,
}

impl Redecided<'_> {
    /// Whether the decision is not the recorded one.
    pub fn differs(&self) -> bool {
        !matches!(&self.new, Ok((d, _)) if *d == self.recorded.decision)
    }
}

/// Every recorded decision made again: by `interps[d.strategy]` (the recorded strategies), or
/// by `interps[0]` for all when there is one (another strategy).
pub fn replay<'r>(recorded: &'r Recorded, interps: &[Interpreter]) -> Vec<Redecided<'r>> {
    recorded
        .decisions
        .iter()
        .map(|d| {
            let interp = interps.get(d.strategy).unwrap_or(&interps[0]);
            Redecided {
                recorded: d,
                new: interp.decide_explained(&d.context),
            }
        })
        .collect()
}
