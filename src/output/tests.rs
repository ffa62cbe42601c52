//! Tests of the run hooks, thermo lines, computes and dumps on a small hand-built
//! system; expected texts come from LAMMPS 22 Jul 2025 runs of the same system.

use crate::commands::lookup;
use crate::output::console::Console;
use crate::output::Output;
use crate::sim::Sim;
use crate::system::atoms::NewAtom;
use crate::system::Vec3;
use std::io::Write;
use std::sync::{Arc, Mutex};

/// A `Write` into a shared buffer, to capture the console.
#[derive(Clone, Default)]
struct Buf(Arc<Mutex<Vec<u8>>>);

impl Write for Buf {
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

impl Buf {
    fn text(&self) -> String {
        String::from_utf8_lossy(&self.0.lock().map(|v| v.clone()).unwrap_or_default()).into()
    }
}

/// 27 atoms on a 3x3x3 sc lattice (lj units), types 1/2, fixed velocities.
fn system() -> (Sim, Buf) {
    let buf = Buf::default();
    let console = Console {
        screen: Some(Box::new(buf.clone())),
        log: None,
        flush: false,
    };
    let mut sim = Sim::new(Output::new(console));
    sim.domain.boxlo = Vec3::new(0.0, 0.0, 0.0);
    sim.domain.boxhi = Vec3::new(3.0, 3.0, 3.0);
    sim.domain.box_exist = true;
    sim.atoms.set_ntypes(2);
    sim.atoms.mass[1] = 1.0;
    sim.atoms.mass[2] = 2.5;
    let mut tag = 0;
    for z in 0..3 {
        for y in 0..3 {
            for x in 0..3 {
                tag += 1;
                let t = tag as f64;
                sim.atoms.push(NewAtom {
                    tag,
                    typ: if [4, 8, 13, 20, 27].contains(&tag) {
                        2
                    } else {
                        1
                    },
                    x: Vec3::new(x as f64, y as f64, z as f64),
                    v: Vec3::new(
                        0.01 * t,
                        -0.02 * ((tag % 3) as f64),
                        0.03 * ((tag % 5) as f64) - 0.05,
                    ),
                    ..Default::default()
                });
            }
        }
    }
    (sim, buf)
}

fn cmd(sim: &mut Sim, line: &str) {
    let w: Vec<String> = line.split_whitespace().map(String::from).collect();
    let f = lookup(&w[0]).expect("command exists");
    if let Err(e) = f(sim, &w[1..]) {
        panic!("{line}: {e}");
    }
}

/// Run `n` steps of force-free nve (x += v dt) through the output hooks.
fn run(sim: &mut Sim, n: i64) {
    sim.update.firststep = sim.update.ntimestep;
    sim.update.laststep = sim.update.ntimestep + n;
    sim.update.running = true;
    crate::output::setup(sim).unwrap();
    for _ in 0..n {
        sim.update.ntimestep += 1;
        let dt = sim.update.dt;
        for i in 0..sim.atoms.len() {
            let v = sim.atoms.v[i];
            sim.atoms.x[i] += dt * v;
        }
        crate::output::write_step(sim).unwrap();
    }
    sim.update.running = false;
    crate::output::finish_run(sim, 0.001, n).unwrap();
}

#[test]
fn thermo_lines_match_lammps() {
    let (mut sim, buf) = system();
    cmd(&mut sim, "compute k all ke");
    cmd(&mut sim, "compute r2 all reduce max x vy");
    cmd(&mut sim, "thermo 5");
    cmd(
        &mut sim,
        "thermo_style custom step temp pe ke etotal press c_k c_r2[1] atoms density pxy",
    );
    run(&mut sim, 12);
    let text = buf.text();
    let lines: Vec<&str> = text.lines().collect();
    let h = lines.iter().position(|l| l.contains("Step")).unwrap();
    assert_eq!(lines[h], "   Step          Temp          PotEng         KinEng         TotEng         Press           c_k          c_r2[1]        Atoms       Density          Pxy      ");
    assert_eq!(lines[h + 1], "         0   0.012663462    0              0.018291667    0.018291667    0.012194444    0.018291667    2                     27   1.2777778     -0.0035444444 ");
    assert_eq!(lines[h + 2], "         5   0.012663462    0              0.018291667    0.018291667    0.012194444    0.018291667    2.00675               27   1.2777778     -0.0035444444 ");
    assert!(lines[h + 4].starts_with("        12   "));
    assert!(lines[h + 5].starts_with("Loop time of 0.001 on 1 procs for 12 steps with 27 atoms"));
    // between runs: thermo keywords read the last thermo values
    let ke = crate::output::thermo::evaluate_keyword(&mut sim, "ke")
        .unwrap()
        .unwrap();
    assert!((ke - 0.018_291_666_666_666_7).abs() < 1e-16, "{ke}");
    assert!(crate::output::thermo::evaluate_keyword(&mut sim, "elapsed").is_err());
    assert_eq!(
        crate::output::thermo::evaluate_keyword(&mut sim, "nosuch").unwrap(),
        None
    );
}

#[test]
fn thermo_modify_format_and_norm() {
    let (mut sim, buf) = system();
    cmd(&mut sim, "thermo_style custom step ke pxx");
    cmd(
        &mut sim,
        "thermo_modify norm no format float %15.10f format 1 %5d",
    );
    run(&mut sim, 0);
    let text = buf.text();
    assert!(
        text.contains("\n    0    0.4938750000    0.0333222222\n"),
        "{text}"
    );
}

#[test]
fn dumps_match_lammps() {
    let dir = std::env::temp_dir().join(format!("rlmp_dump_test_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = |n: &str| dir.join(n).to_string_lossy().to_string();
    let (mut sim, _buf) = system();
    cmd(&mut sim, "compute ka all ke/atom");
    cmd(&mut sim, &format!("dump d1 all atom 5 {}", p("d1.*.txt")));
    cmd(
        &mut sim,
        &format!(
            "dump d2 all custom 4 {} id type x xs vz c_ka mass",
            p("d2.txt")
        ),
    );
    cmd(&mut sim, "dump_modify d2 sort id");
    cmd(
        &mut sim,
        &format!("dump d3 all custom 3 {} id x", p("d3.txt")),
    );
    cmd(&mut sim, "dump_modify d3 sort -2 format float %.17g");
    run(&mut sim, 5);
    let d1 = std::fs::read_to_string(p("d1.5.txt")).unwrap();
    assert!(d1.starts_with("ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n27\nITEM: BOX BOUNDS pp pp pp\n0.0000000000000000e+00 3.0000000000000000e+00\n0.0000000000000000e+00 3.0000000000000000e+00\n0.0000000000000000e+00 3.0000000000000000e+00\nITEM: ATOMS id type xs ys zs\n1 1 8.33333e-05 -0.000166667 -0.000166667\n"), "{d1}");
    let d2 = std::fs::read_to_string(p("d2.txt")).unwrap();
    assert!(
        d2.contains("ITEM: ATOMS id type x xs vz c_ka mass\n1 1 0 0 -0.02 0.00045 1\n"),
        "{d2}"
    );
    assert!(d2.contains("\n4 2 0 0 0.07 0.008625 2.5\n"), "{d2}");
    let d3 = std::fs::read_to_string(p("d3.txt")).unwrap();
    assert!(
        d3.contains("ITEM: ATOMS id x\n3 2\n6 2\n9 2\n12 2\n"),
        "{d3}"
    );
    assert!(
        d3.contains("ITEM: ATOMS id x\n27 2.0040499999999999\n"),
        "{d3}"
    );
    // write_dump with modify
    cmd(
        &mut sim,
        &format!(
            "write_dump all custom {} id vx modify sort id format float %.3f",
            p("w.txt")
        ),
    );
    let w = std::fs::read_to_string(p("w.txt")).unwrap();
    assert!(w.contains("ITEM: ATOMS id vx\n1 0.010\n2 0.020\n"), "{w}");
    cmd(&mut sim, "undump d1");
    let _ = std::fs::remove_dir_all(&dir);
}
