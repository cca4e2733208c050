//! What a verb may write, checked before it runs: no output may be one of its inputs or
//! another of its outputs, nor a device, FIFO or directory; an existing output or a leftover
//! `NAME.part` is never replaced without `--force`. Shared by every verb.
//!
//! Two paths are the same file when their device and inode agree (hard links, symlinks) or
//! their canonical paths do; a path that does not exist yet is resolved through its parent
//! directory, so `./x` and `dir/../x` (or a symlinked directory) are caught too.

use std::os::unix::fs::{FileTypeExt, MetadataExt};
use std::path::{Component, Path, PathBuf};

/// One file a verb writes.
pub struct Output {
    /// The final name.
    pub path: PathBuf,
    /// How the user named it (`--out`, `--csv`, `the checkpoint`), for messages.
    pub role: String,
    /// The temporary name it is written under until complete, if any.
    pub partial: Option<PathBuf>,
}

impl Output {
    /// An output written under `PATH.part` until complete (MCAP, CSV, JSON).
    pub fn staged(path: &Path, role: &str) -> Self {
        Self {
            path: path.to_path_buf(),
            role: role.to_string(),
            partial: Some(record::file::McapFile::partial_path(path)),
        }
    }
}

/// Where a path lands: its device and inode when it exists, and its canonical form (through
/// the parent directory when it does not exist yet).
#[derive(Debug, PartialEq)]
struct Place {
    inode: Option<(u64, u64)>,
    canonical: PathBuf,
}

fn place(path: &Path) -> Place {
    let inode = std::fs::metadata(path).ok().map(|m| (m.dev(), m.ino()));
    let canonical = std::fs::canonicalize(path).unwrap_or_else(|_| {
        let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
        let lexical = normalise(&absolute);
        match (lexical.parent(), lexical.file_name()) {
            (Some(dir), Some(name)) => std::fs::canonicalize(dir)
                .map(|d| d.join(name))
                .unwrap_or(lexical.clone()),
            _ => lexical,
        }
    });
    Place { inode, canonical }
}

/// `a/./b/../c` → `a/c` (only for paths that do not exist, where the OS cannot resolve them).
fn normalise(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

fn same(a: &Place, b: &Place) -> bool {
    a.canonical == b.canonical || (a.inode.is_some() && a.inode == b.inode)
}

/// What kind of thing other than a regular file is at `path`, if any.
fn not_regular(path: &Path) -> Option<&'static str> {
    let t = std::fs::metadata(path).ok()?.file_type();
    if t.is_file() {
        None
    } else if t.is_dir() {
        Some("a directory")
    } else if t.is_fifo() {
        Some("a FIFO")
    } else if t.is_char_device() || t.is_block_device() {
        Some("a device")
    } else if t.is_socket() {
        Some("a socket")
    } else {
        Some("not a regular file")
    }
}

/// The message for a `NAME.part` found before a run: what it is, how to recover it, how to
/// discard it.
fn leftover(partial: &Path, role: &str) -> String {
    let p = partial.display();
    if record::file::McapFile::is_held(partial) {
        return format!(
            "{p} (the temporary file of {role}) is being written by another run now; choose another name, or wait for that run to finish"
        );
    }
    format!(
        "{p} (the temporary file of {role}) already exists: another run may be writing it, or a run that was killed left it. It is kept. Recover it: `somersault inspect {p}` shows what it holds (`analyze` reads it as it is), and `somersault resume NAME.ckpt --out OTHER.mcap` continues from a checkpoint if the run wrote one. To discard it deliberately, run again with --force"
    )
}

/// Checks `outputs` against `inputs` and each other before anything runs. With `force`, an
/// existing final output may be replaced and a leftover `.part` no run holds is deleted;
/// without it both are refused. Same-file, special-file and held-`.part` refusals hold
/// whatever `force` says.
pub fn check(inputs: &[&Path], outputs: &[Output], force: bool) -> Result<(), String> {
    let ins: Vec<(&Path, Place)> = inputs.iter().map(|p| (*p, place(p))).collect();
    let mut seen: Vec<(PathBuf, String, Place)> = Vec::new();
    // `-` is stdout, not a file (the verbs that allow it have refused it for binary outputs)
    let outputs: Vec<&Output> = outputs
        .iter()
        .filter(|o| !crate::text_out::is_dash(&o.path))
        .collect();
    for out in &outputs {
        let names = std::iter::once(&out.path).chain(out.partial.as_ref());
        for name in names {
            let here = place(name);
            for (input, there) in &ins {
                if same(&here, there) {
                    return Err(format!(
                        "{} ({}) is the input {}: refusing to overwrite what this command reads",
                        name.display(),
                        out.role,
                        input.display()
                    ));
                }
            }
            for (other, role, there) in &seen {
                if same(&here, there) {
                    return Err(format!(
                        "{} ({}) and {} ({}) are the same file: give each output its own name",
                        name.display(),
                        out.role,
                        other.display(),
                        role
                    ));
                }
            }
            seen.push((name.clone(), out.role.clone(), here));
        }
        if let Some(kind) = not_regular(&out.path) {
            return Err(format!(
                "{} ({}) is {kind}: only regular files are written; name a file",
                out.path.display(),
                out.role
            ));
        }
        if let Some(partial) = &out.partial
            && std::fs::symlink_metadata(partial).is_ok()
        {
            if !force || record::file::McapFile::is_held(partial) {
                return Err(leftover(partial, &out.role));
            }
            if let Some(kind) = not_regular(partial) {
                return Err(format!(
                    "{} is {kind}: not deleted, even with --force",
                    partial.display()
                ));
            }
        }
        if !force && std::fs::symlink_metadata(&out.path).is_ok() {
            return Err(format!(
                "{} ({}) already exists: it is not overwritten; choose another name, or run again with --force to replace it",
                out.path.display(),
                out.role
            ));
        }
    }
    // only now, with every check passed: discard the leftovers --force asked to discard
    for partial in outputs.iter().filter_map(|o| o.partial.as_ref()) {
        if force && std::fs::symlink_metadata(partial).is_ok() {
            std::fs::remove_file(partial)
                .map_err(|e| format!("{}: cannot delete (--force): {e}", partial.display()))?;
            crate::console::note(&format!("note: --force: deleted {}", partial.display()));
        }
    }
    Ok(())
}

/// What `run` and `micelle run` share before their first step: checks their outputs (`planned`,
/// plus `--log` and the checkpoint written next to the trajectory) against the input, probes
/// the checkpoint's temporary name, and creates the log.
pub fn prepare_run(
    input: &Path,
    mut planned: Vec<Output>,
    log: Option<&Path>,
    checkpoint: Option<&Path>,
    force: bool,
) -> Result<Option<crate::staged::Staged>, String> {
    planned.extend(log.map(|p| Output::staged(p, "--log")));
    planned.extend(checkpoint.map(|p| Output::staged(p, "the checkpoint OUT.ckpt")));
    check(&[input], &planned, force)?;
    if let Some(p) = checkpoint {
        crate::staged::probe(p)?;
    }
    log.map(crate::staged::Staged::create).transpose()
}
