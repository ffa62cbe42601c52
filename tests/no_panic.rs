//! No input panics: rlmp runs every deck of the repository (each `*.in` or `in.*` below
//! `tests/decks/`, the decks of both manifests with their command-line arguments, and the
//! included or unlisted ones on their own) with `RUST_BACKTRACE=0`, and no run may
//! print `panicked` or die of a signal. Exit status and output are not checked here
//! (the reference tests do that). `NOPANIC_EXE=path` runs another rlmp binary instead
//! (e.g. an older build, to see the test fail).

mod common;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Every `*.in` or `in.*` file (LAMMPS's example naming) below `dir`, as paths relative to `root`, sorted.
fn decks_below(root: &Path, dir: &Path, out: &mut Vec<String>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            decks_below(root, &p, out);
        } else if p.extension().is_some_and(|x| x == "in")
            || p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with("in."))
        {
            if let Ok(rel) = p.strip_prefix(root) {
                out.push(rel.to_string_lossy().replace('\\', "/"));
            }
        }
    }
}

/// Copy the tree `from` into `to`.
fn copy_tree(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap_or_else(|e| panic!("{}: {e}", to.display()));
    for e in fs::read_dir(from)
        .unwrap_or_else(|e| panic!("{}: {e}", from.display()))
        .flatten()
    {
        let (src, dst) = (e.path(), to.join(e.file_name()));
        if src.is_dir() {
            copy_tree(&src, &dst);
        } else {
            fs::copy(&src, &dst).unwrap_or_else(|e| panic!("{}: {e}", src.display()));
        }
    }
}

/// Run `rlmp -in <deck> [args]` from a private copy of `tests/decks/` (deck paths are
/// relative to it); returns a problem description, or None when the run is clean.
fn run_one(deck: &str, args: &[String]) -> Option<String> {
    let scratch = common::Scratch::new(&format!("nopanic-{deck}"));
    let inputs = common::repo_root().join("tests/decks");
    let dir: PathBuf = scratch.path.join("inputs");
    copy_tree(&inputs, &dir);
    let out = fs::File::create(scratch.path.join("stdout")).expect("stdout file");
    let err = fs::File::create(scratch.path.join("stderr")).expect("stderr file");
    let mut child = Command::new(
        std::env::var_os("NOPANIC_EXE")
            .map(PathBuf::from)
            .unwrap_or_else(common::rlmp_exe),
    )
    .arg("-in")
    .arg(deck)
    .args(args)
    .current_dir(&dir)
    .env("RUST_BACKTRACE", "0")
    .stdin(Stdio::null())
    .stdout(out)
    .stderr(err)
    .spawn()
    .unwrap_or_else(|e| panic!("cannot start rlmp: {e}"));
    let start = Instant::now();
    let status = loop {
        match child.try_wait() {
            Ok(Some(s)) => break Some(s),
            Ok(None) if start.elapsed() > Duration::from_secs(common::DECK_TIMEOUT_S) => {
                let _ = child.kill();
                let _ = child.wait();
                break None;
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(10)),
            Err(e) => panic!("waiting for rlmp: {e}"),
        }
    };
    let read = |f: &str| {
        String::from_utf8_lossy(&fs::read(scratch.path.join(f)).unwrap_or_default()).into_owned()
    };
    let screen = format!("{}{}", read("stdout"), read("stderr"));
    let tail: String = {
        let lines: Vec<&str> = screen.lines().collect();
        lines[lines.len().saturating_sub(8)..].join("\n")
    };
    match status {
        None => Some(format!(
            "{deck}: no exit after {} s",
            common::DECK_TIMEOUT_S
        )),
        Some(_) if screen.contains("panicked") => Some(format!("{deck}: panicked\n{tail}")),
        Some(s) if s.code().is_none() => Some(format!("{deck}: killed by a signal ({s})\n{tail}")),
        Some(_) => None,
    }
}

#[test]
fn no_deck_panics() {
    let root = common::repo_root().join("tests/decks");
    let mut all = Vec::new();
    decks_below(&root, &root, &mut all);
    all.sort();
    let mut listed = common::manifest();
    listed.extend(
        common::parse_manifest(
            &fs::read_to_string(root.join("sph/MANIFEST")).expect("tests/decks/sph/MANIFEST"),
        )
        .expect("tests/decks/sph/MANIFEST"),
    );
    // every listed deck is a file below tests/decks/, so the walk covers both manifests
    for d in &listed {
        assert!(
            all.contains(&d.path),
            "manifest deck {} is not below tests/decks/",
            d.path
        );
    }
    let jobs: Vec<(String, Vec<String>)> = all
        .iter()
        .map(|p| {
            let args = listed.iter().find(|d| &d.path == p).map(|d| d.args.clone());
            (p.clone(), args.unwrap_or_default())
        })
        .collect();
    let next = AtomicUsize::new(0);
    let problems = Mutex::new(Vec::new());
    let threads = std::thread::available_parallelism()
        .map_or(2, |n| n.get())
        .min(8);
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                let Some((deck, args)) = jobs.get(k) else {
                    break;
                };
                if let Some(p) = run_one(deck, args) {
                    problems.lock().unwrap().push(p);
                }
            });
        }
    });
    let problems = problems.into_inner().unwrap();
    assert!(
        problems.is_empty(),
        "{} of {} decks failed:\n{}",
        problems.len(),
        jobs.len(),
        problems.join("\n\n")
    );
}
