//! End-to-end checks of the engine against numbers from the reference LAMMPS
//! (22 Jul 2025) on small decks (the deck is quoted in each test).

use crate::output::{console::Console, Output};
use crate::sim::Sim;
use crate::styles::fix::{mask, Fix, FixInfo};
use crate::styles::modify::FixSlot;
use crate::system::atoms::{AtomStyle, NewAtom};
use crate::system::Vec3;

/// Minimal velocity Verlet (fix nve on all atoms) for the tests.
struct TestNve;

impl Fix for TestNve {
    fn mask(&self) -> u32 {
        mask::INITIAL_INTEGRATE | mask::FINAL_INTEGRATE
    }
    fn initial_integrate(&mut self, sim: &mut Sim) -> crate::Result<()> {
        let dt = sim.update.dt;
        let dtf = 0.5 * dt * sim.units.ftm2v;
        for i in 0..sim.atoms.len() {
            let m = sim.atoms.mass_of(i);
            let f = sim.atoms.f[i];
            sim.atoms.v[i] += f * (dtf / m);
            let v = sim.atoms.v[i];
            sim.atoms.x[i] += v * dt;
        }
        Ok(())
    }
    fn final_integrate(&mut self, sim: &mut Sim) -> crate::Result<()> {
        let dtf = 0.5 * sim.update.dt * sim.units.ftm2v;
        for i in 0..sim.atoms.len() {
            let m = sim.atoms.mass_of(i);
            let f = sim.atoms.f[i];
            sim.atoms.v[i] += f * (dtf / m);
        }
        Ok(())
    }
}

fn cmd(sim: &mut Sim, line: &str) -> crate::Result<()> {
    let words: Vec<String> = line.split_whitespace().map(|s| s.to_string()).collect();
    let f = crate::commands::lookup(&words[0]).expect("command registered");
    f(sim, &words[1..])
}

/// `n^3` simple-cubic box of lattice spacing 1, atom_style bond, IDs in LAMMPS's
/// create_atoms order (x fastest).
fn sc_box(n: usize) -> Sim {
    let mut sim = Sim::new(Output::new(Console::silent()));
    sim.atoms.style = AtomStyle::from_args(&["bond".to_string()]).unwrap();
    sim.atoms.set_ntypes(1);
    sim.atoms.mass[1] = 1.0;
    sim.atoms.mass_set[1] = true;
    sim.atoms.nbondtypes = 1;
    sim.atoms.extra_bond_per_atom = 6;
    sim.atoms.extra_special_per_atom = 30;
    sim.domain.boxlo = Vec3::zeros();
    sim.domain.boxhi = Vec3::new(n as f64, n as f64, n as f64);
    sim.domain.minlo = sim.domain.boxlo;
    sim.domain.minhi = sim.domain.boxhi;
    sim.domain.box_exist = true;
    let mut tag = 0;
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                tag += 1;
                sim.atoms.push(NewAtom {
                    tag,
                    typ: 1,
                    x: Vec3::new(x as f64, y as f64, z as f64),
                    ..Default::default()
                });
            }
        }
    }
    sim
}

fn add_nve(sim: &mut Sim) {
    sim.modify.fixes.push(FixSlot {
        info: FixInfo {
            id: "1".into(),
            style: "nve".into(),
            group: 0,
            groupbit: 1,
        },
        energy: false,
        virial: false,
        fix: Some(Box::new(TestNve)),
    });
}

/// Deck (lmp 22Jul2025):
/// ```text
/// units lj / atom_style bond / lattice sc 1.0 / region b block 0 4 0 4 0 4
/// create_box 1 b bond/types 1 extra/bond/per/atom 6 extra/special/per/atom 30
/// create_atoms 1 box / mass 1 1.0 / pair_style zero 1.5 / pair_coeff * *
/// bond_style harmonic / bond_coeff 1 10.0 1.0
/// create_bonds many all all 1 0.9 1.1
/// variable vx atom 0.3*sin(id) / vy 0.3*cos(2*id) / vz 0.3*sin(3*id+1)
/// velocity all set v_vx v_vy v_vz / fix 1 all nve / run 200
/// ```
#[test]
fn bonded_lattice_matches_lammps() {
    let mut sim = sc_box(4);
    for l in [
        "pair_style zero 1.5",
        "pair_coeff * *",
        "bond_style harmonic",
        "bond_coeff 1 10.0 1.0",
        "create_bonds many all all 1 0.9 1.1",
    ] {
        cmd(&mut sim, l).unwrap();
    }
    assert_eq!(sim.atoms.nbonds(), 192);
    assert_eq!(sim.force.maxspecial, 71);
    // every atom: 6 1-2, 15 1-3, 20 1-4 neighbours in a periodic 4^3 sc lattice
    assert!(sim.atoms.nspecial.iter().all(|n| *n == [6, 21, 41]));
    for i in 0..sim.atoms.len() {
        let t = sim.atoms.tag[i] as f64;
        sim.atoms.v[i] = Vec3::new(
            0.3 * t.sin(),
            0.3 * (2.0 * t).cos(),
            0.3 * (3.0 * t + 1.0).sin(),
        );
    }
    add_nve(&mut sim);
    cmd(&mut sim, "run 0").unwrap();
    assert_eq!(sim.neighbor.list.total(), 0);
    // all pairs within 1.8 are 1-2/1-3/1-4 (excluded) except none: LAMMPS lists 0
    assert_eq!(sim.force.eng_bond, 0.0);
    cmd(&mut sim, "run 100").unwrap();
    assert!((sim.force.eng_bond / 64.0 - 0.01141565419796).abs() < 1e-13);
    cmd(&mut sim, "run 100").unwrap();
    assert!((sim.force.eng_bond / 64.0 - 0.00984708185853298).abs() < 1e-13);
    // same deck split as run 0 / run 100 / run 100 (each run wraps and sorts at setup)
    let i = sim.atoms.index_of(1).unwrap();
    let want = Vec3::new(0.0814604381699947, 4.00140141364521, 3.9592497212977);
    assert!(
        (sim.atoms.x[i] - want).norm() < 1e-12,
        "{:?}",
        sim.atoms.x[i]
    );
    let i = sim.atoms.index_of(3).unwrap();
    let want = Vec3::new(2.07320759076032, 0.0208459383954304, -0.0356085225502511);
    assert!(
        (sim.atoms.x[i] - want).norm() < 1e-12,
        "{:?}",
        sim.atoms.x[i]
    );
    // storage (dump) order after the setup sort at step 100
    let order: Vec<i64> = vec![
        19, 3, 21, 5, 23, 26, 7, 9, 28, 30, 11, 13, 2, 15, 32, 17, 22, 38, 40, 25, 24, 44, 42, 46,
        27, 29, 48, 18, 31, 20, 33, 36, 37, 35, 51, 53, 57, 55, 39, 41, 60, 45, 43, 58, 64, 49, 62,
        34, 47, 6, 50, 56, 4, 10, 54, 59, 8, 14, 12, 61, 1, 63, 16, 52,
    ];
    assert_eq!(sim.atoms.tag, order);
}

/// The same deck with velocities ×5 (1.5*sin(id) ...), `special_bonds lj 1 1 1`,
/// `run 0`, `run 300`: lmp lists 832 pairs at step 0, 748 at step 300, 20 builds,
/// 0 dangerous, ebond/N = 0.767957844154267 at step 300.
#[test]
fn rebuilds_and_pair_counts_match_lammps() {
    let mut sim = sc_box(4);
    for l in [
        "pair_style zero 1.5",
        "pair_coeff * *",
        "bond_style harmonic",
        "bond_coeff 1 10.0 1.0",
        "create_bonds many all all 1 0.9 1.1",
        "special_bonds lj 1 1 1",
    ] {
        cmd(&mut sim, l).unwrap();
    }
    for i in 0..sim.atoms.len() {
        let t = sim.atoms.tag[i] as f64;
        sim.atoms.v[i] = Vec3::new(
            1.5 * t.sin(),
            1.5 * (2.0 * t).cos(),
            1.5 * (3.0 * t + 1.0).sin(),
        );
    }
    add_nve(&mut sim);
    cmd(&mut sim, "run 0").unwrap();
    assert_eq!(sim.neighbor.list.total(), 832);
    cmd(&mut sim, "run 300").unwrap();
    assert_eq!(sim.neighbor.nbuild, 20);
    assert_eq!(sim.neighbor.ndanger, 0);
    assert_eq!(sim.neighbor.list.total(), 748);
    assert!((sim.force.eng_bond / 64.0 - 0.767957844154267).abs() < 1e-12);
}

/// `create_bonds single/bond` stores the bond on its first atom; `delete_bonds`
/// turns bonds off (negative type), `undo` turns them back on, `remove` deletes the
/// turned-off ones (as lmp: 193 → 1 on/192 off → 0 total).
#[test]
fn create_and_delete_bonds() {
    let mut sim = sc_box(4);
    sim.atoms.nbondtypes = 2;
    sim.atoms.extra_bond_per_atom = 8;
    for l in [
        "pair_style zero 1.2",
        "pair_coeff * *",
        "create_bonds many all all 1 0.9 1.1",
        "create_bonds single/bond 2 3 1",
    ] {
        cmd(&mut sim, l).unwrap();
    }
    assert_eq!(sim.atoms.nbonds(), 193);
    let i3 = sim.atoms.index_of(3).unwrap();
    assert_eq!(sim.atoms.bonds[i3].last(), Some(&(2, 1)));
    let i1 = sim.atoms.index_of(1).unwrap();
    assert_eq!(sim.atoms.nspecial[i1][0], 7);
    cmd(&mut sim, "delete_bonds all bond 1").unwrap();
    let off = sim.atoms.bonds.iter().flatten().filter(|b| b.0 < 0).count();
    assert_eq!(off, 192);
    cmd(&mut sim, "delete_bonds all bond 1 undo").unwrap();
    let off = sim.atoms.bonds.iter().flatten().filter(|b| b.0 < 0).count();
    assert_eq!(off, 0);
    cmd(&mut sim, "delete_bonds all atom 1").unwrap();
    cmd(&mut sim, "delete_bonds all bond 2 remove special").unwrap();
    assert_eq!(sim.atoms.nbonds(), 0);
    assert!(sim.atoms.nspecial.iter().all(|n| *n == [0, 0, 0]));
    // errors with LAMMPS's wording
    let e = cmd(&mut sim, "create_bonds many all all 3 0.9 1.1").unwrap_err();
    assert_eq!(e.msg, "Invalid bond type in create_bonds command");
    let e = cmd(&mut sim, "create_bonds many all all 1 0.9 1.6").unwrap_err();
    assert_eq!(e.msg, "Create_bonds max distance > neighbor cutoff");
    cmd(&mut sim, "special_bonds lj 1 1 1").unwrap();
    let e = cmd(&mut sim, "create_bonds many all all 1 0.9 1.1").unwrap_err();
    assert_eq!(
        e.msg,
        "Create_bonds command requires special_bonds 1-2 weights be 0.0"
    );
}

/// A bond partner that no longer exists stops the run in the setup's image check (a
/// periodic box), as in LAMMPS.
#[test]
fn missing_bond_partner_is_an_error() {
    let mut sim = sc_box(2);
    sim.atoms.bonds[0].push((1, 99));
    cmd(&mut sim, "bond_style harmonic").unwrap();
    cmd(&mut sim, "bond_coeff 1 1.0 1.0").unwrap();
    let e = cmd(&mut sim, "run 0").unwrap_err();
    assert_eq!(
        e.msg,
        "Bond atom missing in image check\nFor more information see https://docs.lammps.org/err0014"
    );
}

/// Atoms leaving through a fixed boundary are dropped at the next rebuild and reported
/// to the thermo check.
#[test]
fn lost_atoms_through_fixed_boundary() {
    let mut sim = sc_box(2);
    sim.domain.boundary[0] = [crate::system::domain::Bound::Fixed; 2];
    add_nve(&mut sim);
    let i = sim.atoms.index_of(2).unwrap();
    sim.atoms.v[i] = Vec3::new(50.0, 0.0, 0.0);
    cmd(&mut sim, "run 20").unwrap_or(());
    assert_eq!(sim.atoms.len(), 7);
    assert_eq!(sim.neighbor.nlost_total, 1);
}

/// special_bonds weights decide the list: weight 0 (lj and coul) drops the pair,
/// 1 keeps it as an ordinary pair, anything else keeps it with its special level.
#[test]
fn special_weights_shape_the_pair_list() {
    let mut sim = sc_box(1);
    sim.domain.boxhi = Vec3::new(10.0, 10.0, 10.0);
    sim.atoms.extra_special_per_atom = 0;
    for t in 2..=4 {
        sim.atoms.push(NewAtom {
            tag: t,
            typ: 1,
            x: Vec3::new(t as f64 - 1.0, 0.0, 0.0),
            ..Default::default()
        });
    }
    // chain 1-2-3-4 along x, spacing 1
    for t in 1..4 {
        let i = sim.atoms.index_of(t).unwrap();
        sim.atoms.bonds[i].push((1, t + 1));
    }
    for l in [
        "pair_style zero 3.2",
        "pair_coeff * *",
        "special_bonds lj/coul 0 0.5 1",
    ] {
        cmd(&mut sim, l).unwrap();
    }
    cmd(&mut sim, "run 0").unwrap();
    let l = &sim.neighbor.list;
    let mut pairs: Vec<(i64, i64, u8)> = Vec::new();
    for i in 0..sim.atoms.len() {
        for e in l.neighbors(i) {
            let (a, b) = (sim.atoms.tag[i], sim.atoms.tag[e.j as usize]);
            pairs.push((a.min(b), a.max(b), e.special));
        }
    }
    pairs.sort();
    // 1-2 pairs (1,2) (2,3) (3,4) dropped; 1-3 pairs (1,3) (2,4) kept at level 2;
    // the 1-4 pair (1,4) kept as an ordinary pair
    assert_eq!(pairs, vec![(1, 3, 2), (1, 4, 0), (2, 4, 2)]);
    // the images across the 10-long periodic box are out of range
}

/// Lost atoms leave the survivors in LAMMPS's `Comm::exchange` order: per dimension,
/// the last atom moves into the slot of a dropped one; NaN coordinates stay.
#[test]
fn exchange_order_is_lammps_swap_remove() {
    use crate::system::Vec3;
    let lo = Vec3::new(0.0, 0.0, 0.0);
    let hi = Vec3::new(1.0, 1.0, 1.0);
    let x = vec![
        Vec3::new(0.5, 0.5, 0.5),
        Vec3::new(1.5, 0.5, 0.5), // out in x
        Vec3::new(0.5, 0.5, 0.5),
        Vec3::new(0.5, -0.1, 0.5), // out in y
        Vec3::new(0.5, 0.5, 0.5),
        Vec3::new(f64::NAN, 0.5, 0.5),
    ];
    assert_eq!(super::build::exchange_order(&x, &lo, &hi), vec![0, 5, 2, 4]);
}
