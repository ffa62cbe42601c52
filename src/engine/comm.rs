//! Ghost atoms exactly as LAMMPS's serial `CommBrick` makes them: `borders()` (which
//! atoms are copied, in which order, with which periodic shift), `forward_comm()`
//! (ghost positions refreshed from their sources each step) and `reverse_comm()`
//! (forces on ghosts added back to their sources, last swap first). The bond compute
//! uses it so that bond forces are summed in LAMMPS's order; it forwards and reverses
//! only the ghosts its bonds reach ([`BondGhosts`]).

use crate::system::{Atoms, Domain, Vec3};

const BIG: f64 = 1.0e20;

/// The ghosts of one build. Atom index `k < nlocal` is a local atom; `k >= nlocal` is
/// ghost `k - nlocal`.
#[derive(Debug, Clone, Default)]
pub struct Comm {
    pub nlocal: usize,
    /// Atom index each ghost was copied from (a local atom or an earlier ghost).
    pub src: Vec<usize>,
    /// Periodic shift of the copy, in box lengths per dimension.
    pub pbc: Vec<[i8; 3]>,
    /// The local atom each ghost is an image of.
    pub owner: Vec<usize>,
    /// Ghost index ranges of each swap, in swap order.
    pub swaps: Vec<(usize, usize)>,
    /// Ghost positions (refreshed by [`Comm::forward`]).
    pub x: Vec<Vec3>,
    /// Ghosts of each local atom, in creation order (LAMMPS's `sametag` chain).
    pub images: Vec<Vec<usize>>,
    /// The ghosts of the bond list of this build (made by the first bond compute).
    pub bonds: Option<BondGhosts>,
}

/// The ghosts a bond list reaches: its ghost partners and the ghosts they were copied
/// from. [`Comm::forward_bonds`] and [`Comm::reverse_bonds`] visit only these, in the
/// order of [`Comm::forward`] and [`Comm::reverse`], so that every partner gets the
/// bits of a full `forward_comm()` and every owner those of a full `reverse_comm()`
/// (the other ghosts hold a zero force, and adding +0 to a force changes nothing: a
/// force summed from +0 is never -0).
#[derive(Debug, Clone, Default)]
pub struct BondGhosts {
    /// Length of the bond list and number of owned atoms it was made for.
    pub nbonds: usize,
    pub nlocal: usize,
    /// The ghosts, ascending (the order of `forward_comm()`: a ghost's source is an
    /// owned atom or an earlier ghost).
    pub need: Vec<u32>,
    /// The same ghosts in `reverse_comm()` order: last swap first, ascending in a swap.
    pub rev: Vec<u32>,
    /// Force on each ghost (zero outside a bond compute; indexed by ghost).
    pub fg: Vec<Vec3>,
}

/// Most ghost atoms rlmp makes (about 5 GB of ghost data with the lists).
pub const MAX_GHOSTS: f64 = 5.0e7;

/// Refuse a ghost cutoff that would make an absurd number of ghost atoms (LAMMPS
/// runs out of memory or crashes on these): more than 65535 periodic images of the
/// box, or more than [`MAX_GHOSTS`] ghosts estimated from the volume of the ghost
/// shell.
pub fn check_ghosts(domain: &Domain, cutghost: f64, nlocal: usize) -> crate::error::Result<()> {
    let prd = domain.prd();
    let (mut images, mut volume) = (1.0f64, 1.0f64);
    for d in 0..3 {
        if domain.periodic(d) && prd[d] > 0.0 && !(d == 2 && domain.dimension == 2) {
            images *= 2.0 * (cutghost / prd[d]).ceil() + 1.0;
            volume *= 1.0 + 2.0 * cutghost / prd[d];
        }
    }
    let ghosts = nlocal as f64 * (volume - 1.0);
    if !(images <= u16::MAX as f64) || !(ghosts <= MAX_GHOSTS) {
        crate::bail!(
            "Communication cutoff {cutghost} is too large for the periodic box: {images:.0} images of it, about {ghosts:.0} ghost atoms (rlmp makes at most {MAX_GHOSTS:.0})"
        );
    }
    Ok(())
}

impl Comm {
    /// `CommBrick::setup` + `borders` for one process: per periodic dimension,
    /// `2*maxneed` swaps; even swaps copy atoms with `x <= lo + cutghost` shifted by +L,
    /// odd swaps atoms with `x >= hi - cutghost` shifted by -L; later swap pairs only
    /// copy ghosts that arrived in the previous pair, up to the box midpoint.
    ///
    /// `with_images`: also record each local atom's ghosts (for
    /// [`Comm::closest_image`], which the bond list needs).
    pub fn borders(atoms: &Atoms, domain: &Domain, cutghost: f64, with_images: bool) -> Comm {
        Comm::borders_of(&atoms.x, domain, cutghost, with_images)
    }

    /// [`Comm::borders`] for local atoms at positions `x`.
    pub fn borders_of(x: &[Vec3], domain: &Domain, cutghost: f64, with_images: bool) -> Comm {
        let nlocal = x.len();
        let mut c = Comm {
            nlocal,
            images: if with_images {
                vec![Vec::new(); nlocal]
            } else {
                Vec::new()
            },
            ..Default::default()
        };
        let prd = domain.prd();
        for dim in 0..3 {
            if !domain.periodic(dim) || (dim == 2 && domain.dimension == 2) || prd[dim] <= 0.0 {
                continue;
            }
            let maxneed = ((cutghost / prd[dim]) as usize + 1).min(1000);
            let (sublo, subhi) = (domain.boxlo[dim], domain.boxhi[dim]);
            let mid = 0.5 * (sublo + subhi);
            let mut nfirst = 0;
            let mut nlast = 0;
            for ineed in 0..2 * maxneed {
                let (lo, hi, sh) = if ineed % 2 == 0 {
                    (if ineed < 2 { -BIG } else { mid }, sublo + cutghost, 1i8)
                } else {
                    (subhi - cutghost, if ineed < 2 { BIG } else { mid }, -1i8)
                };
                if ineed % 2 == 0 {
                    nfirst = nlast;
                    nlast = nlocal + c.x.len();
                }
                let start = c.x.len();
                for k in nfirst..nlast {
                    let p = if k < nlocal { x[k] } else { c.x[k - nlocal] };
                    if p[dim] >= lo && p[dim] <= hi {
                        let mut q = p;
                        q[dim] += sh as f64 * prd[dim];
                        let mut pbc = [0i8; 3];
                        pbc[dim] = sh;
                        let owner = if k < nlocal { k } else { c.owner[k - nlocal] };
                        if with_images {
                            c.images[owner].push(c.x.len());
                        }
                        c.src.push(k);
                        c.pbc.push(pbc);
                        c.owner.push(owner);
                        c.x.push(q);
                    }
                }
                c.swaps.push((start, c.x.len()));
            }
        }
        c
    }

    /// Position of atom index `k` (local or ghost).
    #[inline]
    pub fn pos(&self, atoms: &Atoms, k: usize) -> Vec3 {
        if k < self.nlocal {
            atoms.x[k]
        } else {
            self.x[k - self.nlocal]
        }
    }

    /// Number of ghosts.
    pub fn nghost(&self) -> usize {
        self.x.len()
    }

    /// `forward_comm()`: ghost positions from their sources, `x_src + pbc * L`.
    pub fn forward(&mut self, atoms: &Atoms, domain: &Domain) {
        if self.nlocal != atoms.len() {
            return;
        }
        let prd = domain.prd();
        for g in 0..self.x.len() {
            self.forward_one(g, &atoms.x, &prd);
        }
    }

    /// Ghost `g`'s position from its source (owned positions `x`).
    #[inline]
    fn forward_one(&mut self, g: usize, x: &[Vec3], prd: &Vec3) {
        let s = self.src[g];
        let p = if s < self.nlocal {
            x[s]
        } else {
            self.x[s - self.nlocal]
        };
        let b = self.pbc[g];
        self.x[g] = Vec3::new(
            p.x + b[0] as f64 * prd.x,
            p.y + b[1] as f64 * prd.y,
            p.z + b[2] as f64 * prd.z,
        );
    }

    /// `reverse_comm()`: add ghost forces `fg` to their sources, last swap first
    /// (ghosts of ghosts reach their owner through the chain).
    pub fn reverse(&self, f: &mut [Vec3], fg: &mut [Vec3]) {
        for &(a, b) in self.swaps.iter().rev() {
            for g in a..b {
                self.reverse_one(g, f, fg);
            }
        }
    }

    /// Ghost `g`'s force `fg[g]` added to its source.
    #[inline]
    fn reverse_one(&self, g: usize, f: &mut [Vec3], fg: &mut [Vec3]) {
        let v = fg[g];
        let s = self.src[g];
        if s < self.nlocal {
            f[s] += v;
        } else {
            fg[s - self.nlocal] += v;
        }
    }

    /// The [`BondGhosts`] of a bond list with partners `j` (atom indices) of owned
    /// atoms `i`, made on the first call after the build. `None` when the list does
    /// not fit these ghosts (an atom index out of range, or owned atoms added or
    /// removed since the build while a partner is a ghost): the list is out of date.
    pub fn bond_ghosts(
        &mut self,
        list: &[super::neighbor::BondEntry],
        nlocal: usize,
    ) -> Option<&mut BondGhosts> {
        let fresh = self
            .bonds
            .as_ref()
            .is_some_and(|b| b.nbonds == list.len() && b.nlocal == nlocal);
        if !fresh {
            self.bonds = Some(self.make_bond_ghosts(list, nlocal)?);
        }
        self.bonds.as_mut()
    }

    fn make_bond_ghosts(
        &self,
        list: &[super::neighbor::BondEntry],
        nlocal: usize,
    ) -> Option<BondGhosts> {
        let nghost = self.x.len();
        if list.iter().any(|b| b.i >= nlocal || b.j >= nlocal + nghost) {
            return None;
        }
        let mut plan = BondGhosts {
            nbonds: list.len(),
            nlocal,
            ..Default::default()
        };
        if !list.iter().any(|b| b.j >= nlocal) {
            return Some(plan);
        }
        if self.nlocal != nlocal || nghost >= u32::MAX as usize {
            return None;
        }
        let mut mark = vec![false; nghost];
        for b in list.iter().filter(|b| b.j >= nlocal) {
            mark[b.j - nlocal] = true;
        }
        // a ghost's source is an earlier ghost or an owned atom: one pass downwards
        for g in (0..nghost).rev() {
            if mark[g] && self.src[g] >= nlocal {
                mark[self.src[g] - nlocal] = true;
            }
        }
        plan.need = (0..nghost as u32).filter(|&g| mark[g as usize]).collect();
        for &(a, b) in self.swaps.iter().rev() {
            plan.rev
                .extend((a as u32..b as u32).filter(|&g| mark[g as usize]));
        }
        plan.fg = vec![Vec3::zeros(); nghost];
        Some(plan)
    }

    /// [`Comm::forward`] of the ghosts of [`Comm::bond_ghosts`] (made before).
    pub fn forward_bonds(&mut self, atoms: &Atoms, domain: &Domain) {
        let Some(plan) = self.bonds.take() else {
            return;
        };
        let prd = domain.prd();
        for &g in &plan.need {
            self.forward_one(g as usize, &atoms.x, &prd);
        }
        self.bonds = Some(plan);
    }

    /// [`Comm::reverse`] of the bond ghosts' forces into `f`; their forces are zero
    /// again afterwards.
    pub fn reverse_bonds(&mut self, f: &mut [Vec3]) {
        let Some(mut plan) = self.bonds.take() else {
            return;
        };
        for &g in &plan.rev {
            self.reverse_one(g as usize, f, &mut plan.fg);
        }
        for &g in &plan.need {
            plan.fg[g as usize] = Vec3::zeros();
        }
        self.bonds = Some(plan);
    }

    /// LAMMPS's `Domain::closest_image(i, j)`: among local atom `j` and its ghosts
    /// (in `sametag` order), the first one nearest to local atom `i`.
    pub fn closest_image(&self, atoms: &Atoms, i: usize, j: usize) -> usize {
        let xi = atoms.x[i];
        let d = xi - atoms.x[j];
        let mut best = j;
        let mut rmin = d.x * d.x + d.y * d.y + d.z * d.z;
        if let Some(imgs) = self.images.get(j) {
            for &g in imgs {
                let d = xi - self.x[g];
                let r = d.x * d.x + d.y * d.y + d.z * d.z;
                if r < rmin {
                    rmin = r;
                    best = self.nlocal + g;
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::atoms::NewAtom;

    #[test]
    fn borders_images_and_reverse() {
        let mut atoms = Atoms::new();
        atoms.set_ntypes(1);
        for (t, x) in [(1, 0.5), (2, 3.5)] {
            atoms.push(NewAtom {
                tag: t,
                typ: 1,
                x: Vec3::new(x, 0.0, 0.0),
                ..Default::default()
            });
        }
        let mut d = Domain::default();
        d.boxlo = Vec3::zeros();
        d.boxhi = Vec3::new(4.0, 4.0, 4.0);
        let c = Comm::borders(&atoms, &d, 1.0, true);
        // x: 2 ghosts; y: all 4 atoms have y <= 1; z: all 8 have z <= 1
        assert_eq!(c.nghost(), 14);
        assert_eq!(c.x[0], Vec3::new(4.5, 0.0, 0.0));
        assert_eq!(c.x[1], Vec3::new(-0.5, 0.0, 0.0));
        assert_eq!(c.closest_image(&atoms, 1, 0), 2);
        assert_eq!(c.closest_image(&atoms, 0, 1), 3);
        // a force on the ghost of a ghost reaches its owner
        let mut f = vec![Vec3::zeros(); 2];
        let mut fg = vec![Vec3::zeros(); c.nghost()];
        fg[13] = Vec3::new(1.0, 2.0, 3.0);
        c.reverse(&mut f, &mut fg);
        let owner = c.owner[13];
        assert_eq!(f[owner], Vec3::new(1.0, 2.0, 3.0));
    }

    /// The bond ghosts' forward and reverse give the bits of the full ones.
    #[test]
    fn bond_ghosts_forward_and_reverse_as_the_full_ones() {
        use crate::engine::neighbor::BondEntry;
        let mut atoms = Atoms::new();
        atoms.set_ntypes(1);
        for t in 0..40 {
            let a = t as f64;
            atoms.push(NewAtom {
                tag: t + 1,
                typ: 1,
                x: Vec3::new((0.37 * a) % 4.0, (0.71 * a) % 4.0, (0.13 * a) % 4.0),
                ..Default::default()
            });
        }
        let mut d = Domain::default();
        d.boxlo = Vec3::zeros();
        d.boxhi = Vec3::new(4.0, 4.0, 4.0);
        let mut c = Comm::borders(&atoms, &d, 1.0, true);
        let (n, ng) = (atoms.len(), c.nghost());
        // partners: some owned atoms, some ghosts (the last ones are ghosts of ghosts)
        let list: Vec<BondEntry> = (0..30)
            .map(|k| BondEntry {
                i: k % n,
                j: if k % 3 == 0 {
                    n + ng - 1 - k
                } else {
                    (k + 5) % n
                },
                btype: 1,
            })
            .collect();
        assert!(c.bond_ghosts(&list, n).is_some());
        // move the atoms a little: forward_bonds refreshes the partners as forward does
        for (k, x) in atoms.x.iter_mut().enumerate() {
            x.x += 1e-3 * k as f64;
        }
        let mut full = c.clone();
        full.forward(&atoms, &d);
        c.forward_bonds(&atoms, &d);
        for g in c.bonds.as_ref().unwrap().need.clone() {
            assert_eq!(c.x[g as usize], full.x[g as usize]);
        }
        // forces on the partner ghosts reach their owners as with the full reverse
        let mut fg = vec![Vec3::zeros(); ng];
        for (k, b) in list.iter().enumerate().filter(|(_, b)| b.j >= n) {
            let v = Vec3::new(k as f64, 0.5, -1.0 / (1.0 + k as f64));
            fg[b.j - n] += v;
            c.bonds.as_mut().unwrap().fg[b.j - n] += v;
        }
        let mut want: Vec<Vec3> = (0..n)
            .map(|k| Vec3::new(0.1 * k as f64, 1.0, 2.0))
            .collect();
        let mut got = want.clone();
        full.reverse(&mut want, &mut fg);
        c.reverse_bonds(&mut got);
        assert_eq!(got, want);
        assert!(c
            .bonds
            .as_ref()
            .unwrap()
            .fg
            .iter()
            .all(|v| *v == Vec3::zeros()));
        // a list that does not fit the ghosts is out of date
        let bad = [BondEntry {
            i: 0,
            j: n + ng,
            btype: 1,
        }];
        assert!(c.bond_ghosts(&bad, n).is_none());
    }
}
