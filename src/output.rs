//! Files pile writes (traces, reports, models): written to a temporary file beside the
//! target and renamed over it only when complete, and never over one of the run's inputs.
//!
//! A run that fails before it finishes leaves the previous file as it was; a path whose
//! parent is a file, or that names the strategy, scene or model being read, is refused with
//! an error that says so.
//!
//! ```
//! use std::io::Write;
//! let dir = std::env::temp_dir().join(format!("pile-output-doc-{}", std::process::id()));
//! let path = dir.join("out.txt");
//! let mut file = pile::output::AtomicFile::create(&path, &[]).unwrap();
//! file.write_all(b"complete").unwrap();
//! assert!(!path.exists(), "nothing at the path until the file is complete");
//! file.commit().unwrap();
//! assert_eq!(std::fs::read_to_string(&path).unwrap(), "complete");
//! ```

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// Why an output could not be written.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum OutputError {
    /// The output would replace a file the run reads.
    #[error("{}: refusing to write over {}, an input of this run", path.display(), input.display())]
    #[diagnostic(code(pile::output::is_input), help("write the output somewhere else"))]
    IsInput {
        /// The output path.
        path: PathBuf,
        /// The input it names.
        input: PathBuf,
    },
    /// A directory on the way to the output is a file.
    #[error("{}: cannot create its directory: {} is a file", path.display(), blocker.display())]
    #[diagnostic(code(pile::output::parent_is_file))]
    ParentIsFile {
        /// The output path.
        path: PathBuf,
        /// The file in the way.
        blocker: PathBuf,
    },
    /// The output path is a directory.
    #[error("{}: is a directory; give a file name", path.display())]
    #[diagnostic(code(pile::output::is_directory))]
    IsDirectory {
        /// The output path.
        path: PathBuf,
    },
    /// Creating, writing or renaming failed.
    #[error("{}: {source}", path.display())]
    #[diagnostic(code(pile::output::io))]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: io::Error,
    },
}

/// Refuses `path` if it is one of `inputs` (the same file, however named), if it is a
/// directory, or if a file stands where one of its parent directories should be.
pub fn check_target(path: &Path, inputs: &[&Path]) -> Result<(), OutputError> {
    if path.is_dir() {
        return Err(OutputError::IsDirectory {
            path: path.to_path_buf(),
        });
    }
    if let Ok(target) = path.canonicalize() {
        for input in inputs {
            if input.canonicalize().is_ok_and(|i| i == target) {
                return Err(OutputError::IsInput {
                    path: path.to_path_buf(),
                    input: input.to_path_buf(),
                });
            }
        }
    }
    let mut dir = path.parent();
    while let Some(d) = dir {
        if !d.as_os_str().is_empty() && d.exists() && !d.is_dir() {
            return Err(OutputError::ParentIsFile {
                path: path.to_path_buf(),
                blocker: d.to_path_buf(),
            });
        }
        dir = d.parent();
    }
    Ok(())
}

/// A file being written: a temporary file beside `path`, renamed to `path` by
/// [`AtomicFile::commit`] and removed if dropped before.
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    out: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Checks `path` against `inputs` (see [`check_target`]), creates its directory and
    /// opens the temporary file.
    pub fn create(path: &Path, inputs: &[&Path]) -> Result<AtomicFile, OutputError> {
        check_target(path, inputs)?;
        let io = |p: &Path| {
            let p = p.to_path_buf();
            move |source| OutputError::Io { path: p, source }
        };
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&dir).map_err(io(&dir))?;
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "output".into());
        let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
        let file = File::create(&tmp).map_err(io(&tmp))?;
        Ok(AtomicFile {
            path: path.to_path_buf(),
            tmp,
            out: Some(BufWriter::new(file)),
        })
    }

    /// The path the file will have.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Flushes the file and renames it over `path`.
    pub fn commit(mut self) -> Result<(), OutputError> {
        let io = |p: &Path| {
            let p = p.to_path_buf();
            move |source| OutputError::Io { path: p, source }
        };
        if let Some(out) = self.out.take() {
            let file = out.into_inner().map_err(|e| OutputError::Io {
                path: self.tmp.clone(),
                source: e.into_error(),
            })?;
            file.sync_all().map_err(io(&self.tmp))?;
        }
        std::fs::rename(&self.tmp, &self.path).map_err(io(&self.path))
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match &mut self.out {
            Some(out) => out.write(buf),
            None => Err(io::Error::other("already committed")),
        }
    }
    fn flush(&mut self) -> io::Result<()> {
        match &mut self.out {
            Some(out) => out.flush(),
            None => Ok(()),
        }
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.out.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Writes `bytes` to `path` atomically (see [`AtomicFile`]), refusing to replace `inputs`.
pub fn write_atomic(path: &Path, bytes: &[u8], inputs: &[&Path]) -> Result<(), OutputError> {
    let mut file = AtomicFile::create(path, inputs)?;
    file.write_all(bytes).map_err(|source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    file.commit()
}

/// Writes `image` to `path` as a PNG, atomically (see [`AtomicFile`]): an interrupted run
/// leaves the previous picture or none, never half of one.
pub fn save_png(path: &Path, image: &image::RgbImage, inputs: &[&Path]) -> Result<(), OutputError> {
    let mut bytes = Vec::new();
    image
        .write_to(&mut io::Cursor::new(&mut bytes), image::ImageFormat::Png)
        .map_err(|e| OutputError::Io {
            path: path.to_path_buf(),
            source: io::Error::other(e),
        })?;
    write_atomic(path, &bytes, inputs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("pile-output-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn an_output_never_replaces_an_input() {
        let d = dir("input");
        let input = d.join("s.pile");
        std::fs::write(&input, "strategy").unwrap();
        let same = d.join(".").join("s.pile");
        let e = write_atomic(&same, b"trace", &[&input]).unwrap_err();
        assert!(matches!(e, OutputError::IsInput { .. }), "{e}");
        assert_eq!(std::fs::read_to_string(&input).unwrap(), "strategy");
    }

    #[test]
    fn a_parent_that_is_a_file_is_named() {
        let d = dir("parent");
        std::fs::write(d.join("file"), "x").unwrap();
        let e = AtomicFile::create(&d.join("file/sub/t.jsonl"), &[])
            .err()
            .unwrap();
        assert!(e.to_string().contains("is a file"), "{e}");
    }

    #[test]
    fn an_abandoned_file_leaves_the_old_one() {
        let d = dir("abandon");
        let path = d.join("old.jsonl");
        std::fs::write(&path, "old").unwrap();
        let mut file = AtomicFile::create(&path, &[]).unwrap();
        file.write_all(b"new").unwrap();
        drop(file);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
        assert_eq!(
            std::fs::read_dir(&d).unwrap().count(),
            1,
            "no temporary file left"
        );
    }

    #[test]
    fn a_picture_is_written_whole_and_never_over_an_input() {
        let d = dir("png");
        let path = d.join("cycle_001.png");
        let mut picture = image::RgbImage::new(4, 3);
        picture.put_pixel(1, 2, image::Rgb([200, 10, 30]));
        save_png(&path, &picture, &[]).unwrap();
        let back = image::open(&path).unwrap().to_rgb8();
        assert_eq!(back, picture);
        assert_eq!(
            std::fs::read_dir(&d).unwrap().count(),
            1,
            "no temporary file"
        );
        let e = save_png(&path, &picture, &[&path]).unwrap_err();
        assert!(matches!(e, OutputError::IsInput { .. }), "{e}");
    }
}
