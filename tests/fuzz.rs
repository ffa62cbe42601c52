//! Mutation fuzzing: rlmp never panics, aborts or hangs, whatever the input.
//!
//! Each case takes a deck of `tests/decks/MANIFEST` or `tests/decks/sph/MANIFEST` with the files
//! it reads, mutates the deck or one of its data files (byte changes, tokens replaced by
//! extreme numbers and special characters, lines deleted, duplicated, swapped or taken
//! from another deck, truncation), runs rlmp on it in a fresh scratch directory and
//! requires exit status 0, or 1 after an `ERROR` line (or any status when the deck
//! has a `quit`), within a wall limit, with no `panicked`, stack overflow, allocation
//! failure or signal. Cases are deterministic: case `k` of seed `s` is always the same
//! input.
//!
//! Long runs (see README, "Fuzzing"):
//!
//! ```sh
//! RLMP_FUZZ_CASES=100000 RLMP_FUZZ_SEED=7 cargo test --release --test fuzz -- --nocapture
//! ```
//!
//! Environment: `RLMP_FUZZ_CASES` (default 3000), `RLMP_FUZZ_SEED` (default 1),
//! `RLMP_FUZZ_JOBS` (parallel runs, default 2), `RLMP_FUZZ_TIMEOUT` (seconds per case,
//! default 10), `RLMP_FUZZ_CASE` (run only this case number). A failing case is kept in
//! `target/fuzz-failures/seed<S>-case<K>/` (its deck, files and output) with the command
//! that reproduces it.

mod common;
#[path = "common/sph.rs"]
mod sph;

use std::fs;
use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// A xorshift64* generator: small, deterministic, no crate.
struct Rng(u64);

impl Rng {
    fn new(seed: u64, case: u64) -> Rng {
        // splitmix the pair so that neighbouring cases are unrelated
        let mut z = seed
            .wrapping_mul(0x9e37_79b9_7f4a_7c15)
            .wrapping_add(case.wrapping_mul(0xbf58_476d_1ce4_e5b9))
            .wrapping_add(0x94d0_49bb_1331_11eb);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        Rng((z ^ (z >> 31)) | 1)
    }
    fn next(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    /// Uniform in `0..n` (`n > 0`).
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn pick<'a, T>(&mut self, v: &'a [T]) -> &'a T {
        &v[self.below(v.len())]
    }
}

/// Replacement tokens: extreme and degenerate numbers, special characters, words
/// that mean something to the input language.
const TOKENS: &[&str] = &[
    "0",
    "-1",
    "1",
    "2",
    "-0",
    "0.0",
    "1.5",
    "-2.5",
    "1e308",
    "-1e308",
    "1e-308",
    "1e309",
    "-1e309",
    "1e-400",
    "1e17",
    "1e7",
    "1e3",
    "nan",
    "NaN",
    "inf",
    "-inf",
    "Infinity",
    "2147483647",
    "2147483648",
    "-2147483649",
    "4294967296",
    "9223372036854775807",
    "9223372036854775808",
    "99999999999999999999",
    "0x10",
    "1e",
    "e5",
    ".",
    "-",
    "+",
    "*",
    "**",
    "2*",
    "*3",
    "&",
    "\"",
    "'",
    "\"\"\"",
    "$",
    "${",
    "${x}",
    "$x",
    "$(1/0)",
    "$(1e400)",
    "$((((",
    "v_undefined",
    "v_a[0]",
    "c_thermo_temp[99]",
    "c_thermo_press[7]",
    "f_nosuch",
    "#",
    "NULL",
    "none",
    "all",
    "yes",
    "no",
    "()",
    "(((",
    ")",
    "[",
    "]",
    "[1]",
    "\\",
    "\t",
    "\u{feff}",
    "\u{a0}",
    "é",
    "\u{201c}",
    "x",
    "y",
    "z",
    "box",
    "lattice",
    "p",
    "f",
    "s",
    "m",
    "bin",
    "nsq",
    "every",
    "units",
    "region",
    "1 1 1",
    "-1e308 1e308",
    "1e-30",
    "0 0 0",
];

/// Whole lines inserted at random places.
const LINES: &[&str] = &[
    "run 1",
    "run 0",
    "run -1",
    "run 4294967296",
    "variable v loop 4294967296",
    "variable z equal 1/0",
    "print \"$(sqrt(-1))\"",
    "print \"${undefined}\"",
    "clear",
    "quit",
    "quit 3",
    "atom_modify sort 0 0",
    "atom_modify sort 1 1e-9",
    "neighbor 0.0 bin",
    "neighbor 1e308 bin",
    "neigh_modify every 1 delay 0 check no",
    "comm_modify cutoff 1e308",
    "timestep 1e308",
    "timestep 0",
    "mass * 0",
    "mass * 1e308",
    "velocity all create 1e308 1",
    "velocity all set 1e308 1e308 1e308",
    "displace_atoms all move 1e17 0 0",
    "displace_atoms all move 1e308 0 0",
    "set group all x 1e17",
    "set group all x nan",
    "delete_atoms group all",
    "write_data fuzz_out.data",
    "write_dump all atom fuzz_out.dump",
    "thermo_style custom step temp pe press vol",
    "thermo 1",
    "dimension 2",
    "boundary s s s",
    "boundary f f f",
    "units si",
    "include fuzz_case.in",
    "label fuzzlabel",
    "next nosuch",
    "if \"1 > 0\" then \"print yes\"",
    "variable w string \"\"\"",
    "&",
];

struct Case {
    deck: String,
    needs: Vec<String>,
    args: Vec<String>,
}

fn corpus() -> Vec<Case> {
    let mut v: Vec<Case> = common::manifest()
        .into_iter()
        .chain(sph::manifest())
        .map(|d| Case {
            deck: d.path,
            needs: d.needs,
            args: d.args,
        })
        .collect();
    v.sort_by(|a, b| a.deck.cmp(&b.deck));
    v
}

fn env_num(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or(default)
}

/// The lines of `text` (kept with their terminators so truncation can cut inside one).
fn split_lines(text: &[u8]) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    let mut cur = Vec::new();
    for &b in text {
        cur.push(b);
        if b == b'\n' {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// Replace one whitespace-separated token of `line` with `tok`.
fn replace_token(rng: &mut Rng, line: &[u8], tok: &[u8]) -> Vec<u8> {
    let mut spans = Vec::new();
    let mut start = None;
    for (i, &b) in line.iter().enumerate() {
        let ws = b.is_ascii_whitespace();
        match (start, ws) {
            (None, false) => start = Some(i),
            (Some(s), true) => {
                spans.push((s, i));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        spans.push((s, line.len()));
    }
    if spans.is_empty() {
        let mut l = tok.to_vec();
        l.extend_from_slice(line);
        return l;
    }
    let (a, b) = *rng.pick(&spans);
    let mut l = line[..a].to_vec();
    l.extend_from_slice(tok);
    l.extend_from_slice(&line[b..]);
    l
}

/// One mutation of `text`; `other` is a different corpus file for cross-over.
fn mutate(rng: &mut Rng, text: &[u8], other: &[u8]) -> Vec<u8> {
    let mut lines = split_lines(text);
    if lines.is_empty() {
        lines.push(b"\n".to_vec());
    }
    let n = lines.len();
    match rng.below(10) {
        0..=3 => {
            // a token becomes an extreme value or a special word
            let k = rng.below(n);
            let tok = rng.pick(TOKENS).as_bytes();
            lines[k] = replace_token(rng, &lines[k], tok);
        }
        4 => {
            // a number scaled far up or down, or negated
            let k = rng.below(n);
            let l = String::from_utf8_lossy(&lines[k]).into_owned();
            let nums: Vec<&str> = l
                .split_whitespace()
                .filter(|w| w.parse::<f64>().is_ok())
                .collect();
            if let Some(&w) = nums.get(rng.below(nums.len().max(1))) {
                let v: f64 = w.parse().unwrap_or(0.0);
                // (not 1e3-1e12: valid but huge systems are slow in LAMMPS too)
                let f = *rng.pick(&[1e-6, -1.0, 0.0, 1e150, 1e300, 0.5]);
                let new = format!("{}", v * f);
                lines[k] = l.replacen(w, &new, 1).into_bytes();
            }
        }
        5 => {
            // a byte changed
            let k = rng.below(n);
            if !lines[k].is_empty() {
                let p = rng.below(lines[k].len());
                let b = *rng.pick(&[
                    b'(', b')', b'"', b'\'', b'$', b'{', b'}', b'&', b'#', b'*', b'-', b'0', b'9',
                    b'e', b' ', b'\t', b'\r', b'\n', 0u8, 0x7f, 0xff, 0xc3, b'[', b']', b'\\',
                ]);
                lines[k][p] = b;
            }
        }
        6 => {
            // a line deleted or duplicated
            let k = rng.below(n);
            if rng.below(2) == 0 {
                lines.remove(k);
            } else {
                let l = lines[k].clone();
                let at = rng.below(n + 1);
                lines.insert(at, l);
            }
        }
        7 => {
            // two lines swapped, or a line from another file
            let k = rng.below(n);
            if rng.below(2) == 0 {
                let j = rng.below(n);
                lines.swap(k, j);
            } else {
                let ol = split_lines(other);
                if !ol.is_empty() {
                    let l = ol[rng.below(ol.len())].clone();
                    lines.insert(k, l);
                }
            }
        }
        8 => {
            // a risky command inserted
            let k = rng.below(n + 1);
            let mut l = rng.pick(LINES).as_bytes().to_vec();
            l.push(b'\n');
            lines.insert(k, l);
        }
        _ => {
            // truncated
            let total: usize = lines.iter().map(|l| l.len()).sum();
            let cut = rng.below(total.max(1));
            let mut out = lines.concat();
            out.truncate(cut);
            return out;
        }
    }
    lines.concat()
}

/// Keep cases short: a `run N` or a loop count that is valid but long (between 100
/// and 2^31) becomes 100. Counts at or above 2^31 stay: they are errors.
fn cap_lengths(text: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(text.len());
    for line in split_lines(text) {
        let s = String::from_utf8_lossy(&line);
        let w: Vec<&str> = s.split_whitespace().collect();
        let cap_from = match (w.first(), w.get(2)) {
            (Some(&"run"), _) => Some(1),
            (Some(&"variable"), Some(&"loop")) | (Some(&"variable"), Some(&"uloop")) => Some(3),
            _ => None,
        };
        let Some(from) = cap_from else {
            out.extend_from_slice(&line);
            continue;
        };
        let mut changed = false;
        let words: Vec<String> = w
            .iter()
            .enumerate()
            .map(|(i, x)| match x.parse::<f64>() {
                Ok(v) if i >= from && i < from + 2 && v > 100.0 && v < 2147483648.0 => {
                    changed = true;
                    "100".to_string()
                }
                _ => x.to_string(),
            })
            .collect();
        if changed {
            out.extend_from_slice(words.join(" ").as_bytes());
            out.push(b'\n');
        } else {
            out.extend_from_slice(&line);
        }
    }
    out
}

/// What went wrong in a case, if anything (`files`: the text of all its input files).
fn verdict(status: Option<i32>, timed_out: bool, output: &str, files: &[u8]) -> Option<String> {
    let text = String::from_utf8_lossy(files);
    // a mutated label/jump/next loop may legitimately never end (in LAMMPS too)
    if timed_out && !text.contains("jump") {
        return Some("hang: killed after the time limit".into());
    }
    for bad in [
        "panicked",
        "overflowed its stack",
        "memory allocation of",
        "fatal runtime error",
    ] {
        if output.contains(bad) {
            return Some(format!("abort: output contains `{bad}`"));
        }
    }
    let has_error = output
        .lines()
        .any(|l| l.starts_with("ERROR:") || l.starts_with("ERROR on proc"));
    match status {
        None if timed_out => None,
        None => Some("killed by a signal".into()),
        Some(0) => None,
        Some(1) if has_error => None,
        Some(_) if text.contains("quit") => None,
        Some(1) => Some("exit status 1 without an ERROR line".into()),
        Some(s) => Some(format!("exit status {s}")),
    }
}

/// Run rlmp on `dir/fuzz_case.in` with a wall limit; (status, timed out, output).
fn run_case(dir: &Path, args: &[String], limit: Duration) -> (Option<i32>, bool, String) {
    let out_path = dir.join("fuzz_output.txt");
    let out = fs::File::create(&out_path).expect("output file");
    let err = out.try_clone().expect("output file");
    // a virtual-memory limit keeps a runaway allocation from taking the machine
    let script = "ulimit -v 4000000 2>/dev/null; exec \"$0\" \"$@\"";
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(script)
        .arg(common::rlmp_exe())
        .arg("-in")
        .arg("fuzz_case.in")
        .args(args)
        .current_dir(dir)
        .env("RAYON_NUM_THREADS", "1")
        .env("RUST_BACKTRACE", "0")
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(err)
        .spawn()
        .expect("spawn rlmp");
    let (status, timed_out) = common::wait_limited(&mut child, limit);
    let output = fs::read(&out_path)
        .map(|b| String::from_utf8_lossy(&b).into_owned())
        .unwrap_or_default();
    (status, timed_out, output)
}

/// Build case `k`: the scratch directory's files, and which corpus deck it came from.
fn build_case(
    rng: &mut Rng,
    corpus: &[Case],
    originals: &[(String, Vec<u8>)],
) -> (usize, Vec<(String, Vec<u8>)>) {
    let ci = rng.below(corpus.len());
    let c = &corpus[ci];
    let read = |p: &str| -> Vec<u8> {
        originals
            .iter()
            .find(|(q, _)| q == p)
            .map(|(_, b)| b.clone())
            .unwrap_or_default()
    };
    let mut deck = read(&c.deck);
    let mut files: Vec<(String, Vec<u8>)> = c
        .needs
        .iter()
        .filter(|n| n.as_str() != c.deck)
        .map(|n| (n.clone(), read(n)))
        .collect();
    let rounds = 1 + rng.below(3);
    for _ in 0..rounds {
        let other = &rng.pick(originals).1;
        if !files.is_empty() && rng.below(3) == 0 {
            let f = rng.below(files.len());
            let m = mutate(rng, &files[f].1, other);
            files[f].1 = m;
        } else {
            deck = mutate(rng, &deck, other);
        }
    }
    // a deck that includes itself by name (include_recursion.in) keeps that name
    let name = Path::new(&c.deck)
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let deck = cap_lengths(&deck);
    files.push(("fuzz_case.in".into(), deck.clone()));
    if c.needs.iter().any(|n| n == &c.deck) {
        files.push((c.deck.clone(), deck));
    } else if !name.is_empty() {
        files.push((name, deck));
    }
    (ci, files)
}

fn write_files(dir: &Path, files: &[(String, Vec<u8>)]) {
    for (p, b) in files {
        let path = dir.join(p);
        if let Some(parent) = path.parent() {
            fs::create_dir_all(parent).expect("scratch subdirectory");
        }
        fs::write(&path, b).expect("scratch file");
    }
}

#[test]
fn mutated_inputs_never_crash_or_hang() {
    let cases = env_num("RLMP_FUZZ_CASES", 3000);
    let seed = env_num("RLMP_FUZZ_SEED", 1);
    let jobs = env_num("RLMP_FUZZ_JOBS", 2).max(1) as usize;
    let limit = Duration::from_secs(env_num("RLMP_FUZZ_TIMEOUT", 10));
    let only = std::env::var("RLMP_FUZZ_CASE")
        .ok()
        .and_then(|s| s.trim().parse::<u64>().ok());
    let corpus = corpus();
    let root = common::repo_root();
    let mut originals: Vec<(String, Vec<u8>)> = Vec::new();
    for c in &corpus {
        for p in std::iter::once(&c.deck).chain(c.needs.iter()) {
            if !originals.iter().any(|(q, _)| q == p) {
                let b = fs::read(root.join("tests/decks").join(p))
                    .unwrap_or_else(|e| panic!("tests/decks/{p}: {e}"));
                originals.push((p.clone(), b));
            }
        }
    }
    let scratch = std::env::temp_dir().join(format!("rlmp-fuzz-{}", std::process::id()));
    let failures_dir = root.join("target").join("fuzz-failures");
    let next = AtomicUsize::new(0);
    let failures: Mutex<Vec<String>> = Mutex::new(Vec::new());
    let started = Instant::now();
    let list: Vec<u64> = match only {
        Some(k) => vec![k],
        None => (0..cases).collect(),
    };
    std::thread::scope(|s| {
        for w in 0..jobs {
            let (corpus, originals, list) = (&corpus, &originals, &list);
            let (next, failures, scratch, failures_dir) =
                (&next, &failures, &scratch, &failures_dir);
            s.spawn(move || loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(&k) = list.get(i) else { break };
                let mut rng = Rng::new(seed, k);
                let (ci, files) = build_case(&mut rng, corpus, originals);
                let dir = scratch.join(format!("w{w}"));
                let _ = fs::remove_dir_all(&dir);
                fs::create_dir_all(&dir).expect("scratch directory");
                write_files(&dir, &files);
                let (mut status, mut timed_out, mut output) =
                    run_case(&dir, &corpus[ci].args, limit);
                if timed_out {
                    // a valid but heavy mutation (a doubled create_atoms puts twice the
                    // atoms in the cutoff: 4x the pair work) may just be slow, more so on
                    // a loaded machine: a hang is a case that also outlasts 6x the limit
                    write_files(&dir, &files);
                    (status, timed_out, output) = run_case(&dir, &corpus[ci].args, 6 * limit);
                }
                // `quit` or `jump` may sit in an included file: look at all of them
                let all: Vec<u8> = files.iter().flat_map(|(_, b)| b.iter().copied()).collect();
                if let Some(why) = verdict(status, timed_out, &output, &all) {
                    let keep = failures_dir.join(format!("seed{seed}-case{k}"));
                    let _ = fs::remove_dir_all(&keep);
                    let _ = fs::create_dir_all(&keep);
                    write_files(&keep, &files);
                    let _ = fs::write(keep.join("fuzz_output.txt"), &output);
                    let tail: Vec<&str> = output.lines().rev().take(6).collect();
                    let tail: Vec<&str> = tail.into_iter().rev().collect();
                    let msg = format!(
                        "case {k} (from {}): {why}\n  kept in {}\n  rerun: RLMP_FUZZ_SEED={seed} RLMP_FUZZ_CASE={k} cargo test --release --test fuzz\n  {}",
                        corpus[ci].deck,
                        keep.display(),
                        tail.join("\n  ")
                    );
                    eprintln!("{msg}");
                    failures.lock().expect("failures").push(msg);
                }
                if (i + 1) % 1000 == 0 {
                    eprintln!(
                        "fuzz: {} cases in {:.0} s",
                        i + 1,
                        started.elapsed().as_secs_f64()
                    );
                }
            });
        }
    });
    let _ = fs::remove_dir_all(&scratch);
    let failures = failures.into_inner().expect("failures");
    eprintln!(
        "fuzz: {} cases, seed {seed}, {} failures, {:.1} s",
        list.len(),
        failures.len(),
        started.elapsed().as_secs_f64()
    );
    assert!(
        failures.is_empty(),
        "{} of {} fuzz cases failed:\n{}",
        failures.len(),
        list.len(),
        failures.join("\n")
    );
}

#[test]
fn mutations_are_deterministic() {
    let corpus = corpus();
    let root = common::repo_root();
    let originals: Vec<(String, Vec<u8>)> = corpus
        .iter()
        .map(|c| {
            let b = fs::read(root.join("tests/decks").join(&c.deck)).expect("deck");
            (c.deck.clone(), b)
        })
        .collect();
    for k in 0..50 {
        let a = build_case(&mut Rng::new(3, k), &corpus, &originals);
        let b = build_case(&mut Rng::new(3, k), &corpus, &originals);
        assert_eq!(a, b, "case {k} differs between two builds");
    }
    // run lengths are capped, error-path counts are kept
    let t = cap_lengths(b"run 100000 every 5000\nrun 4294967296\nvariable i loop 50000\nrun 5\n");
    assert_eq!(
        String::from_utf8_lossy(&t),
        "run 100 every 5000\nrun 4294967296\nvariable i loop 100\nrun 5\n"
    );
}
