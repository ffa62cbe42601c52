//! Tests of `fix`, `unfix` and `fix_modify`, and of definition-order effects.

use super::{fix::fix, fix_modify::fix_modify, unfix::unfix};
use crate::sim::Sim;
use crate::styles::fix::common::testutil::{sim_with, words};
use crate::styles::fix::mask;
use crate::styles::modify::call_fixes;
use crate::system::Vec3;

fn run(sim: &mut Sim, f: fn(&mut Sim, &[String]) -> crate::Result<()>, s: &str) -> String {
    match f(sim, &words(s)) {
        Ok(()) => String::new(),
        Err(e) => e.msg,
    }
}

fn ids(sim: &Sim) -> Vec<String> {
    sim.modify.fixes.iter().map(|s| s.info.id.clone()).collect()
}

#[test]
fn define_replace_delete() {
    let mut sim = sim_with(&[(1, [1.0, 1.0, 1.0])]);
    assert_eq!(run(&mut sim, fix, "1 all nve"), "");
    assert_eq!(run(&mut sim, fix, "2 all setforce 0 0 0"), "");
    assert_eq!(run(&mut sim, fix, "1 all nve"), "");
    assert_eq!(ids(&sim), ["1", "2"]);
    assert_eq!(
        run(&mut sim, fix, "1 all setforce 0 0 0"),
        "Replacing a fix, but new style != old style"
    );
    assert_eq!(
        run(&mut sim, fix, "3 nogroup nve"),
        "Could not find fix group ID nogroup"
    );
    assert_eq!(
        run(&mut sim, fix, "3 all foo"),
        "Unrecognized fix style 'foo'"
    );
    assert_eq!(
        run(&mut sim, fix, "3 all"),
        "Illegal fix command: missing argument(s)"
    );
    assert_eq!(
        run(&mut sim, fix, "a.b all nve"),
        "Fix ID must be alphanumeric or underscore characters"
    );
    assert_eq!(run(&mut sim, unfix, "1"), "");
    assert_eq!(ids(&sim), ["2"]);
    assert_eq!(
        run(&mut sim, unfix, "1"),
        "Could not find fix ID 1 to delete"
    );
    assert_eq!(run(&mut sim, unfix, ""), "Illegal unfix command");
    sim.domain.box_exist = false;
    assert_eq!(
        run(&mut sim, fix, "4 all nve"),
        "Fix nve command before simulation box is defined"
    );
}

#[test]
fn fix_modify_keywords() {
    let mut sim = sim_with(&[(1, [1.0, 1.0, 1.0])]);
    run(&mut sim, fix, "s all spring/self 1.0");
    run(&mut sim, fix, "n all nve");
    assert_eq!(run(&mut sim, fix_modify, "s energy yes respa 0"), "");
    assert!(sim.modify.fixes[0].energy);
    assert_eq!(
        run(&mut sim, fix_modify, "n energy yes"),
        "Fix n nve does not support fix_modify energy command"
    );
    assert_eq!(run(&mut sim, fix_modify, "n energy no virial no"), "");
    assert_eq!(
        run(&mut sim, fix_modify, "n respa 1"),
        "Illegal fix_modify respa command"
    );
    assert_eq!(
        run(&mut sim, fix_modify, "s foo"),
        "Fix s spring/self does not support fix_modify foo command"
    );
    assert_eq!(
        run(&mut sim, fix_modify, "s energy"),
        "Illegal fix_modify energy command: missing argument(s)"
    );
    assert_eq!(
        run(&mut sim, fix_modify, "x energy yes"),
        "Could not find fix_modify ID x"
    );
    assert_eq!(
        run(&mut sim, fix_modify, "s"),
        "Illegal fix_modify command: missing argument(s)"
    );
    // replacing a fix resets its fix_modify settings
    run(&mut sim, fix, "s all spring/self 2.0");
    assert!(!sim.modify.fixes[0].energy);
}

#[test]
fn post_force_in_definition_order() {
    let mut sim = sim_with(&[(1, [1.0, 1.0, 1.0])]);
    run(&mut sim, fix, "a all addforce 1 2 3");
    run(&mut sim, fix, "s all setforce 0 NULL 0");
    run(&mut sim, fix, "b all addforce 0 0 5");
    call_fixes(&mut sim, mask::POST_FORCE, |f, s| f.post_force(s)).unwrap();
    // setforce zeroes what came before it; the later addforce still adds
    assert_eq!(sim.atoms.f[0], Vec3::new(0.0, 2.0, 5.0));
}

#[test]
fn variable_driven_forces() {
    let mut sim = sim_with(&[(1, [1.0, 1.0, 1.0]), (2, [3.0, 1.0, 1.0])]);
    for line in [
        "variable fx atom 2*x",
        "variable e atom -x",
        "variable fz equal 0.5",
    ] {
        crate::input::execute(&mut sim, line).unwrap();
    }
    run(&mut sim, fix, "a all addforce v_fx 0 v_fz energy v_e");
    run(&mut sim, fix, "s all setforce NULL v_fz NULL");
    call_fixes(&mut sim, 0, |f, s| f.init(s)).unwrap();
    call_fixes(&mut sim, mask::POST_FORCE, |f, s| f.post_force(s)).unwrap();
    assert_eq!(sim.atoms.f[0], Vec3::new(2.0, 0.5, 0.5));
    assert_eq!(sim.atoms.f[1], Vec3::new(6.0, 0.5, 0.5));
    let e = crate::styles::modify::with_fix(&mut sim, 0, |f, s| f.compute_scalar(s)).unwrap();
    assert_eq!(e, -4.0);
}

#[test]
fn move_variable_mode() {
    let mut sim = sim_with(&[(1, [1.0, 1.0, 1.0]), (1, [2.0, 1.0, 1.0])]);
    sim.update.dt = 0.5;
    for line in ["variable dx equal 0.1*step", "variable vy atom 2*x"] {
        crate::input::execute(&mut sim, line).unwrap();
    }
    run(
        &mut sim,
        fix,
        "m all move variable v_dx NULL NULL NULL v_vy NULL",
    );
    call_fixes(&mut sim, 0, |f, s| f.init(s)).unwrap();
    sim.update.ntimestep = 2;
    call_fixes(&mut sim, mask::INITIAL_INTEGRATE, |f, s| {
        f.initial_integrate(s)
    })
    .unwrap();
    // x = x0 + dx (v unchanged); y: v = vy, x += dt v; z: nve with f = 0
    assert!((sim.atoms.x[1] - Vec3::new(2.2, 3.0, 1.0)).norm() < 1e-12);
    assert_eq!(sim.atoms.v[1], Vec3::new(0.0, 4.0, 0.0));
    let x0 = crate::styles::modify::with_fix(&mut sim, 0, |f, s| f.peratom(s, 0)).unwrap();
    assert_eq!(x0, vec![1.0, 2.0]);
}
