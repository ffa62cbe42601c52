//! Deck-level tests of the input language (expected output checked against LAMMPS
//! 22 Jul 2025 on the same decks).

use super::variable::{evaluate_atom, evaluate_equal, kind, VarKind};
use super::*;
use crate::output::console::Console;
use crate::output::Output;
use crate::system::atoms::NewAtom;
use crate::system::Vec3;
use std::sync::{Arc, Mutex};

/// A writer into a shared buffer, to capture screen output.
#[derive(Clone, Default)]
struct Buf(Arc<Mutex<Vec<u8>>>);

impl std::io::Write for Buf {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.0
            .lock()
            .map_err(|_| std::io::ErrorKind::Other)?
            .extend_from_slice(b);
        Ok(b.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

fn sim_with_screen() -> (Sim, Buf) {
    let buf = Buf::default();
    let mut c = Console::silent();
    c.screen = Some(Box::new(buf.clone()));
    (Sim::new(Output::new(c)), buf)
}

/// Run a deck; return (result, screen text).
fn run(deck: &str) -> (Sim, Result<()>, String) {
    let (mut sim, buf) = sim_with_screen();
    let r = run_string(&mut sim, "test.in", deck);
    sim.output.console.flush_all();
    let text = String::from_utf8_lossy(&buf.0.lock().unwrap()).into_owned();
    (sim, r, text)
}

#[test]
fn precision_and_precedence() {
    let (mut sim, r, out) = run("variable a equal 1/3\nvariable b equal v_a*3\n\
         print \"$(v_b) ${b} $(-2^2) $(2^3^2) $(1/3*3)\"\n");
    r.unwrap();
    assert_eq!(out, "0.9999999999999990008 0.999999999999999 4 64 1\n");
    // fixes read equal-style variables at full precision, v_ inside at 15 digits
    assert_eq!(
        evaluate_equal(&mut sim, "b").unwrap(),
        0.333333333333333 * 3.0
    );
    assert_eq!(evaluate_equal(&mut sim, "a").unwrap(), 1.0 / 3.0);
    assert_eq!(kind(&sim, "a"), Some(VarKind::Equal));
    assert_eq!(kind(&sim, "zz"), None);
}

#[test]
fn quoted_substitution_is_a_syntax_error() {
    let (_, r, _) = run("variable a equal 2\nvariable b equal \"2*${a}\"\nprint \"$(v_b)\"\n");
    assert_eq!(
        r.unwrap_err().msg,
        "Variable b: Invalid syntax in variable formula"
    );
    let (_, r, out) = run("variable a equal 2\nvariable b equal 2*${a}\nprint \"${b}\"\n");
    r.unwrap();
    assert_eq!(out, "4\n");
}

#[test]
fn loops_jump_and_next() {
    let (sim, r, out) = run(
        "variable a index 1 2 3\nvariable b index p q r\nlabel l\nprint \"$a $b\"\n\
         next a b\njump SELF l\nprint end\n",
    );
    r.unwrap();
    assert_eq!(out, "1 p\n2 q\n3 r\nend\n");
    assert!(sim.vars.find("a").is_none());
    assert!(sim.vars.find("b").is_none());
    let (_, r, out) = run("variable i loop 3 12 pad\nprint $i\nnext i\nprint $i\n");
    r.unwrap();
    assert_eq!(out, "03\n04\n");
}

#[test]
fn if_elif_else_and_strings() {
    let (_, r, out) = run(
        "variable s string abc\nif \"${s} == abc\" then \"print yes\" else \"print no\"\n\
         if \"$s != abc\" then \"print y2\" elif \"1>0\" \"print e1\" \"print e2\" else \"print no\"\n",
    );
    r.unwrap();
    assert_eq!(out, "yes\ne1\ne2\n");
    let (_, r, _) = run("if \"1 == abc\" then \"print b3\"\n");
    assert_eq!(
        r.unwrap_err().msg,
        "If command boolean is comparing string to number"
    );
}

#[test]
fn errors_and_quit() {
    let (sim, r, _) = run("print a\nfoo bar\n");
    let e = r.unwrap_err();
    assert_eq!(e.msg, "Unknown command: foo bar");
    assert_eq!(
        error_lines(&sim, &e),
        vec![
            "ERROR: Unknown command: foo bar (test.in:2)".to_string(),
            "Last input line: foo bar".to_string()
        ]
    );
    let (_, r, _) = run("variable a equal 1/0\nprint \"$(v_a)\"\n");
    assert_eq!(
        r.unwrap_err().msg,
        "Variable a: Divide by 0 in variable formula"
    );
    let (_, r, out) = run("print a\nquit 3\nprint b\n");
    assert_eq!(r.unwrap_err().quit, Some(3));
    assert_eq!(out, "a\n");
    let (_, r, _) = run("label a\njump SELF c\n");
    assert_eq!(r.unwrap_err().msg, "Label wasn't found in input script");
    let (_, r, _) = run("variable a equal v_b\nvariable b equal v_a\nprint \"${a}\"\n");
    assert!(r.unwrap_err().msg.contains("has a circular dependency"));
}

#[test]
fn include_recursion_is_an_error() {
    let dir = std::env::temp_dir().join(format!("rlmp_input_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("rec.in");
    std::fs::write(&f, format!("include {}\n", f.display())).unwrap();
    let (_, r, _) = run(&format!("include {}\n", f.display()));
    assert_eq!(
        r.unwrap_err().msg,
        "Too many nested levels of input scripts"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn atoms_sim() -> Sim {
    let mut sim = Sim::new(Output::new(Console::silent()));
    sim.domain.box_exist = true;
    sim.domain.boxlo = Vec3::new(0.0, 0.0, 0.0);
    sim.domain.boxhi = Vec3::new(10.0, 10.0, 10.0);
    sim.atoms.set_ntypes(2);
    sim.atoms.mass[1] = 1.0;
    sim.atoms.mass[2] = 3.0;
    sim.atoms.mass_set = vec![true; 3];
    sim.atoms.map_style = Some("array".into());
    for (k, (t, x)) in [(1, 1.0), (2, 2.0), (1, 9.5)].iter().enumerate() {
        sim.atoms.push(NewAtom {
            tag: k as i64 + 1,
            typ: *t,
            x: Vec3::new(*x, 0.5, 0.5),
            v: Vec3::new(1.0, 0.0, 0.0),
            image: [if k == 2 { -1 } else { 0 }, 0, 0],
            ..Default::default()
        });
    }
    sim
}

#[test]
fn atom_style_and_group_functions() {
    let mut sim = atoms_sim();
    run_string(
        &mut sim,
        "t.in",
        "variable a atom x*2+type\nvariable c equal count(all)\n\
         variable m equal mass(all)\nvariable xc equal xcm(all,x)\n\
         variable xb equal bound(all,xmax)\nvariable k equal ke(all)\n\
         variable x2 equal x[2]+v_a[3]\nvariable g atom gmask(all)*v_a\n",
    )
    .unwrap();
    assert_eq!(
        evaluate_atom(&mut sim, "a", 1).unwrap(),
        vec![3.0, 6.0, 20.0]
    );
    assert_eq!(
        evaluate_atom(&mut sim, "g", 1).unwrap(),
        vec![3.0, 6.0, 20.0]
    );
    assert_eq!(evaluate_equal(&mut sim, "c").unwrap(), 3.0);
    assert_eq!(evaluate_equal(&mut sim, "m").unwrap(), 5.0);
    // atom 3 is unwrapped to 9.5 - 10 = -0.5
    assert_eq!(
        evaluate_equal(&mut sim, "xc").unwrap(),
        (1.0 + 3.0 * 2.0 - 0.5) / 5.0
    );
    assert_eq!(evaluate_equal(&mut sim, "xb").unwrap(), 9.5);
    assert_eq!(evaluate_equal(&mut sim, "k").unwrap(), 2.5);
    assert_eq!(evaluate_equal(&mut sim, "x2").unwrap(), 22.0);
    run_string(&mut sim, "t.in", "variable e equal x\n").unwrap();
    assert_eq!(
        evaluate_equal(&mut sim, "e").unwrap_err().msg,
        "Atom vector in equal-style variable formula"
    );
}

/// Atom-style variables are evaluated only for the asking group's atoms (LAMMPS
/// `compute_atom(ivar, igroup, ...)`): others get 0 and raise no formula error; inner
/// `v_name` references use the same atoms; ternary() evaluates each atom's branch only.
#[test]
fn atom_style_evaluated_only_for_the_group() {
    let mut sim = atoms_sim();
    // atom 2 (x = 2) divides by zero; group g holds atoms 1 and 3
    run_string(
        &mut sim,
        "t.in",
        "group g id 1 3\nvariable inv atom 1/(x-2)\nvariable w atom v_inv*2\n\
         variable t atom ternary(x-2,1/(x-2),7)\nvariable k atom ternary(x-2,x,1/0)\n",
    )
    .unwrap();
    let bit = crate::system::Groups::bit(sim.groups.find("g").unwrap());
    assert_eq!(
        evaluate_atom(&mut sim, "inv", bit).unwrap(),
        vec![-1.0, 0.0, 1.0 / 7.5]
    );
    assert_eq!(
        evaluate_atom(&mut sim, "w", bit).unwrap(),
        vec![-2.0, 0.0, 2.0 / 7.5]
    );
    let e = evaluate_atom(&mut sim, "w", 1).unwrap_err().msg;
    // LAMMPS names no variable for a value error met per atom
    assert_eq!(e, "Divide by 0 in variable formula");
    assert_eq!(
        evaluate_atom(&mut sim, "t", 1).unwrap(),
        vec![-1.0, 7.0, 1.0 / 7.5]
    );
    // a branch is evaluated only for the atoms taking it, even a constant one
    assert_eq!(
        evaluate_atom(&mut sim, "k", bit).unwrap(),
        vec![1.0, 0.0, 9.5]
    );
    assert!(evaluate_atom(&mut sim, "k", 1).is_err());
    // outside ternary branches, constants are folded first: an error for no atoms at all
    run_string(
        &mut sim,
        "t.in",
        "variable z atom x+1/0\nvariable q atom ternary(1,x,5)\n",
    )
    .unwrap();
    assert!(evaluate_atom(&mut sim, "z", 0).is_err());
    // LAMMPS folds a constant-condition ternary whose branch is per-atom to 0
    assert_eq!(evaluate_atom(&mut sim, "q", 1).unwrap(), vec![0.0; 3]);
}

/// With several random() draws per atom, LAMMPS draws atom by atom: atom 1's two draws
/// come before atom 2's.
#[test]
fn random_draws_atom_by_atom() {
    let mut sim = atoms_sim();
    run_string(
        &mut sim,
        "t.in",
        "variable a atom random(0,1,5)\nvariable b atom random(0,1,5)+10*random(0,1,5)\n",
    )
    .unwrap();
    let one = evaluate_atom(&mut sim, "a", 1).unwrap();
    sim.vars.random_atom = None;
    let mut six = evaluate_atom(&mut sim, "a", 1).unwrap();
    six.extend(evaluate_atom(&mut sim, "a", 1).unwrap());
    assert_eq!(one[..], six[..3]);
    sim.vars.random_atom = None;
    let b = evaluate_atom(&mut sim, "b", 1).unwrap();
    for k in 0..3 {
        assert_eq!(b[k], six[2 * k] + 10.0 * six[2 * k + 1]);
    }
}

#[test]
fn self_invoking_if_is_an_error_not_a_crash() {
    let (_, r, _) = run("variable r index \"if 1 then '${r}'\"\nif 1 then \"${r}\"\n");
    assert_eq!(
        r.unwrap_err().msg,
        "Too many nested commands (if/include/jump) in input"
    );
}

/// A formula is parsed once and kept with its variable: a redefined variable (also one
/// referenced by another, already parsed, formula) is evaluated with its new formula.
#[test]
fn redefined_variable_uses_its_new_formula() {
    let mut sim = atoms_sim();
    let deck = |sim: &mut Sim, s: &str| run_string(sim, "t.in", s).unwrap();
    deck(
        &mut sim,
        "variable a atom x*2\nvariable b atom v_a+1\nvariable e equal 2*3\n",
    );
    assert_eq!(
        evaluate_atom(&mut sim, "b", 1).unwrap(),
        vec![3.0, 5.0, 20.0]
    );
    assert_eq!(evaluate_equal(&mut sim, "e").unwrap(), 6.0);
    deck(&mut sim, "variable a atom x*3\nvariable e equal 2*4\n");
    assert_eq!(
        evaluate_atom(&mut sim, "b", 1).unwrap(),
        vec![4.0, 7.0, 29.5]
    );
    assert_eq!(evaluate_equal(&mut sim, "e").unwrap(), 8.0);
    // deleted and defined again with another style's formula
    deck(&mut sim, "variable a delete\nvariable a atom x-1\n");
    assert_eq!(
        evaluate_atom(&mut sim, "b", 1).unwrap(),
        vec![1.0, 2.0, 9.5]
    );
    // immediate formulas: the same text evaluated again sees the new value
    let (_, r, out) = run(
        "variable x equal 1\nprint \"$(v_x+1)\"\nvariable x delete\n\
         variable x equal 5\nprint \"$(v_x+1)\"\n",
    );
    r.unwrap();
    assert_eq!(out, "2\n6\n");
}

/// The number of random draws per atom of a formula is remembered, but found again when
/// a variable it references is redefined: LAMMPS's order of draws stays.
#[test]
fn draws_found_again_after_redefinition() {
    let mut sim = atoms_sim();
    let deck = |sim: &mut Sim, s: &str| run_string(sim, "t.in", s).unwrap();
    deck(
        &mut sim,
        "variable a atom random(0,1,5)\nvariable c atom 1\nvariable d atom random(0,1,5)+v_c\n",
    );
    let one = evaluate_atom(&mut sim, "d", 1).unwrap();
    sim.vars.random_atom = None;
    let mut six = evaluate_atom(&mut sim, "a", 1).unwrap();
    six.extend(evaluate_atom(&mut sim, "a", 1).unwrap());
    for k in 0..3 {
        assert_eq!(one[k], six[k] + 1.0);
    }
    // now two draws per atom: atom by atom
    deck(&mut sim, "variable c atom random(0,1,5)\n");
    sim.vars.random_atom = None;
    let d = evaluate_atom(&mut sim, "d", 1).unwrap();
    for k in 0..3 {
        assert_eq!(d[k], six[2 * k] + six[2 * k + 1]);
    }
}

/// Inside a scope, a pure atom-style variable is evaluated once for all its uses; one
/// that draws random numbers is evaluated at every use, as LAMMPS does.
#[test]
fn scope_shares_only_pure_variables() {
    use super::variable::with_scope;
    let mut sim = atoms_sim();
    run_string(
        &mut sim,
        "t.in",
        "variable p atom x*x\nvariable q atom v_p+v_p\nvariable r atom random(0,1,7)\n\
         variable s atom v_r+v_p\n",
    )
    .unwrap();
    assert!(super::variable::pure_var(&sim, "q"));
    assert!(!super::variable::pure_var(&sim, "s"));
    let (q, r1, r2) = with_scope(&mut sim, |sim| {
        let q = evaluate_atom(sim, "q", 1)?;
        Ok((q, evaluate_atom(sim, "s", 1)?, evaluate_atom(sim, "s", 1)?))
    })
    .unwrap();
    assert_eq!(q, vec![2.0, 8.0, 180.5]);
    assert_ne!(r1, r2);
    assert!(sim.vars.scope.is_none());
    // equal style too: a random value is drawn again at every use
    run_string(
        &mut sim,
        "t.in",
        "variable e equal 2*PI
variable re equal random(0,1,9)
",
    )
    .unwrap();
    let (e1, e2, d1, d2) = with_scope(&mut sim, |sim| {
        Ok((
            evaluate_equal(sim, "e")?,
            evaluate_equal(sim, "e")?,
            evaluate_equal(sim, "re")?,
            evaluate_equal(sim, "re")?,
        ))
    })
    .unwrap();
    assert_eq!(
        (e1, e2),
        (2.0 * std::f64::consts::PI, 2.0 * std::f64::consts::PI)
    );
    assert_ne!(d1, d2);
}
