//! Self-tests of the comparison harness in tests/common/mod.rs: every
//! reference output compared with itself passes, and perturbed copies fail
//! (or pass when the change is within the documented tolerance) with a
//! readable message.

mod common;

use common::*;
use std::fs;

fn tol(digits: usize) -> Tol {
    Tol {
        abs: 0.0,
        rel: 0.0,
        digits,
    }
}

fn reference(deck: &str, file: &str) -> String {
    let p = repo_root().join("reference").join(deck).join(file);
    fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Replace the `n`-th (0-based) whitespace token of line `line` (0-based).
fn replace_token(text: &str, line: usize, n: usize, new: &str) -> String {
    let mut out = Vec::new();
    for (i, l) in text.lines().enumerate() {
        if i == line {
            let mut t: Vec<String> = l.split_whitespace().map(str::to_string).collect();
            t[n] = new.to_string();
            out.push(t.join(" "));
        } else {
            out.push(l.to_string());
        }
    }
    out.join("\n") + "\n"
}

fn line_index(text: &str, pred: impl Fn(&str) -> bool) -> usize {
    text.lines().position(pred).expect("line not found")
}

#[test]
fn sig_digits_counts_printed_digits() {
    assert_eq!(sig_digits("0.042362486"), 8);
    assert_eq!(sig_digits("-1.2345e-05"), 5);
    assert_eq!(sig_digits("120"), 2);
    assert_eq!(sig_digits("100.5"), 4);
    assert_eq!(sig_digits("0"), 1);
    assert_eq!(sig_digits("1e+15"), 1);
    assert_eq!(sig_digits("0.0011803832125355772"), 17);
}

#[test]
fn ulp_printed_is_last_digit() {
    approx::assert_relative_eq!(ulp_printed(1.2345678, 8), 1e-7, max_relative = 1e-12);
    approx::assert_relative_eq!(ulp_printed(123.45678, 8), 1e-5, max_relative = 1e-12);
    approx::assert_relative_eq!(ulp_printed(0.0012345678, 8), 1e-10, max_relative = 1e-12);
    assert_eq!(ulp_printed(0.0, 8), 0.0);
}

#[test]
fn numbers_close_rules() {
    // one unit in the last printed digit is allowed, two are not
    assert!(numbers_close("1.2345678", "1.2345679", tol(8)));
    assert!(!numbers_close("1.2345678", "1.2345680", tol(8)));
    // trailing zeros stripped by %g: the column's digit count decides
    assert!(numbers_close("120", "120.00001", tol(8)));
    assert!(!numbers_close("120", "120.001", tol(8)));
    // integers exactly, as printed
    assert!(!numbers_close("120", "121", tol(8)));
    assert!(!numbers_close("03", "3", tol(8)));
    assert!(numbers_close("-7", "-7", tol(1)));
    // absolute and relative floors
    let t = Tol {
        abs: 1e-12,
        rel: 0.0,
        digits: 17,
    };
    assert!(numbers_close("0", "3.2e-13", t));
    assert!(!numbers_close("0", "3.2e-11", t));
    let t = Tol {
        abs: 0.0,
        rel: 1e-10,
        digits: 17,
    };
    assert!(numbers_close("1000.0000001", "1000.00000015", t));
    assert!(!numbers_close("1000", "1000.001", t));
    assert!(numbers_close("nan", "-nan", t));
    assert!(!numbers_close("1.5", "nan", t));
}

#[test]
fn split_numbers_keeps_names_as_text() {
    let (s, n) = split_numbers("P: x1=1.25 c_red[4]=-3e-05 lat_sc f_2 (0 0 0) to (3.5 -2 .5)");
    assert_eq!(s, "P: x1=# c_red[4]=# lat_sc f_2 (# # #) to (# # #)");
    assert_eq!(n, vec!["1.25", "-3e-05", "0", "0", "0", "3.5", "-2", ".5"]);
    let (s, n) = split_numbers("rt_bond2.data 1e+15 2d");
    assert_eq!(s, "rt_bond2.data # 2d");
    assert_eq!(n, vec!["1e+15"]);
}

#[test]
fn text_lines() {
    assert!(text_line_diff("P: e3=0.9999999999999990008", "P: e3=0.9999999999999990008").is_none());
    assert!(text_line_diff("P: e3=0.9999999999999990008", "P: e3=1").is_some());
    assert!(text_line_diff("P: i=03", "P: i=3").is_some());
    assert!(text_line_diff("P: s is hello", "P: s is hallo").is_some());
    assert!(text_line_diff("P: x=1.19999999999999", "P: x=1.2").is_none());
    assert!(text_line_diff("P: vcm=2.9e-17", "P: vcm=-1.1e-12").is_some());
    assert!(text_line_diff("P: vcm=2.9e-17", "P: vcm=-1.1e-14").is_none());
}

#[test]
fn manifest_parses_and_references_exist() {
    let decks = manifest();
    assert!(decks.len() >= 20);
    for d in &decks {
        let dir = d.reference_dir();
        assert!(dir.is_dir(), "{} missing", dir.display());
        let status = fs::read_to_string(dir.join("status")).expect("status file");
        assert_eq!(status.trim(), d.status.to_string(), "{}", d.path);
        assert!(dir.join("log.lammps").is_file(), "{}", d.path);
        for f in &d.writes {
            assert!(dir.join(f).is_file(), "{}: {f} missing", d.path);
        }
        if d.status != 0 {
            let e = fs::read_to_string(dir.join("error.txt")).expect("error.txt");
            assert!(error_line(&e).is_some(), "{}: {e}", d.path);
        }
        assert!(repo_root().join("tests/decks").join(&d.path).is_file());
        for f in &d.needs {
            assert!(repo_root().join("tests/decks").join(f).is_file(), "{f}");
        }
    }
    assert!(parse_manifest("a.in 0 - -\nb.in 1 x\n").is_err());
    let m = parse_manifest("# c\na.in 0 d/x.data o.dump,p.data -var a 5\n").unwrap();
    assert_eq!(m[0].needs, vec!["d/x.data"]);
    assert_eq!(m[0].writes, vec!["o.dump", "p.data"]);
    assert_eq!(m[0].args, vec!["-var", "a", "5"]);
}

/// A RunOutput made of a copy of a reference directory (as if the program
/// under test had written exactly what LAMMPS wrote).
fn fake_run(d: &Deck) -> RunOutput {
    let dir = Scratch::new(&format!("selftest-{}", d.name()));
    let src = d.reference_dir();
    fs::copy(src.join("log.lammps"), dir.path.join("log.lammps")).expect("copy log");
    for f in &d.writes {
        let to = dir.path.join(f);
        fs::create_dir_all(to.parent().expect("parent")).expect("mkdir");
        fs::copy(src.join(f), to).expect("copy output");
    }
    let stdout = if d.status != 0 {
        fs::read_to_string(src.join("error.txt")).expect("error.txt")
    } else {
        String::new()
    };
    RunOutput {
        dir,
        status: Some(d.status),
        stdout,
        stderr: String::new(),
        timed_out: false,
    }
}

#[test]
fn every_reference_matches_itself() {
    for d in manifest() {
        let run = fake_run(&d);
        let rep = compare_run(&d, &d.reference_dir(), &run);
        assert!(rep.is_ok(), "{}", rep.render());
    }
}

#[test]
fn thermo_blocks_parse() {
    let log = reference("thermo_run", "log.lammps");
    let blocks = parse_thermo_blocks(&log);
    assert_eq!(blocks.len(), 9);
    assert_eq!(blocks[0].header[0], "Step");
    assert_eq!(blocks[0].rows.len(), 3);
    assert!(blocks[1].header.len() > 40);
    let log = reference("bonded_lattice", "log.lammps");
    let blocks = parse_thermo_blocks(&log);
    assert_eq!(blocks.len(), 1);
    assert_eq!(blocks[0].rows.len(), 11);
    assert_eq!(blocks[0].rows[10].1[0], "1000");
}

#[test]
fn thermo_perturbations() {
    let log = reference("bonded_lattice", "log.lammps");
    let blocks = parse_thermo_blocks(&log);
    let (line, toks) = &blocks[0].rows[5];
    let temp = &toks[1];
    let v: f64 = temp.parse().unwrap();
    let digits = sig_digits(temp);
    let u = ulp_printed(v.abs(), digits);
    // one printed unit: accepted; three: rejected with a message naming the column
    let one = format!("{:.*e}", digits - 1, v + u);
    let three = format!("{:.*e}", digits - 1, v + 3.0 * u);
    let mut rep = Report::new("t");
    compare_thermo(
        "log.lammps",
        &log,
        &replace_token(&log, line - 1, 1, &one),
        &mut rep,
    );
    assert!(rep.is_ok(), "{}", rep.render());
    let mut rep = Report::new("t");
    compare_thermo(
        "log.lammps",
        &log,
        &replace_token(&log, line - 1, 1, &three),
        &mut rep,
    );
    assert_eq!(rep.problems.len(), 1, "{}", rep.render());
    assert!(rep.problems[0].contains("column Temp"), "{}", rep.render());
    assert!(rep.problems[0].contains("step 500"), "{}", rep.render());
    // a wrong step number
    let mut rep = Report::new("t");
    compare_thermo(
        "log.lammps",
        &log,
        &replace_token(&log, line - 1, 0, "501"),
        &mut rep,
    );
    assert!(!rep.is_ok());
    // a missing row
    let cut: String = log
        .lines()
        .enumerate()
        .filter(|(i, _)| i + 1 != *line)
        .map(|(_, l)| format!("{l}\n"))
        .collect();
    let mut rep = Report::new("t");
    compare_thermo("log.lammps", &log, &cut, &mut rep);
    assert!(
        rep.render().contains("10 rows, reference"),
        "{}",
        rep.render()
    );
    // a renamed column
    let h = blocks[0].line - 1;
    let mut rep = Report::new("t");
    compare_thermo(
        "log.lammps",
        &log,
        &replace_token(&log, h, 1, "Tmp"),
        &mut rep,
    );
    assert!(rep.render().contains("header"), "{}", rep.render());
    // WARNING lines inside a block are skipped
    let warned = log.replacen("\n       100 ", "\nWARNING: something\n       100 ", 1);
    let mut rep = Report::new("t");
    compare_thermo("log.lammps", &log, &warned, &mut rep);
    assert!(rep.is_ok(), "{}", rep.render());
}

#[test]
fn print_line_perturbations() {
    let log = reference("variables", "log.lammps");
    let mut rep = Report::new("t");
    compare_print_lines(
        "log.lammps",
        &log,
        &log.replace("P: i=05", "P: i=5"),
        &mut rep,
    );
    assert_eq!(rep.problems.len(), 1, "{}", rep.render());
    let mut rep = Report::new("t");
    compare_print_lines("log.lammps", &log, &log.replace("P: k=4\n", ""), &mut rep);
    assert!(!rep.is_ok());
    let mut rep = Report::new("t");
    compare_print_lines(
        "log.lammps",
        &log,
        &log.replace("e3=0.9999999999999990008", "e3=1"),
        &mut rep,
    );
    assert!(rep.render().contains("e3=1"), "{}", rep.render());
}

#[test]
fn dump_perturbations() {
    let dump = reference("bonded_lattice", "bonded.dump");
    let snaps = parse_dump(&dump).expect("parse");
    assert_eq!(snaps.len(), 11);
    assert_eq!(snaps[10].timestep, "1000");
    assert_eq!(
        snaps[0].columns,
        vec!["id", "type", "x", "y", "z", "vx", "vy", "vz"]
    );
    let (line, toks) = &snaps[3].rows[17];
    let x: f64 = toks[2].parse().unwrap();
    let id = toks[0].clone();
    // 1e-12 of a box of length 6: within 1e-10 x box length
    let mut rep = Report::new("t");
    let small = replace_token(&dump, line - 1, 2, &format!("{:.17e}", x + 6e-12));
    compare_dump("bonded.dump", &dump, &small, &mut rep);
    assert!(rep.is_ok(), "{}", rep.render());
    // 1e-8: outside
    let mut rep = Report::new("t");
    let big = replace_token(&dump, line - 1, 2, &format!("{:.17e}", x + 1e-8));
    compare_dump("bonded.dump", &dump, &big, &mut rep);
    assert_eq!(rep.problems.len(), 1, "{}", rep.render());
    let msg = &rep.problems[0];
    assert!(
        msg.contains("column x") && msg.contains(&format!("atom {id}")),
        "{msg}"
    );
    assert!(msg.contains("timestep 300"), "{msg}");
    // velocity perturbed relative to the largest |v|
    let vx: f64 = toks[5].parse().unwrap();
    let mut rep = Report::new("t");
    let bigv = replace_token(&dump, line - 1, 5, &format!("{:.17e}", vx + 1e-6));
    compare_dump("bonded.dump", &dump, &bigv, &mut rep);
    assert!(rep.render().contains("column vx"), "{}", rep.render());
    // a wrong type
    let mut rep = Report::new("t");
    compare_dump(
        "bonded.dump",
        &dump,
        &replace_token(&dump, line - 1, 1, "9"),
        &mut rep,
    );
    assert!(rep.render().contains("column type"), "{}", rep.render());
    // rows in another order still match (by id)
    let lines: Vec<&str> = dump.lines().collect();
    let mut swapped: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
    swapped.swap(9, 10);
    let swapped = swapped.join("\n") + "\n";
    let mut rep = Report::new("t");
    compare_dump("bonded.dump", &dump, &swapped, &mut rep);
    assert!(rep.is_ok(), "{}", rep.render());
    // a changed box line
    let mut rep = Report::new("t");
    let boxed = dump.replacen("ITEM: BOX BOUNDS pp pp ff", "ITEM: BOX BOUNDS pp pp fm", 1);
    assert!(boxed != dump);
    compare_dump("bonded.dump", &dump, &boxed, &mut rep);
    assert!(rep.render().contains("BOX BOUNDS"), "{}", rep.render());
    // a truncated dump is reported, not a panic
    let mut rep = Report::new("t");
    compare_dump("bonded.dump", &dump, &dump[..dump.len() / 2], &mut rep);
    assert!(rep.render().contains("unreadable"), "{}", rep.render());
    // dump atom (scaled coordinates, %g)
    let atom = reference("data_roundtrip", "rt_atom.dump");
    let snaps = parse_dump(&atom).expect("parse");
    assert_eq!(snaps[0].columns, vec!["id", "type", "xs", "ys", "zs"]);
    let mut rep = Report::new("t");
    compare_dump("rt_atom.dump", &atom, &atom, &mut rep);
    assert!(rep.is_ok());
}

#[test]
fn data_perturbations() {
    let data = reference("bonded_lattice", "bonded_final.data");
    let parsed = parse_data(&data);
    let names: Vec<&str> = parsed.sections.iter().map(|s| s.0.as_str()).collect();
    assert_eq!(
        names,
        vec![
            "Masses",
            "Pair Coeffs # zero",
            "Bond Coeffs # harmonic",
            "Atoms # bond",
            "Velocities",
            "Bonds"
        ]
    );
    let mut rep = Report::new("t");
    compare_data("d.data", &data, &data, &mut rep);
    assert!(rep.is_ok(), "{}", rep.render());
    // a velocity off by 1e-6
    let vl = line_index(&data, |l| l == "Velocities") + 2;
    let t: Vec<&str> = data.lines().nth(vl).unwrap().split_whitespace().collect();
    let v: f64 = t[1].parse().unwrap();
    let mut rep = Report::new("t");
    compare_data(
        "d.data",
        &data,
        &replace_token(&data, vl, 1, &format!("{}", v + 1e-6)),
        &mut rep,
    );
    assert!(
        rep.render().contains("section Velocities"),
        "{}",
        rep.render()
    );
    // an image flag
    let al = line_index(&data, |l| l.starts_with("Atoms")) + 2;
    let mut rep = Report::new("t");
    compare_data("d.data", &data, &replace_token(&data, al, 6, "5"), &mut rep);
    assert!(rep.render().contains("column 7"), "{}", rep.render());
    // bonds renumbered in another order: same bonds
    let bl = line_index(&data, |l| l == "Bonds") + 2;
    let mut lines: Vec<String> = data.lines().map(str::to_string).collect();
    lines.swap(bl, bl + 1);
    let mut t0: Vec<String> = lines[bl].split_whitespace().map(str::to_string).collect();
    let mut t1: Vec<String> = lines[bl + 1]
        .split_whitespace()
        .map(str::to_string)
        .collect();
    std::mem::swap(&mut t0[0], &mut t1[0]);
    lines[bl] = t0.join(" ");
    lines[bl + 1] = t1.join(" ");
    let reordered = lines.join("\n") + "\n";
    let mut rep = Report::new("t");
    compare_data("d.data", &data, &reordered, &mut rep);
    assert!(rep.is_ok(), "{}", rep.render());
    // a bond to another atom
    let mut rep = Report::new("t");
    compare_data("d.data", &data, &replace_token(&data, bl, 3, "7"), &mut rep);
    assert!(rep.render().contains("section Bonds"), "{}", rep.render());
    // another timestep in the title
    let mut rep = Report::new("t");
    compare_data(
        "d.data",
        &data,
        &data.replacen("timestep = 1000", "timestep = 999", 1),
        &mut rep,
    );
    assert!(rep.render().contains("title"), "{}", rep.render());
    // the version in the title does not matter
    let mut rep = Report::new("t");
    compare_data(
        "d.data",
        &data,
        &data.replacen("version 22 Jul 2025", "version x", 1),
        &mut rep,
    );
    assert!(rep.is_ok(), "{}", rep.render());
    // a missing section
    let cut = data.replacen("\nVelocities\n", "\nVelocitiez\n", 1);
    let mut rep = Report::new("t");
    compare_data("d.data", &data, &cut, &mut rep);
    assert!(rep.render().contains("sections"), "{}", rep.render());
}

#[test]
fn error_deck_checks() {
    let d = deck("errors/unknown_command.in");
    let mut run = fake_run(&d);
    assert!(compare_run(&d, &d.reference_dir(), &run).is_ok());
    run.status = Some(0);
    assert!(!compare_run(&d, &d.reference_dir(), &run).is_ok());
    run.status = Some(1);
    run.stdout = "Unknown command: frobnicate\n".into();
    assert!(!compare_run(&d, &d.reference_dir(), &run).is_ok());
    run.stdout = "ERROR: Unknown command: frobnicate      1 2 3 (unknown_command.in:5)\n".into();
    run.stderr = "thread 'main' panicked at src/main.rs:1:1\n".into();
    let rep = compare_run(&d, &d.reference_dir(), &run);
    assert!(rep.render().contains("panicked"), "{}", rep.render());
    run.stderr.clear();
    run.status = None;
    assert!(!compare_run(&d, &d.reference_dir(), &run).is_ok());
    // the print line before the error must match too
    run.status = Some(1);
    fs::write(run.dir.path.join("log.lammps"), "P: bfore\n").unwrap();
    assert!(!compare_run(&d, &d.reference_dir(), &run).is_ok());
    fs::write(run.dir.path.join("log.lammps"), "P: before\n").unwrap();
    assert!(compare_run(&d, &d.reference_dir(), &run).is_ok());
}

#[test]
fn ok_deck_checks() {
    let d = deck("fix_move.in");
    let mut run = fake_run(&d);
    run.status = Some(1);
    assert!(!compare_run(&d, &d.reference_dir(), &run).is_ok());
    run.status = Some(0);
    fs::remove_file(run.dir.path.join("move.dump")).unwrap();
    let rep = compare_run(&d, &d.reference_dir(), &run);
    assert!(
        rep.render().contains("move.dump not written"),
        "{}",
        rep.render()
    );
}

#[test]
fn error_text_strips_proc_and_location() {
    assert_eq!(
        error_text("ERROR on proc 0: Bond atoms 11 12 missing on proc 0 at step 3"),
        "ERROR: Bond atoms 11 12 missing on proc 0 at step 3"
    );
    assert_eq!(
        error_text("ERROR: Unknown command: frobnicate      1 2 3 (src/src/input.cpp:314)"),
        "ERROR: Unknown command: frobnicate      1 2 3"
    );
    assert_eq!(
        error_text("ERROR: Lost atoms: original 3 current 2 (lost_error.in:27)"),
        "ERROR: Lost atoms: original 3 current 2"
    );
    // a parenthesis that is part of the message stays
    assert_eq!(error_text("ERROR: bad (value 3)"), "ERROR: bad (value 3)");
}

/// A deck that errors mid-run: its thermo rows before the error and its ERROR line
/// are compared (a changed row or another ERROR text is a mismatch).
#[test]
fn error_decks_compare_thermo_and_error_line() {
    let d = deck("stiff/cfl_10x.in");
    let run = fake_run(&d);
    assert!(compare_run(&d, &d.reference_dir(), &run).is_ok());
    let log_path = run.dir.path.join("log.lammps");
    let log = fs::read_to_string(&log_path).unwrap();
    let blocks = parse_thermo_blocks(&log);
    assert!(
        blocks.last().unwrap().rows.len() >= 3,
        "rows before the error"
    );
    let (_, toks) = &blocks.last().unwrap().rows[2];
    let changed = log.replacen(&toks[1], "1.2345678e-07", 1);
    assert_ne!(changed, log);
    fs::write(&log_path, &changed).unwrap();
    let rep = compare_run(&d, &d.reference_dir(), &run);
    assert!(
        !rep.is_ok(),
        "a changed thermo row before the error must be reported"
    );
    fs::write(&log_path, &log).unwrap();
    let mut other = fake_run(&d);
    other.stdout = "ERROR: Non-numeric atom coords (cfl_10x.in:38)\n".into();
    let rep = compare_run(&d, &d.reference_dir(), &other);
    assert!(!rep.is_ok(), "another ERROR text must be reported");
    other.stdout = format!(
        "{}  more rlmp text (cfl_10x.in:38)\n",
        run.stdout.trim_end()
    );
    assert!(compare_run(&d, &d.reference_dir(), &other).is_ok());
}
