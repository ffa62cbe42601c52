//! Command-line behaviour of rlmp, as the reference lmp behaves (checked by
//! hand with lmp 22 Jul 2025): reading standard input, `-log none|FILE`,
//! `-screen none`, `quit N`'s exit status, `-help`.

mod common;

use common::{rlmp_exe, Scratch};
use std::fs;
use std::io::Write;
use std::process::{Command, Output, Stdio};

fn rlmp(dir: &Scratch, args: &[&str], stdin: &str) -> Output {
    let mut child = Command::new(rlmp_exe())
        .args(args)
        .current_dir(&dir.path)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start rlmp");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(stdin.as_bytes())
        .expect("write stdin");
    child.wait_with_output().expect("wait rlmp")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[test]
fn reads_standard_input_without_in() {
    let dir = Scratch::new("cli-stdin");
    let o = rlmp(&dir, &["-log", "none"], "print \"P: hi\"\n");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).lines().any(|l| l == "P: hi"), "{}", text(&o));
    assert!(
        !dir.path.join("log.lammps").exists(),
        "-log none wrote log.lammps"
    );
}

#[test]
fn log_file_and_screen_none() {
    let dir = Scratch::new("cli-log");
    fs::write(dir.path.join("a.in"), "print \"P: hi\"\n").unwrap();
    let o = rlmp(&dir, &["-in", "a.in", "-screen", "none"], "");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(
        !text(&o).contains("P: hi"),
        "-screen none still printed: {}",
        text(&o)
    );
    let log = fs::read_to_string(dir.path.join("log.lammps")).expect("log.lammps");
    assert!(log.lines().any(|l| l == "P: hi"), "{log}");

    let dir = Scratch::new("cli-log2");
    fs::write(dir.path.join("a.in"), "print \"P: hi\"\n").unwrap();
    let o = rlmp(&dir, &["-in", "a.in", "-log", "other.log"], "");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(dir.path.join("other.log").is_file());
    assert!(!dir.path.join("log.lammps").exists());
}

#[test]
fn quit_sets_exit_status() {
    let dir = Scratch::new("cli-quit");
    fs::write(
        dir.path.join("q.in"),
        "print \"P: q\"\nquit 3\nprint \"P: no\"\n",
    )
    .unwrap();
    let o = rlmp(&dir, &["-in", "q.in", "-log", "none"], "");
    assert_eq!(o.status.code(), Some(3), "{}", text(&o));
    assert!(text(&o).contains("P: q"));
    assert!(!text(&o).contains("P: no"));
}

#[test]
fn help_lists_commands_and_styles() {
    let dir = Scratch::new("cli-help");
    for flag in ["-h", "-help"] {
        let o = rlmp(&dir, &[flag], "");
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
        let t = text(&o);
        for word in [
            "read_data",
            "create_atoms",
            "nve",
            "spring/self",
            "harmonic",
            "block",
        ] {
            assert!(t.contains(word), "{flag} does not mention {word}:\n{t}");
        }
    }
}

#[test]
fn missing_input_file_is_an_error() {
    let dir = Scratch::new("cli-missing");
    let o = rlmp(&dir, &["-in", "nope.in", "-log", "none"], "");
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(common::error_line(&text(&o)).is_some(), "{}", text(&o));
    assert!(!text(&o).contains("panicked"));
}

/// The benchmark decks of `tools/bench/` (run by `tools/bench_sph.sh` and
/// `tools/bench/roofline.py`, not by the tests otherwise) still run, at a tiny size;
/// `-var rhosum 0` leaves sph/taitwater/morris alone on the half list, so its list holds
/// half the pairs of sph/rhosum's full list on the same positions.
#[test]
fn benchmark_decks_run() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let neighbours = |deck: &str, vars: &[&str]| -> u64 {
        let dir = Scratch::new("cli-bench");
        let path = root.join("tools/bench").join(deck);
        let mut args = vec!["-in", path.to_str().unwrap(), "-log", "none"];
        args.extend_from_slice(vars);
        let o = rlmp(&dir, &args, "");
        let t = text(&o);
        assert_eq!(o.status.code(), Some(0), "{deck} {vars:?}: {t}");
        assert!(t.contains("Loop time of"), "{deck}: {t}");
        t.lines()
            .filter_map(|l| l.strip_prefix("Total # of neighbors = "))
            .last()
            .and_then(|v| v.trim().parse().ok())
            .unwrap_or_else(|| panic!("{deck}: no neighbour total: {t}"))
    };
    let small = [
        "-var", "n", "8", "-var", "steps", "4", "-var", "disorder", "0.05",
    ];
    let with = |r: &'static str| {
        let mut v = small.to_vec();
        v.extend(["-var", "rhosum", r]);
        v
    };
    let full = neighbours("sph_bench.in", &with("1"));
    let half = neighbours("sph_bench.in", &with("0"));
    assert!(half > 0 && full == 2 * half, "full {full}, half {half}");
    neighbours("tube_bench.in", &["-var", "n", "12", "-var", "steps", "4"]);
}
