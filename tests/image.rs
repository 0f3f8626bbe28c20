//! The atomic write of `image::atomic`, which every output file goes through: the target is
//! written whole or not at all, and no temporary file is left behind, whatever fails.

use std::io::Write;
use std::path::Path;

use repose::image::{write_atomic, AtomicFile};

mod common;
use common::files::dir_names;

#[test]
fn a_write_replaces_the_file_whole_and_leaves_no_temporary() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("result.json");
    write_atomic(&path, b"first").unwrap();
    write_atomic(&path, b"second, longer").unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"second, longer");
    assert_eq!(dir_names(dir.path()), ["result.json"]);
}

#[test]
fn an_uncommitted_file_leaves_nothing_and_two_writers_do_not_share_a_temporary() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("trace.csv");
    {
        let mut f = AtomicFile::create(&path).unwrap();
        writeln!(f, "half a trace").unwrap();
        assert_eq!(dir_names(dir.path()).len(), 1);
    }
    assert!(dir_names(dir.path()).is_empty());
    let mut a = AtomicFile::create(&path).unwrap();
    let mut b = AtomicFile::create(&path).unwrap();
    assert_eq!(dir_names(dir.path()).len(), 2);
    a.write_all(b"a").unwrap();
    b.write_all(b"b").unwrap();
    a.commit().unwrap();
    b.commit().unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"b");
    assert_eq!(dir_names(dir.path()), ["trace.csv"]);
}

#[test]
fn a_failed_write_names_the_path_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("no-such-dir").join("x.png");
    let e = write_atomic(&path, b"x").unwrap_err().to_string();
    // The target is named, not the temporary file, with the step and the cause.
    let want = format!(
        "cannot write {} (creating its temporary file): No such file or directory",
        path.display()
    );
    assert!(e.starts_with(&want), "{e}");
    assert!(dir_names(dir.path()).is_empty());
    let e = write_atomic(Path::new("/"), b"x").unwrap_err().to_string();
    assert!(e.contains("no file name"), "{e}");
}

#[test]
fn temporaries_of_killed_writers_are_removed_and_live_ones_kept() {
    // A SIGKILL mid-write leaves `.<name>.<pid>.<n>.tmp`; the next run in the folder removes
    // it (a resumed sweep found one from its killed run, tests/sweep.rs).
    let dir = tempfile::tempdir().unwrap();
    let dead = dir.path().join(".checkpoint_fill.json.999999999.3.tmp");
    let mine = dir
        .path()
        .join(format!(".result.json.{}.0.tmp", std::process::id()));
    let other = dir.path().join(".notes.tmp");
    for p in [&dead, &mine, &other] {
        std::fs::write(p, b"x").unwrap();
    }
    let n = repose::image::atomic::remove_stale_temporaries(dir.path()).unwrap();
    assert_eq!(n, 1);
    assert!(!dead.exists() && mine.exists() && other.exists());
}
