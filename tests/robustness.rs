//! Inputs found by fuzzing on which LAMMPS itself hangs, crashes or needs gigabytes, so
//! that they have no reference run: rlmp alone, each within a time limit, must end
//! with the given `ERROR` (exit 1) or the given output (exit 0), never a panic, abort
//! or hang. The cases LAMMPS stops cleanly on are error decks in `tests/decks/errors/`.

mod common;

use std::fs;
use std::process::{Command, Stdio};
use std::time::Duration;

/// Seconds one case may run.
const LIMIT_S: u64 = 30;

/// Run rlmp on `deck` (plus `files`) in a fresh directory: (exit status, screen).
fn run(name: &str, deck: &str, files: &[(&str, &str)]) -> (Option<i32>, String) {
    let dir = std::env::temp_dir().join(format!("rlmp-robust-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    fs::write(dir.join("in.deck"), deck).unwrap();
    for (p, t) in files {
        fs::write(dir.join(p), t).unwrap();
    }
    let out = fs::File::create(dir.join("screen.txt")).unwrap();
    let err = out.try_clone().unwrap();
    let mut child = Command::new(common::rlmp_exe())
        .args(["-in", "in.deck", "-log", "none"])
        .current_dir(&dir)
        .env("RAYON_NUM_THREADS", "1")
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(err)
        .spawn()
        .unwrap();
    let (status, timed_out) = common::wait_limited(&mut child, Duration::from_secs(LIMIT_S));
    assert!(
        !timed_out,
        "{name}: still running after {LIMIT_S} s (a hang)"
    );
    let screen = fs::read_to_string(dir.join("screen.txt")).unwrap_or_default();
    let _ = fs::remove_dir_all(&dir);
    assert!(
        !screen.contains("panicked")
            && !screen.contains("overflowed its stack")
            && !screen.contains("memory allocation of"),
        "{name}: crashed:\n{screen}"
    );
    (status, screen)
}

/// The case ends with exit 1 after an ERROR line containing `msg`.
fn expect_error(name: &str, deck: &str, files: &[(&str, &str)], msg: &str) {
    let (status, screen) = run(name, deck, files);
    let line = screen
        .lines()
        .find(|l| l.starts_with("ERROR"))
        .unwrap_or("");
    assert!(
        status == Some(1) && line.contains(msg),
        "{name}: expected exit 1 and an ERROR with `{msg}`, got {status:?}:\n{screen}"
    );
}

/// The case ends with exit 0 and prints `line`.
fn expect_output(name: &str, deck: &str, line: &str) {
    let (status, screen) = run(name, deck, &[]);
    assert!(
        status == Some(0) && screen.lines().any(|l| l == line),
        "{name}: expected exit 0 and the line `{line}`, got {status:?}:\n{screen}"
    );
}

fn data_file(header: &str, atoms: &str) -> String {
    format!(
        "fuzz case\n\n{header}\n\n0 10 xlo xhi\n0 10 ylo yhi\n0 10 zlo zhi\n\nMasses\n\n1 1.0\n\nAtoms # atomic\n\n{atoms}\n"
    )
}

const READ: &str = "units lj\natom_style atomic\nread_data d.data\nprint \"P: read\"\n";

const ONE_ATOM: &str = "units lj\natom_style atomic\nregion b block 0 5 0 5 0 5\ncreate_box 1 b\ncreate_atoms 1 single 1 1 1\nmass 1 1.0\n";

#[test]
fn coordinate_far_outside_a_periodic_box() {
    // LAMMPS wraps one period at a time and never finishes
    let d = data_file("1 atoms\n1 atom types", "1 1 1e17 1 1");
    expect_error(
        "far",
        READ,
        &[("d.data", &d)],
        "too far outside the periodic box",
    );
    let deck = format!("{ONE_ATOM}displace_atoms all move 1e17 0 0 units box\n");
    expect_error(
        "far_displace",
        &deck,
        &[],
        "too far outside the periodic box",
    );
}

#[test]
fn header_counts_are_never_allocated_from() {
    // LAMMPS reads to the end of the file; rlmp must not reserve 2^31 atoms first
    let d = data_file("2147483648 atoms\n1 atom types", "1 1 1 1 1");
    expect_error(
        "atoms_2_31",
        READ,
        &[("d.data", &d)],
        "Unexpected end of data file",
    );
    let d = data_file("1 atoms\n2147483648 atom types", "1 1 1 1 1");
    expect_error("types_2_31", READ, &[("d.data", &d)], "out of range");
    let d = data_file("1 atoms\n100000000 atom types", "1 1 1 1 1");
    expect_error("types_1e8", READ, &[("d.data", &d)], "Too many atom types");
    let d = data_file("9223372036854775807 atoms\n1 atom types", "1 1 1 1 1");
    expect_error(
        "atoms_max",
        READ,
        &[("d.data", &d)],
        "System in data file is too big",
    );
}

#[test]
fn long_formulas_evaluate() {
    // 300000 terms: LAMMPS evaluates it; a recursive evaluator overflows its stack
    let sum = vec!["1"; 300_000].join("+");
    expect_output(
        "sum",
        &format!("variable z equal {sum}\nprint \"Z $z\"\n"),
        "Z 300000",
    );
    // 15000 nested parentheses: LAMMPS evaluates them (and crashes at 20000)
    let n = 15_000;
    let deck = format!(
        "variable z equal {}1{}\nprint \"Z $z\"\n",
        "(".repeat(n),
        ")".repeat(n)
    );
    expect_output("parens", &deck, "Z 1");
    let deck = format!(
        "variable z equal {}1{}\nprint \"Z $z\"\n",
        "1+2*(".repeat(2000),
        ")".repeat(2000)
    );
    expect_output("mixed", &deck, "Z inf");
}

#[test]
fn formula_nesting_is_bounded() {
    let n = 20_001;
    let deck = format!(
        "variable z equal {}1{}\nprint \"Z $z\"\n",
        "(".repeat(n),
        ")".repeat(n)
    );
    expect_error("parens_deep", &deck, &[], "nested too deeply");
    let deck = format!(
        "variable z equal {}1\nprint \"Z $z\"\n",
        "-".repeat(200_000)
    );
    expect_error("unary_deep", &deck, &[], "nested too deeply");
    // the bound holds over variables that reference variables
    let mut deck = String::from("variable a0 equal 1\n");
    for i in 1..5 {
        deck += &format!(
            "variable a{i} equal {}v_a{}{}\n",
            "sqrt(".repeat(9000),
            i - 1,
            ")".repeat(9000)
        );
    }
    deck += "print \"Z ${a4}\"\n";
    expect_error("chain_deep", &deck, &[], "nested too deeply");
}

#[test]
fn write_data_on_a_full_disk() {
    let deck = format!("{ONE_ATOM}write_data /dev/full\n");
    expect_error("dev_full", &deck, &[], "Error writing data file /dev/full");
}

#[test]
fn huge_ghost_cutoff() {
    // LAMMPS crashes on this communication cutoff
    let deck = "units lj\natom_style bond\nlattice sc 1.0\nregion b block 0 3 0 3 0 3\ncreate_box 1 b bond/types 1 extra/bond/per/atom 6\ncreate_atoms 1 box\nmass 1 1.0\npair_style zero 1.2\npair_coeff * *\nbond_style harmonic\nbond_coeff 1 30.0 1.1\ncomm_modify cutoff 2500000000000\ncreate_bonds many all all 1 0.5 1.2\n";
    expect_error("ghost_cutoff", deck, &[], "neighbor bins");
}

#[test]
fn huge_widths() {
    let deck = format!("{ONE_ATOM}dump d all atom 1 d.*.dump\ndump_modify d pad 5000000\nrun 0\n");
    expect_error("dump_pad", &deck, &[], "Cannot open dump file");
    let deck = format!("{ONE_ATOM}thermo_modify format float %.99999f\nrun 0\n");
    expect_error("format_prec", &deck, &[], "Precision larger than");
}

#[test]
fn runaway_velocities_end() {
    // a coordinate pushed to 1e306 by fix move: LAMMPS loops for ever in remap_near
    let deck = format!(
        "{ONE_ATOM}velocity all set 1e308 1e308 1e308\nfix m all move linear NULL 0.1 0.0 units box\nrun 5\n"
    );
    let (status, screen) = run("runaway", &deck, &[]);
    assert!(
        status == Some(0) || (status == Some(1) && screen.contains("ERROR")),
        "runaway: exit {status:?}:\n{screen}"
    );
}

#[test]
fn deep_if_conditions() {
    // LAMMPS evaluates 2000 nested parentheses in an if condition (and crashes at 10000)
    let n = 2000;
    let deck = format!(
        "if \"{}1{}\" then \"print YES\"\n",
        "(".repeat(n),
        ")".repeat(n)
    );
    expect_output("if_parens", &deck, "YES");
    let n = 20_001;
    let deck = format!(
        "if \"{}1{}\" then \"print YES\"\n",
        "(".repeat(n),
        ")".repeat(n)
    );
    expect_error("if_parens_deep", &deck, &[], "nested too deeply");
}
