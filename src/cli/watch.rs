//! `pile run --watch`: the strategy file read again before every decision; a new version
//! that checks clean decides from then on, one that does not has its diagnostics printed and
//! the running strategy carries on.
//!
//! Polling, not file notifications (`notify`): the loop asks once per cycle anyway, so a
//! read and a hash of a small file per cycle is all a watch needs, and it sees every kind of
//! rewrite alike (in place, or a new file renamed over the old one, which a watch on the old
//! inode would miss). The text's hash, not the mtime, says whether it changed: a rewrite
//! within the mtime's granularity is still seen, and touching the file is not a change.

use std::path::PathBuf;

use pile::check;
use pile::framework::reload::hash;
use pile::framework::{Reload, Reloader};

use super::output::render;

/// The strategy file, watched.
pub struct FileWatch {
    /// The file.
    pub path: PathBuf,
    /// The running strategy's name: the new file must have it.
    pub strategy: String,
    /// `--set`, applied to every new version.
    pub set: Vec<String>,
    /// The hash of the version seen last (checked or not).
    pub seen: String,
    /// The file could not be read at the last poll (said once).
    pub unreadable: bool,
}

impl FileWatch {
    /// Explains a version that is not used.
    fn refuse(&self, why: &str) {
        eprintln!(
            "watch: {} changed but {why}; the running strategy carries on",
            self.path.display()
        );
    }
}

impl Reloader for FileWatch {
    fn poll(&mut self) -> Option<Reload> {
        let text = match std::fs::read_to_string(&self.path) {
            Ok(text) => text,
            Err(e) => {
                // Said once, until the file can be read again (an editor between writes).
                if !self.unreadable {
                    self.unreadable = true;
                    self.refuse(&format!("cannot be read ({e})"));
                }
                return None;
            }
        };
        self.unreadable = false;
        let h = hash(&text);
        if h == self.seen {
            return None;
        }
        self.seen = h;
        let program = match check::check_source(&self.path.display().to_string(), &text) {
            Ok(p) => p,
            Err(d) => {
                eprint!("{}", render(&d));
                self.refuse("it does not check");
                return None;
            }
        };
        let Some(strategy) = program.strategy(&self.strategy) else {
            self.refuse(&format!("it has no strategy `{}`", self.strategy));
            return None;
        };
        let params = match check::parse_overrides(strategy, &self.set) {
            Ok(p) => p,
            Err(d) => {
                eprint!("{}", render(&d));
                self.refuse("--set does not fit it");
                return None;
            }
        };
        Some(Reload {
            program,
            strategy: self.strategy.clone(),
            params,
        })
    }
}
