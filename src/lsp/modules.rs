//! Where a `use`d module lives, and file URIs.
//!
//! [`resolve_module`] is the one place the server finds a module: hover and go to definition
//! of `use` paths and imported `def`s all go through it.

use std::path::{Path, PathBuf};

use lsp_types::Uri;

use crate::stdlib;

/// A module's text and the file an editor can open for it.
#[derive(Debug, Clone)]
pub struct ModuleSource {
    /// The file (`None` when it could not be written, see [`stdlib_file`]).
    pub path: Option<PathBuf>,
    /// The module's source.
    pub text: String,
}

/// The module imported as `module` (`std.targets`) by the strategy at `document`.
///
/// Today: the embedded standard library (`src/stdlib.rs`); `document` is where a resolver of
/// user modules (looked up from the strategy's directory) would start.
pub fn resolve_module(document: Option<&Path>, module: &str) -> Option<ModuleSource> {
    let _ = document;
    let found = stdlib::MODULES.iter().find(|m| m.path == module)?;
    Some(ModuleSource {
        path: stdlib_file(found),
        text: found.text.to_string(),
    })
}

/// The stdlib lives inside the binary; an editor opens files. So each module is written
/// once to `pile-<version>/std/NAME.pile` under the user's cache directory (or the temporary
/// one), and rewritten when its text differs (a newer pile, or a file edited by hand).
fn stdlib_file(module: &stdlib::Module) -> Option<PathBuf> {
    let base = std::env::var_os("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))
        .unwrap_or_else(std::env::temp_dir);
    let path = base
        .join(concat!("pile-", env!("CARGO_PKG_VERSION")))
        .join(module.file_name);
    if std::fs::read_to_string(&path).ok().as_deref() == Some(module.text) {
        return Some(path);
    }
    std::fs::create_dir_all(path.parent()?).ok()?;
    // Written aside and renamed, so that another server never reads half a file.
    let aside = path.with_extension(format!("pile.{}", std::process::id()));
    std::fs::write(&aside, module.text).ok()?;
    std::fs::rename(&aside, &path).ok()?;
    Some(path)
}

/// The path of a `file:` URI (`None` for another scheme).
pub fn uri_path(uri: &Uri) -> Option<PathBuf> {
    let rest = uri.as_str().strip_prefix("file://")?;
    // `file:///p` has an empty authority; `file://localhost/p` names this machine.
    let rest = rest.strip_prefix("localhost").unwrap_or(rest);
    if !rest.starts_with('/') {
        return None;
    }
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        match (bytes[i], bytes.get(i + 1), bytes.get(i + 2)) {
            (b'%', Some(&h), Some(&l)) if hex(h).is_some() && hex(l).is_some() => {
                out.push((hex(h)? * 16 + hex(l)?) as u8);
                i += 3;
            }
            (b'?' | b'#', _, _) => break,
            (b, _, _) => {
                out.push(b);
                i += 1;
            }
        }
    }
    Some(PathBuf::from(String::from_utf8(out).ok()?))
}

/// The `file:` URI of an absolute path, every byte but unreserved ones and `/` escaped.
pub fn file_uri(path: &Path) -> Option<Uri> {
    let mut uri = String::from("file://");
    for &b in path.to_str()?.as_bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_round_trip_with_escapes() {
        let path = Path::new("/tmp/a dir/ü#1.pile");
        let uri = file_uri(path).unwrap();
        assert_eq!(uri.as_str(), "file:///tmp/a%20dir/%C3%BC%231.pile");
        assert_eq!(uri_path(&uri).unwrap(), path);
        let other: Uri = "file://localhost/x/y.pile".parse().unwrap();
        assert_eq!(uri_path(&other).unwrap(), Path::new("/x/y.pile"));
        let untitled: Uri = "untitled:Untitled-1".parse().unwrap();
        assert_eq!(uri_path(&untitled), None);
    }

    #[test]
    fn stdlib_modules_resolve_to_files_with_their_text() {
        let targets = resolve_module(None, "std.targets").unwrap();
        let path = targets
            .path
            .expect("a writable cache or temporary directory");
        assert!(path.ends_with("std/targets.pile"));
        assert_eq!(std::fs::read_to_string(path).unwrap(), targets.text);
        assert!(targets.text.contains("def smallest_footprint"));
        assert!(resolve_module(None, "std.nothing").is_none());
    }
}
