//! The `lattice` command's state (LAMMPS's `Lattice`). Default: `none 1.0`.
//! OWNER: setup helper.
//!
//! Box coordinates of lattice point (i, j, k) with basis b are
//! `Rot * (scale * P * (ijk + b)) + spacing * origin`, with P holding a1, a2, a3 as
//! columns and Rot the normalized orient vectors as rows; the arithmetic follows
//! LAMMPS's `lattice2box` term by term so positions agree bit for bit.

use super::Vec3;
use crate::bail;
use crate::error::Result;
use crate::util::{inumeric, numeric};

/// A lattice definition. `xlattice/ylattice/zlattice` are the "lattice units" scales used
/// by region, fix move, velocity, displace_atoms and create_atoms single.
#[derive(Debug, Clone)]
pub struct Lattice {
    pub style: String,
    pub scale: f64,
    pub xlattice: f64,
    pub ylattice: f64,
    pub zlattice: f64,
    /// Basis atoms in fractional cell coordinates.
    pub basis: Vec<Vec3>,
    /// `origin` (fractions of the lattice spacings).
    pub origin: [f64; 3],
    /// `orient x|y|z i j k`.
    pub orient: [[i64; 3]; 3],
    /// Primitive vectors a1, a2, a3.
    pub a: [[f64; 3]; 3],
    primitive: [[f64; 3]; 3],
    priminv: [[f64; 3]; 3],
    rotaterow: [[f64; 3]; 3],
    rotatecol: [[f64; 3]; 3],
}

impl Default for Lattice {
    fn default() -> Self {
        Lattice {
            style: "none".into(),
            scale: 1.0,
            xlattice: 1.0,
            ylattice: 1.0,
            zlattice: 1.0,
            basis: Vec::new(),
            origin: [0.0; 3],
            orient: [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
            a: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            primitive: ident(),
            priminv: ident(),
            rotaterow: ident(),
            rotatecol: ident(),
        }
    }
}

fn ident() -> [[f64; 3]; 3] {
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
}

fn frac(s: &str) -> Result<f64> {
    let v = numeric(s)?;
    if !(0.0..1.0).contains(&v) {
        bail!("Illegal lattice command: basis/origin values must be >= 0.0 and < 1.0");
    }
    Ok(v)
}

impl Lattice {
    /// Lattice spacings as a vector.
    pub fn spacing(&self) -> Vec3 {
        Vec3::new(self.xlattice, self.ylattice, self.zlattice)
    }

    /// Build a lattice from the `lattice` command arguments. `dimension` and `lj` (unit
    /// style is lj: scale is a reduced density) come from the simulation.
    pub fn from_args(args: &[String], dimension: usize, lj: bool) -> Result<Lattice> {
        if args.is_empty() {
            bail!("Illegal lattice command: missing argument(s)");
        }
        let style = args[0].as_str();
        let mut lat = Lattice {
            style: style.to_string(),
            ..Default::default()
        };
        match style {
            "none" | "sc" | "bcc" | "fcc" | "hcp" | "diamond" | "sq" | "sq2" | "hex" | "custom" => {
            }
            _ => bail!("Unknown lattice keyword: {style}"),
        }
        if style == "none" {
            if args.len() != 2 {
                bail!(
                    "Illegal lattice command: expected 2 arguments but found {}",
                    args.len()
                );
            }
            let v = numeric(&args[1])?;
            if v <= 0.0 {
                bail!("Invalid lattice {} argument: {}", args[0], args[1]);
            }
            lat.xlattice = v;
            lat.ylattice = v;
            lat.zlattice = v;
            lat.scale = v;
            return Ok(lat);
        }
        if dimension == 2 && matches!(style, "sc" | "bcc" | "fcc" | "hcp" | "diamond") {
            bail!("Lattice style incompatible with simulation dimension");
        }
        if dimension == 3 && matches!(style, "sq" | "sq2" | "hex") {
            bail!("Lattice style incompatible with simulation dimension");
        }
        if args.len() < 2 {
            bail!("Illegal lattice command: missing argument(s)");
        }
        lat.scale = numeric(&args[1])?;
        if lat.scale <= 0.0 {
            bail!("Invalid lattice {} argument: {}", args[0], args[1]);
        }
        let b = |x: f64, y: f64, z: f64| Vec3::new(x, y, z);
        lat.basis = match style {
            "sc" | "sq" => vec![b(0.0, 0.0, 0.0)],
            "bcc" => vec![b(0.0, 0.0, 0.0), b(0.5, 0.5, 0.5)],
            "fcc" => vec![
                b(0.0, 0.0, 0.0),
                b(0.5, 0.5, 0.0),
                b(0.5, 0.0, 0.5),
                b(0.0, 0.5, 0.5),
            ],
            "hcp" => vec![
                b(0.0, 0.0, 0.0),
                b(0.5, 0.5, 0.0),
                b(0.5, 5.0 / 6.0, 0.5),
                b(0.0, 1.0 / 3.0, 0.5),
            ],
            "sq2" | "hex" => vec![b(0.0, 0.0, 0.0), b(0.5, 0.5, 0.0)],
            "diamond" => vec![
                b(0.0, 0.0, 0.0),
                b(0.0, 0.5, 0.5),
                b(0.5, 0.0, 0.5),
                b(0.5, 0.5, 0.0),
                b(0.25, 0.25, 0.25),
                b(0.25, 0.75, 0.75),
                b(0.75, 0.25, 0.75),
                b(0.75, 0.75, 0.25),
            ],
            _ => Vec::new(),
        };
        if style == "hex" {
            lat.a[1][1] = 3.0f64.sqrt();
        }
        if style == "hcp" {
            lat.a[1][1] = 3.0f64.sqrt();
            lat.a[2][2] = (8.0f64 / 3.0).sqrt();
        }
        let mut spaceflag = false;
        let mut iarg = 2;
        while iarg < args.len() {
            let kw = args[iarg].as_str();
            let need = |n: usize| -> Result<()> {
                if iarg + n >= args.len() {
                    bail!("Illegal lattice {kw} command: missing argument(s)");
                }
                Ok(())
            };
            match kw {
                "origin" => {
                    need(3)?;
                    for d in 0..3 {
                        lat.origin[d] = frac(&args[iarg + 1 + d])?;
                    }
                    iarg += 4;
                }
                "orient" => {
                    need(4)?;
                    let dim = match args[iarg + 1].as_str() {
                        "x" => 0,
                        "y" => 1,
                        "z" => 2,
                        o => bail!("Unknown lattice orient argument: {o}"),
                    };
                    for d in 0..3 {
                        lat.orient[dim][d] = inumeric(&args[iarg + 2 + d])?;
                    }
                    iarg += 5;
                }
                "spacing" => {
                    need(3)?;
                    spaceflag = true;
                    lat.xlattice = numeric(&args[iarg + 1])?;
                    lat.ylattice = numeric(&args[iarg + 2])?;
                    lat.zlattice = numeric(&args[iarg + 3])?;
                    iarg += 4;
                }
                "a1" | "a2" | "a3" => {
                    need(3)?;
                    if style != "custom" {
                        bail!(
                            "Invalid a{} option in lattice command for non-custom style",
                            &kw[1..]
                        );
                    }
                    let k = (kw.as_bytes()[1] - b'1') as usize;
                    for d in 0..3 {
                        lat.a[k][d] = numeric(&args[iarg + 1 + d])?;
                    }
                    iarg += 4;
                }
                "basis" => {
                    need(3)?;
                    if style != "custom" {
                        bail!("Invalid basis option in lattice command for non-custom style");
                    }
                    let x = frac(&args[iarg + 1])?;
                    let y = frac(&args[iarg + 2])?;
                    let z = frac(&args[iarg + 3])?;
                    lat.basis.push(Vec3::new(x, y, z));
                    iarg += 4;
                }
                "triclinic/general" => {
                    bail!("Lattice keyword triclinic/general is not supported by rlmp")
                }
                _ => bail!("Unknown lattice keyword: {kw}"),
            }
        }
        if lat.basis.is_empty() {
            bail!("No basis atoms in lattice");
        }
        if !lat.orthogonal() {
            bail!("Lattice orient vectors are not orthogonal");
        }
        if !lat.right_handed() {
            bail!("Lattice orient vectors are not right-handed");
        }
        if lat.collinear() {
            bail!("Lattice primitive vectors are collinear");
        }
        if dimension == 2 {
            let o = &lat.orient;
            let a = &lat.a;
            if lat.origin[2] != 0.0
                || o[0][2] != 0
                || o[1][2] != 0
                || o[2][0] != 0
                || o[2][1] != 0
                || a[0][2] != 0.0
                || a[1][2] != 0.0
                || a[2][0] != 0.0
                || a[2][1] != 0.0
            {
                bail!("Lattice settings are not compatible with 2d simulation");
            }
        }
        if spaceflag && (lat.xlattice <= 0.0 || lat.ylattice <= 0.0 || lat.zlattice <= 0.0) {
            bail!("Illegal lattice spacing values");
        }
        if lj {
            let a = &lat.a;
            let vec = cross(&a[1], &a[2]);
            let volume = dot(&a[0], &vec).abs();
            lat.scale = (lat.basis.len() as f64 / volume / lat.scale).powf(1.0 / dimension as f64);
        }
        lat.setup_transform()?;
        if !spaceflag {
            let mut lo = [f64::MAX; 3];
            let mut hi = [f64::MIN; 3];
            lat.xlattice = 0.0;
            lat.ylattice = 0.0;
            lat.zlattice = 0.0;
            for c in [
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
                [1.0, 0.0, 1.0],
                [0.0, 1.0, 1.0],
                [1.0, 1.0, 1.0],
            ] {
                let p = lat.lattice2box(c);
                for d in 0..3 {
                    lo[d] = lo[d].min(p[d]);
                    hi[d] = hi[d].max(p[d]);
                }
            }
            lat.xlattice = hi[0] - lo[0];
            lat.ylattice = hi[1] - lo[1];
            lat.zlattice = hi[2] - lo[2];
        } else {
            lat.xlattice *= lat.scale;
            lat.ylattice *= lat.scale;
            lat.zlattice *= lat.scale;
        }
        Ok(lat)
    }

    fn orthogonal(&self) -> bool {
        let o = &self.orient;
        let d = |a: &[i64; 3], b: &[i64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        d(&o[0], &o[1]) == 0 && d(&o[1], &o[2]) == 0 && d(&o[0], &o[2]) == 0
    }

    fn right_handed(&self) -> bool {
        let o = &self.orient;
        let x = o[0];
        let y = o[1];
        let z = o[2];
        let c = [
            x[1] * y[2] - x[2] * y[1],
            x[2] * y[0] - x[0] * y[2],
            x[0] * y[1] - x[1] * y[0],
        ];
        c[0] * z[0] + c[1] * z[1] + c[2] * z[2] > 0
    }

    fn collinear(&self) -> bool {
        let a = &self.a;
        let z = |v: [f64; 3]| v[0] == 0.0 && v[1] == 0.0 && v[2] == 0.0;
        z(cross(&a[0], &a[1])) || z(cross(&a[1], &a[2])) || z(cross(&a[0], &a[2]))
    }

    fn setup_transform(&mut self) -> Result<()> {
        let a = self.a;
        let mut p = [[0.0; 3]; 3];
        for r in 0..3 {
            for c in 0..3 {
                p[r][c] = a[c][r];
            }
        }
        self.primitive = p;
        let det =
            p[0][0] * p[1][1] * p[2][2] + p[0][1] * p[1][2] * p[2][0] + p[0][2] * p[1][0] * p[2][1]
                - p[0][0] * p[1][2] * p[2][1]
                - p[0][1] * p[1][0] * p[2][2]
                - p[0][2] * p[1][1] * p[2][0];
        if det == 0.0 {
            bail!("Degenerate lattice primitive vectors");
        }
        let mut inv = [[0.0; 3]; 3];
        inv[0][0] = (p[1][1] * p[2][2] - p[1][2] * p[2][1]) / det;
        inv[1][0] = (p[1][2] * p[2][0] - p[1][0] * p[2][2]) / det;
        inv[2][0] = (p[1][0] * p[2][1] - p[1][1] * p[2][0]) / det;
        inv[0][1] = (p[0][2] * p[2][1] - p[0][1] * p[2][2]) / det;
        inv[1][1] = (p[0][0] * p[2][2] - p[0][2] * p[2][0]) / det;
        inv[2][1] = (p[0][1] * p[2][0] - p[0][0] * p[2][1]) / det;
        inv[0][2] = (p[0][1] * p[1][2] - p[0][2] * p[1][1]) / det;
        inv[1][2] = (p[0][2] * p[1][0] - p[0][0] * p[1][2]) / det;
        inv[2][2] = (p[0][0] * p[1][1] - p[0][1] * p[1][0]) / det;
        self.priminv = inv;
        for r in 0..3 {
            let o = self.orient[r];
            let lensq = o[0] * o[0] + o[1] * o[1] + o[2] * o[2];
            let len = (lensq as f64).sqrt();
            if len == 0.0 {
                bail!("Zero-length lattice orient vector");
            }
            for c in 0..3 {
                self.rotaterow[r][c] = o[c] as f64 / len;
                self.rotatecol[c][r] = self.rotaterow[r][c];
            }
        }
        Ok(())
    }

    /// Lattice coordinates to box coordinates (LAMMPS `Lattice::lattice2box`).
    pub fn lattice2box(&self, c: [f64; 3]) -> [f64; 3] {
        let p = &self.primitive;
        let (x, y, z) = (c[0], c[1], c[2]);
        let mut x1 = p[0][0] * x + p[0][1] * y + p[0][2] * z;
        let mut y1 = p[1][0] * x + p[1][1] * y + p[1][2] * z;
        let mut z1 = p[2][0] * x + p[2][1] * y + p[2][2] * z;
        x1 *= self.scale;
        y1 *= self.scale;
        z1 *= self.scale;
        let r = &self.rotaterow;
        let xn = r[0][0] * x1 + r[0][1] * y1 + r[0][2] * z1;
        let yn = r[1][0] * x1 + r[1][1] * y1 + r[1][2] * z1;
        let zn = r[2][0] * x1 + r[2][1] * y1 + r[2][2] * z1;
        [
            xn + self.xlattice * self.origin[0],
            yn + self.ylattice * self.origin[1],
            zn + self.zlattice * self.origin[2],
        ]
    }

    /// Box coordinates to lattice coordinates (LAMMPS `Lattice::box2lattice`).
    pub fn box2lattice(&self, c: [f64; 3]) -> [f64; 3] {
        let x = c[0] - self.xlattice * self.origin[0];
        let y = c[1] - self.ylattice * self.origin[1];
        let z = c[2] - self.zlattice * self.origin[2];
        let r = &self.rotatecol;
        let mut x1 = r[0][0] * x + r[0][1] * y + r[0][2] * z;
        let mut y1 = r[1][0] * x + r[1][1] * y + r[1][2] * z;
        let mut z1 = r[2][0] * x + r[2][1] * y + r[2][2] * z;
        x1 /= self.scale;
        y1 /= self.scale;
        z1 /= self.scale;
        let p = &self.priminv;
        [
            p[0][0] * x1 + p[0][1] * y1 + p[0][2] * z1,
            p[1][0] * x1 + p[1][1] * y1 + p[1][2] * z1,
            p[2][0] * x1 + p[2][1] * y1 + p[2][2] * z1,
        ]
    }
}

fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(v: &[&str]) -> Vec<String> {
        v.iter().map(|x| x.to_string()).collect()
    }

    #[test]
    fn fcc_lj_spacing() {
        let l = Lattice::from_args(&s(&["fcc", "0.8442"]), 3, true).unwrap();
        assert!((l.xlattice - 1.6795962).abs() < 1e-7);
        assert_eq!(l.basis.len(), 4);
    }

    #[test]
    fn hex_and_errors() {
        let l = Lattice::from_args(&s(&["hex", "2.0"]), 2, false).unwrap();
        assert!((l.ylattice - 2.0 * 3f64.sqrt()).abs() < 1e-12);
        assert!(Lattice::from_args(&s(&["sc", "1"]), 2, false).is_err());
        assert!(Lattice::from_args(&s(&["custom", "1"]), 3, false).is_err());
        assert!(Lattice::from_args(&s(&["sc", "1", "basis", "0", "0", "0"]), 3, false).is_err());
        let c = Lattice::from_args(&s(&["custom", "1", "basis", "0", "0", "0"]), 3, false).unwrap();
        let p = c.lattice2box([1.0, 2.0, 3.0]);
        assert_eq!(p, [1.0, 2.0, 3.0]);
        assert_eq!(c.box2lattice(p), [1.0, 2.0, 3.0]);
    }
}
