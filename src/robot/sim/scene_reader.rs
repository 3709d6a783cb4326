//! Typed, path-tracking access to a parsed TOML table, so scene errors name their key.

use std::collections::BTreeSet;
use std::path::Path;

use toml::{Table, Value};

use super::SimError;

/// A view of one TOML table at a known key path, remembering which keys were read.
pub(crate) struct Reader<'a> {
    file: &'a Path,
    path: String,
    table: &'a Table,
    seen: BTreeSet<&'static str>,
}

impl<'a> Reader<'a> {
    pub(crate) fn new(file: &'a Path, path: String, table: &'a Table) -> Self {
        Reader {
            file,
            path,
            table,
            seen: BTreeSet::new(),
        }
    }

    /// The dotted path of `key` in this table.
    pub(crate) fn key_path(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    /// An error about `key`.
    pub(crate) fn error(&self, key: &str, problem: impl Into<String>) -> SimError {
        SimError::Scene {
            file: self.file.to_path_buf(),
            key: self.key_path(key),
            problem: problem.into(),
        }
    }

    /// An error for a missing required `key`, pointing at a misspelt key if there is one.
    pub(crate) fn missing(&self, key: &str, what: &str) -> SimError {
        match self
            .table
            .keys()
            .find(|k| k.as_str() != key && strsim::jaro_winkler(k, key) > 0.85)
        {
            Some(k) => self.error(
                k,
                format!("unknown key (did you mean `{key}`?): {key} is {what}"),
            ),
            None => self.error(key, format!("missing: {what}")),
        }
    }

    fn get(&mut self, key: &'static str) -> Option<&'a Value> {
        self.seen.insert(key);
        self.table.get(key)
    }

    pub(crate) fn has(&self, key: &str) -> bool {
        self.table.contains_key(key)
    }

    /// A number (integer or float), if present.
    pub(crate) fn opt_f64(&mut self, key: &'static str) -> Result<Option<f64>, SimError> {
        match self.get(key) {
            None => Ok(None),
            Some(Value::Float(f)) => Ok(Some(*f)),
            Some(Value::Integer(i)) => Ok(Some(*i as f64)),
            Some(v) => Err(self.error(key, format!("expected a number, found {}", v.type_str()))),
        }
    }

    /// A number in `[min, max]`, or `default` when absent.
    pub(crate) fn f64_in(
        &mut self,
        key: &'static str,
        default: Option<f64>,
        min: f64,
        max: f64,
    ) -> Result<f64, SimError> {
        let v = match (self.opt_f64(key)?, default) {
            (Some(v), _) => v,
            (None, Some(d)) => return Ok(d),
            (None, None) => return Err(self.missing(key, "required")),
        };
        if !(min..=max).contains(&v) {
            return Err(self.error(key, format!("{v} is out of range [{min}, {max}]")));
        }
        Ok(v)
    }

    /// A non-negative integer, or `default` when absent.
    pub(crate) fn u64_or(&mut self, key: &'static str, default: u64) -> Result<u64, SimError> {
        match self.get(key) {
            None => Ok(default),
            Some(Value::Integer(i)) if *i >= 0 => Ok(*i as u64),
            Some(v) => Err(self.error(key, format!("expected a non-negative integer, found {v}"))),
        }
    }

    /// A string, if present.
    pub(crate) fn opt_str(&mut self, key: &'static str) -> Result<Option<&'a str>, SimError> {
        match self.get(key) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s.as_str())),
            Some(v) => Err(self.error(key, format!("expected a string, found {}", v.type_str()))),
        }
    }

    /// A boolean, or `default` when absent.
    pub(crate) fn bool_or(&mut self, key: &'static str, default: bool) -> Result<bool, SimError> {
        match self.get(key) {
            None => Ok(default),
            Some(Value::Boolean(b)) => Ok(*b),
            Some(v) => Err(self.error(
                key,
                format!("expected true or false, found {}", v.type_str()),
            )),
        }
    }

    /// An array of exactly `N` numbers, each in `[min, max]`, if present.
    pub(crate) fn opt_array<const N: usize>(
        &mut self,
        key: &'static str,
        min: f64,
        max: f64,
    ) -> Result<Option<[f64; N]>, SimError> {
        let Some(v) = self.get(key) else {
            return Ok(None);
        };
        let bad = || format!("expected an array of {N} numbers in [{min}, {max}], found {v}");
        let Value::Array(a) = v else {
            return Err(self.error(key, bad()));
        };
        if a.len() != N {
            return Err(self.error(key, bad()));
        }
        let mut out = [0.0; N];
        for (o, x) in out.iter_mut().zip(a) {
            *o = match x {
                Value::Float(f) => *f,
                Value::Integer(i) => *i as f64,
                _ => return Err(self.error(key, bad())),
            };
            if !(min..=max).contains(o) {
                return Err(self.error(key, bad()));
            }
        }
        Ok(Some(out))
    }

    /// An RGB colour as three integers 0-255, if present.
    pub(crate) fn opt_color(&mut self, key: &'static str) -> Result<Option<[u8; 3]>, SimError> {
        Ok(self
            .opt_array::<3>(key, 0.0, 255.0)?
            .map(|c| c.map(|x| x.round() as u8)))
    }

    /// A sub-table, if present.
    pub(crate) fn opt_table(&mut self, key: &'static str) -> Result<Option<Reader<'a>>, SimError> {
        match self.get(key) {
            None => Ok(None),
            Some(Value::Table(t)) => Ok(Some(Reader::new(self.file, self.key_path(key), t))),
            Some(v) => Err(self.error(key, format!("expected a table, found {}", v.type_str()))),
        }
    }

    /// An array of tables (`[[key]]`), empty when absent.
    pub(crate) fn tables(&mut self, key: &'static str) -> Result<Vec<Reader<'a>>, SimError> {
        let file = self.file;
        let base = self.key_path(key);
        match self.get(key) {
            None => Ok(Vec::new()),
            Some(Value::Array(a)) => a
                .iter()
                .enumerate()
                .map(|(i, v)| match v {
                    Value::Table(t) => Ok(Reader::new(file, format!("{base}[{i}]"), t)),
                    _ => Err(SimError::Scene {
                        file: file.to_path_buf(),
                        key: format!("{base}[{i}]"),
                        problem: "expected a table".into(),
                    }),
                })
                .collect(),
            Some(v) => Err(self.error(
                key,
                format!("expected [[{key}]] tables, found {}", v.type_str()),
            )),
        }
    }

    /// Fails on the first key that was never read: catches typos such as `colour`.
    pub(crate) fn finish(self) -> Result<(), SimError> {
        let known: Vec<&str> = self.seen.iter().copied().collect();
        for key in self.table.keys() {
            if !self.seen.contains(key.as_str()) {
                let hint = known
                    .iter()
                    .map(|k| (strsim::jaro_winkler(k, key), *k))
                    .filter(|(s, _)| *s > 0.8)
                    .max_by(|a, b| a.0.total_cmp(&b.0))
                    .map(|(_, k)| format!(" (did you mean `{k}`?)"))
                    .unwrap_or_default();
                return Err(self.error(
                    key,
                    format!("unknown key{hint}; known keys here: {}", known.join(", ")),
                ));
            }
        }
        Ok(())
    }
}
