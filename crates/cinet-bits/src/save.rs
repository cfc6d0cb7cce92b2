//! The one way the project writes a file: into a temporary file beside the
//! target, flushed to disk (fsync), then renamed over the target, and the
//! directory synced. A reader, a crash, `kill -9` or a full disk therefore
//! leaves either the old file or the new one, never a part of either.

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// Writes `path` atomically with what `write` puts into the writer it is
/// given: the bytes go to a temporary file in the same directory (named
/// `.NAME.tmp-PID`), which is synced and then renamed over `path`; on any
/// error the temporary file is removed and `path` is left as it was.
///
/// A symbolic link is followed (the file it names is replaced, not the
/// link). A target that exists and is not a regular file (a device such as
/// `/dev/null`, a pipe) cannot be renamed over and is written directly.
///
/// # Errors
/// The first I/O error: of `write`, of the disk (full, read-only), of the rename.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    let path = resolve_link(path)?;
    if let Ok(meta) = fs::metadata(&path) {
        if !meta.is_file() {
            let mut w = BufWriter::new(OpenOptions::new().write(true).open(&path)?);
            write(&mut w)?;
            return w.flush();
        }
    }
    let tmp = temp_path(&path)?;
    remove_stale_temps(&path);
    let result = (|| {
        let file = OpenOptions::new().write(true).create(true).truncate(true).open(&tmp)?;
        let mut w = BufWriter::with_capacity(1 << 16, file);
        write(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        fs::rename(&tmp, &path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result?;
    sync_dir(&path);
    Ok(())
}

/// [`write_atomic`] of a byte string.
///
/// # Errors
/// As [`write_atomic`].
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_atomic(path, |w| w.write_all(bytes))
}

/// Checks, before any work starts, that [`write_atomic`] can write `path`:
/// its directory exists and takes a new file (a temporary one is made and
/// removed), and `path` is not a directory. Nothing is left behind.
///
/// # Errors
/// The I/O error that the save would meet, as [`io::ErrorKind::NotFound`]
/// for a missing directory or `PermissionDenied` for a read-only one;
/// `InvalidInput` for a device or pipe (`/dev/full` would take the whole
/// run and fail at the end), which [`write_atomic`] could only write in place.
pub fn check_writable(path: &Path) -> io::Result<()> {
    let path = resolve_link(path)?;
    if let Ok(meta) = fs::metadata(&path) {
        if meta.is_dir() {
            return Err(io::Error::other("is a directory"));
        }
        if !meta.is_file() {
            let why = "not a regular file (a save replaces the file whole, which a device or pipe cannot be)";
            return Err(io::Error::new(io::ErrorKind::InvalidInput, why));
        }
    }
    let tmp = temp_path(&path)?;
    OpenOptions::new().write(true).create_new(true).open(&tmp).map(drop)?;
    fs::remove_file(&tmp)
}

/// The temporary file beside `path`.
fn temp_path(path: &Path) -> io::Result<PathBuf> {
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "not a file name"))?;
    let mut tmp = std::ffi::OsString::from(".");
    tmp.push(name);
    tmp.push(format!(".tmp-{}", std::process::id()));
    Ok(path.with_file_name(tmp))
}

/// Removes the temporary files that saves of `path` killed mid-way (by
/// `kill -9` or a crash) left: those whose process no longer exists.
/// Linux only (it asks `/proc`); elsewhere they stay, harmless.
fn remove_stale_temps(path: &Path) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let (Some(dir), Some(name)) = (path.parent(), path.file_name()) else { return };
    let dir = if dir.as_os_str().is_empty() { Path::new(".") } else { dir };
    let prefix = format!(".{}.tmp-", name.to_string_lossy());
    let Ok(entries) = fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let file = e.file_name();
        let pid =
            file.to_str().and_then(|f| f.strip_prefix(&prefix)).and_then(|p| p.parse::<u32>().ok());
        if let Some(pid) = pid {
            if pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists() {
                let _ = fs::remove_file(e.path());
            }
        }
    }
}

/// `path`, or the file a symbolic link at `path` points to.
fn resolve_link(path: &Path) -> io::Result<PathBuf> {
    match fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => match fs::canonicalize(path) {
            Ok(p) => Ok(p),
            // A dangling link: the file it names does not exist yet.
            Err(_) => {
                let target = fs::read_link(path)?;
                Ok(path.parent().unwrap_or(Path::new("")).join(target))
            }
        },
        _ => Ok(path.to_path_buf()),
    }
}

/// Syncs the directory holding `path`, so the rename itself survives a crash.
/// Best effort: not every file system lets a directory be opened.
fn sync_dir(path: &Path) {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh directory for one test, removed when the test ends.
    struct Scratch(PathBuf);

    impl std::ops::Deref for Scratch {
        type Target = Path;
        fn deref(&self) -> &Path {
            &self.0
        }
    }

    impl Drop for Scratch {
        fn drop(&mut self) {
            let _ = fs::remove_dir_all(&self.0);
        }
    }

    fn dir(name: &str) -> Scratch {
        let d = std::env::temp_dir().join(format!("cinet-bits-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        Scratch(d)
    }

    #[test]
    fn replaces_the_file_whole() {
        let d = dir("whole");
        let p = d.join("m.json");
        write_bytes_atomic(&p, b"old").unwrap();
        write_bytes_atomic(&p, b"new content").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"new content");
        assert_eq!(fs::read_dir(&*d).unwrap().count(), 1, "no temporary file is left");
    }

    #[test]
    fn a_failed_write_leaves_the_old_file() {
        let d = dir("fail");
        let p = d.join("m.json");
        write_bytes_atomic(&p, b"old").unwrap();
        let e = write_atomic(&p, |w| {
            w.write_all(b"half")?;
            Err(io::Error::other("disk full"))
        });
        assert!(e.is_err());
        assert_eq!(fs::read(&p).unwrap(), b"old");
        assert_eq!(fs::read_dir(&*d).unwrap().count(), 1, "the temporary file is removed");
    }

    #[test]
    fn a_killed_save_leaves_no_temporary_file_behind_the_next() {
        let d = dir("stale");
        let p = d.join("m.json");
        // A pid above the kernel's limit (2^22) belongs to no process.
        fs::write(d.join(".m.json.tmp-4194305"), b"half").unwrap();
        fs::write(d.join(".other.json.tmp-4194305"), b"not ours").unwrap();
        write_bytes_atomic(&p, b"new").unwrap();
        let mut left: Vec<String> = fs::read_dir(&*d)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        left.sort();
        assert_eq!(left, [".other.json.tmp-4194305", "m.json"]);
    }

    #[test]
    fn checks_the_directory_up_front() {
        let d = dir("check");
        assert!(check_writable(&d.join("m.json")).is_ok());
        assert_eq!(fs::read_dir(&*d).unwrap().count(), 0);
        let missing = check_writable(&d.join("no/such/m.json")).unwrap_err();
        assert_eq!(missing.kind(), io::ErrorKind::NotFound);
        assert!(check_writable(&d).is_err(), "a directory is no output file");
        assert!(check_writable(Path::new("/dev/full")).is_err(), "nor is a device");
    }

    #[test]
    fn follows_a_link() {
        let d = dir("link");
        let real = d.join("real.json");
        write_bytes_atomic(&real, b"old").unwrap();
        std::os::unix::fs::symlink(&real, d.join("link.json")).unwrap();
        write_bytes_atomic(&d.join("link.json"), b"new").unwrap();
        assert_eq!(fs::read(&real).unwrap(), b"new");
        assert!(fs::symlink_metadata(d.join("link.json")).unwrap().file_type().is_symlink());
    }
}
