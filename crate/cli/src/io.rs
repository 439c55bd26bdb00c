//! Files in and out, shared by every subcommand: reading an input file,
//! mapping a core error to a [`Failure`] naming the file it concerns, and
//! writing outputs atomically (a staging folder inside the target folder,
//! each file renamed into place at the end). Depends on `args` (the flag
//! names of settings) and [`Failure`] only.

use crate::failure::Failure;
use std::fs;
use std::path::{Path, PathBuf};

pub(crate) fn read_file(path: &Path, what: &str) -> Result<Vec<u8>, Failure> {
    fs::read(path).map_err(|e| {
        Failure::input(format!(
            "{}: cannot read the {what} ({e}); check the path",
            path.display()
        ))
    })
}

/// Maps a core error to a failure naming the file it concerns.
pub(crate) fn core_failure(e: swathplan_core::Error, dem: &Path, roi: Option<&Path>) -> Failure {
    let roi = roi.map(|r| r.display().to_string());
    let msg = match e.config_error() {
        Some(c) => crate::args::config_message(c),
        None => e.located(&dem.display().to_string(), roi.as_deref()),
    };
    if e.is_cancelled() {
        Failure {
            code: 130,
            message: msg,
        }
    } else if e.is_user_error() {
        Failure::input(msg)
    } else {
        Failure::internal(msg)
    }
}

/// Where a file's bytes go while it is being written: a real file, or in
/// tests a writer that runs out of space.
pub(crate) trait Sink: std::io::Write {
    /// Flushes the bytes to stable storage.
    fn sync(&mut self) -> std::io::Result<()>;
}

impl Sink for fs::File {
    fn sync(&mut self) -> std::io::Result<()> {
        self.sync_all()
    }
}

type Opener<'a> = &'a dyn Fn(&Path) -> std::io::Result<Box<dyn Sink>>;

/// Prefix of the hidden staging folder a run writes its files into.
const STAGING: &str = ".swathplan-partial-";

/// Writes each file completely or not at all: all of them go into a hidden
/// staging folder inside `dir` (`.swathplan-partial-<pid>`), are synced,
/// and only when every write succeeded are renamed into place one by one
/// (a rename within a file system is atomic). A run killed at any moment
/// therefore leaves every output name either at its previous content or at
/// the new one, never half-written; the staging folder it leaves behind is
/// removed by the next run into the same folder.
pub fn write_atomic(dir: &Path, files: &[(String, Vec<u8>)]) -> Result<Vec<PathBuf>, Failure> {
    write_atomic_with(dir, files, &|p| Ok(Box::new(fs::File::create(p)?)))
}

pub(crate) fn write_atomic_with(
    dir: &Path,
    files: &[(String, Vec<u8>)],
    open: Opener,
) -> Result<Vec<PathBuf>, Failure> {
    fs::create_dir_all(dir).map_err(|e| {
        Failure::input(format!(
            "{}: cannot create the output folder ({e}); choose a writable --out",
            dir.display()
        ))
    })?;
    remove_stale_staging(dir);
    let staging = dir.join(format!("{STAGING}{}", std::process::id()));
    let fail = |what: String| {
        let _ = fs::remove_dir_all(&staging);
        Failure::input(what)
    };
    fs::create_dir(&staging).map_err(|e| {
        fail(format!(
            "{}: cannot write into the output folder ({e}); choose a writable --out",
            dir.display()
        ))
    })?;
    // Test hook: a pause after each file staged and each rename, so a test
    // can kill the process in the middle of writing (tests/cli.rs).
    let pause = std::env::var("SWATHPLAN_TEST_WRITE_PAUSE_MS")
        .ok()
        .and_then(|v| v.parse().ok())
        .map(std::time::Duration::from_millis);
    let pause = || {
        if let Some(d) = pause {
            std::thread::sleep(d);
        }
    };
    for (name, bytes) in files {
        pause();
        let res = (|| -> std::io::Result<()> {
            // Files of a sortie go into folders (vessel1/sortie01/…).
            if let Some(parent) = staging.join(name).parent() {
                fs::create_dir_all(parent)?;
            }
            let mut f = open(&staging.join(name))?;
            f.write_all(bytes)?;
            f.sync()
        })();
        if let Err(e) = res {
            return Err(fail(format!(
                "{}: cannot write {name} ({e}); choose a writable --out with free space",
                dir.display()
            )));
        }
    }
    let mut done = Vec::new();
    for (name, _) in files {
        pause();
        let dst = dir.join(name);
        if let Some(parent) = dst.parent() {
            let _ = fs::create_dir_all(parent);
        }
        if let Err(e) = fs::rename(staging.join(name), &dst) {
            return Err(fail(format!(
                "{}: cannot move {name} into place ({e}); choose a writable --out",
                dir.display()
            )));
        }
        done.push(dst);
    }
    // Empty now but for the sorties' folders.
    let _ = fs::remove_dir_all(&staging);
    // The renames are durable once the folder itself is synced.
    if let Ok(d) = fs::File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(done)
}

/// Removes staging folders left by runs that were killed (their process is
/// gone). Best effort: a folder that cannot be removed is left alone.
fn remove_stale_staging(dir: &Path) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(pid) = name.to_str().and_then(|n| n.strip_prefix(STAGING)) else {
            continue;
        };
        let alive = Path::new("/proc").join(pid).exists();
        if !alive && Path::new("/proc/self").exists() {
            let _ = fs::remove_dir_all(e.path());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Arc;

    /// A file on a "disk" with `room` bytes left in all.
    struct Limited {
        file: fs::File,
        room: Arc<AtomicUsize>,
    }

    impl Write for Limited {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            let left = self.room.load(Ordering::SeqCst);
            if left == 0 {
                return Err(std::io::Error::from_raw_os_error(28)); // ENOSPC
            }
            let n = buf.len().min(left);
            self.room.fetch_sub(n, Ordering::SeqCst);
            self.file.write(&buf[..n])
        }
        fn flush(&mut self) -> std::io::Result<()> {
            self.file.flush()
        }
    }

    impl Sink for Limited {
        fn sync(&mut self) -> std::io::Result<()> {
            self.file.sync_all()
        }
    }

    fn files() -> Vec<(String, Vec<u8>)> {
        vec![
            ("a.txt".into(), vec![b'a'; 1000]),
            ("b.txt".into(), vec![b'b'; 1000]),
        ]
    }

    #[test]
    fn a_full_disk_leaves_the_previous_files_and_no_partial_one() {
        let t = tempfile::tempdir().unwrap();
        let old = vec![
            ("a.txt".into(), b"old a".to_vec()),
            ("b.txt".into(), b"old b".to_vec()),
        ];
        write_atomic(t.path(), &old).unwrap();
        let room = Arc::new(AtomicUsize::new(1500));
        let r = room.clone();
        let open = move |p: &Path| -> std::io::Result<Box<dyn Sink>> {
            Ok(Box::new(Limited {
                file: fs::File::create(p)?,
                room: r.clone(),
            }))
        };
        let e = write_atomic_with(t.path(), &files(), &open).unwrap_err();
        assert_eq!(e.code, 2);
        assert!(e.message.contains("cannot write b.txt"), "{}", e.message);
        assert!(e.message.contains("os error 28"), "{}", e.message);
        assert!(e.message.contains("free space"), "{}", e.message);
        let mut names: Vec<String> = fs::read_dir(t.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(names, ["a.txt", "b.txt"]);
        assert_eq!(fs::read(t.path().join("a.txt")).unwrap(), b"old a");
        assert_eq!(fs::read(t.path().join("b.txt")).unwrap(), b"old b");
        // With room enough the same writer succeeds.
        room.store(10_000, Ordering::SeqCst);
        write_atomic_with(t.path(), &files(), &open).unwrap();
        assert_eq!(fs::read(t.path().join("b.txt")).unwrap(), vec![b'b'; 1000]);
    }

    #[test]
    fn staging_left_by_a_killed_run_is_removed() {
        let t = tempfile::tempdir().unwrap();
        // No process has pid 0 in /proc.
        let stale = t.path().join(format!("{STAGING}0"));
        fs::create_dir(&stale).unwrap();
        fs::write(stale.join("plan.geojson"), b"{\"type\":").unwrap();
        write_atomic(t.path(), &files()).unwrap();
        assert!(!stale.exists());
        let live = t.path().join(format!("{STAGING}1")); // pid 1 is alive
        fs::create_dir(&live).unwrap();
        write_atomic(t.path(), &files()).unwrap();
        assert!(live.exists(), "a live run's staging folder must be kept");
    }
}
