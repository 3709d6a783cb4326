//! The strategy an episode runs, as the trace records it (file name, hash and text, so that
//! `pile replay` needs nothing but the trace), and strategies replaced while it runs
//! (`pile run --watch`): a [`Reloader`] asked between cycles.

use serde::{Deserialize, Serialize};

use crate::check::Program;
use crate::check::program::Literal;
use crate::eval::Interpreter;

/// A strategy file as the trace records it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StrategySource {
    /// The file's name as it was given.
    pub file: String,
    /// [`hash`] of its text.
    pub hash: String,
    /// Its whole text.
    pub text: String,
}

impl StrategySource {
    /// The user's file of `interp`'s strategy (the stdlib is part of the binary).
    pub fn of(interp: &Interpreter) -> StrategySource {
        let file = interp.program().sources.get(interp.strategy().span.file);
        StrategySource {
            file: file.name.clone(),
            hash: hash(&file.text),
            text: file.text.to_string(),
        }
    }
}

/// The 64-bit FNV-1a hash of `text`, as 16 hex digits: stable across builds and platforms
/// (std's hashers are not), and enough to tell versions of one file apart.
pub fn hash(text: &str) -> String {
    let h = text.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    });
    format!("{h:016x}")
}

/// The param values of `interp`, `name=value`, as `start` and `reload` record them.
pub fn param_texts(interp: &Interpreter) -> Vec<String> {
    interp
        .params()
        .map(|(n, v)| match v {
            Literal::Number(x) => format!("{n}={x}"),
            Literal::Bool(b) => format!("{n}={b}"),
        })
        .collect()
}

/// A strategy that checked clean, to run from the next cycle on.
#[derive(Debug)]
pub struct Reload {
    /// The checked program.
    pub program: Program,
    /// The strategy's name in it.
    pub strategy: String,
    /// Its param values (one per param).
    pub params: Vec<Literal>,
}

impl Reload {
    /// The interpreter of the new strategy, with `limits`.
    pub fn interpreter(&self, limits: crate::eval::Limits) -> Interpreter<'_> {
        Interpreter::new(&self.program, &self.strategy)
            .expect("a reload names a strategy of its program")
            .with_params(self.params.clone())
            .with_limits(limits)
    }
}

/// Asked by the loop before every decision: a new strategy to use from now on, if any.
/// Whoever implements it reports a file that does not check (the loop keeps the old one).
pub trait Reloader {
    /// A new strategy, or `None` to keep the current one.
    fn poll(&mut self) -> Option<Reload>;
}

/// Never reloads.
impl Reloader for () {
    fn poll(&mut self) -> Option<Reload> {
        None
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_hash_is_fnv_1a() {
        // Published FNV-1a 64 test vectors.
        assert_eq!(super::hash(""), "cbf29ce484222325");
        assert_eq!(super::hash("a"), "af63dc4c8601ec8c");
    }
}
