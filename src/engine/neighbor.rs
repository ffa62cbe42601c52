//! Neighbour lists and the rebuild decision (LAMMPS's `Neighbor`). OWNER: engine helper.
//!
//! The pair list is a half list over local atoms and their periodic images ("ghosts"):
//! see [`NeighList`]. It is rebuilt when [`Neighbor::decide`] says so, with LAMMPS's
//! every/delay/check rule; [`crate::engine::build`] does the rebuild work (wrap, lost
//! atoms, sort, lists).

use crate::system::Vec3;

/// What to do when atoms or bond partners are lost (`thermo_modify lost/lostbond`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LostPolicy {
    /// Stop with an ERROR (LAMMPS's default).
    #[default]
    Error,
    /// Print a WARNING once and go on.
    Warn,
    /// Go on silently.
    Ignore,
}

/// One neighbour of atom i in the half list.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NeighEntry {
    /// Storage index of the (local) atom whose image is the neighbour.
    pub j: u32,
    /// Index into [`NeighList::shifts`]: the neighbour sits at `x[j] + shifts[shift]`.
    pub shift: u16,
    /// Special level (0 = ordinary pair; 1, 2, 3 = 1-2, 1-3, 1-4 pair kept with
    /// fractional special_bonds weights, use `sim.force.special_lj[level]`).
    pub special: u8,
}

/// A half neighbour list: each interacting pair (including pairs with periodic images
/// and an atom with its own images) appears exactly once.
///
/// Storage: a list built by [`crate::engine::nlist::build_half`] keeps its entries in
/// segments of [`NeighList::SEGMENT`] consecutive atoms, one per block of the parallel
/// build (each block's buffer is the list: no copy into one array, so the build holds
/// every entry once, and the buffers are refilled by the next build). A list made by
/// pushing (tests, a sub-style's skip list) keeps them in the one array `entries`.
/// Either way atom i's pairs are the global positions `offsets[i]..offsets[i+1]`.
#[derive(Debug, Clone, Default)]
pub struct NeighList {
    /// `offsets[i]..offsets[i+1]` are atom i's entries (global positions).
    pub offsets: Vec<usize>,
    /// The entries of a list made by pushing (empty when `segments` holds them).
    pub entries: Vec<NeighEntry>,
    /// The entries of a built list: segment `k` holds atoms
    /// `k * SEGMENT .. (k + 1) * SEGMENT`, from global position `offsets[k * SEGMENT]`.
    pub segments: Vec<Vec<NeighEntry>>,
    /// Periodic shift vectors (box lengths times image offsets); index 0 is zero.
    pub shifts: Vec<Vec3>,
    /// Which build made the list: a number unique to each [`crate::engine::nlist::build_half`]
    /// call (0: not made by a build), so a style can keep what it derives from the
    /// list (a sub-style's skip list) until the next build.
    pub stamp: u64,
}

impl NeighList {
    /// Atoms per storage segment of a built list (a power of two).
    pub const SEGMENT: usize = 1024;

    /// Neighbours of local atom `i`.
    #[inline]
    pub fn neighbors(&self, i: usize) -> &[NeighEntry] {
        if i + 1 >= self.offsets.len() {
            return &[];
        }
        let (a, b) = (self.offsets[i], self.offsets[i + 1]);
        if self.segments.is_empty() {
            return &self.entries[a..b];
        }
        let k = i / Self::SEGMENT;
        let base = self.offsets[k * Self::SEGMENT];
        &self.segments[k][a - base..b - base]
    }

    /// Number of local atoms the list covers.
    pub fn inum(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Atom i's pairs: those of `tight` when given (the in-cutoff pairs of this
    /// list: the first `tight.count[i]` of its entries), else all of the list's.
    #[inline]
    pub fn pairs<'a>(&'a self, tight: Option<&'a TightList>, i: usize) -> &'a [NeighEntry] {
        let e = self.neighbors(i);
        match tight {
            Some(t) => {
                let n = t.count.get(i).map_or(0, |&c| c as usize);
                &e[..n.min(e.len())]
            }
            None => e,
        }
    }

    /// Raw pointers to the list's entries, for a pass that reorders each atom's
    /// entries in place (see [`EntriesMut`]).
    pub fn entries_mut(&mut self) -> EntriesMut {
        EntriesMut {
            segs: self.segments.iter_mut().map(|s| s.as_mut_ptr()).collect(),
            flat: self.entries.as_mut_ptr(),
        }
    }

    /// Total number of pairs in the list.
    pub fn total(&self) -> usize {
        self.offsets.last().copied().unwrap_or(0)
    }
}

/// Where each atom's entries of a [`NeighList`] lie, as raw pointers (made by
/// [`NeighList::entries_mut`]): a pass over disjoint blocks of atoms, running in
/// parallel, may then reorder each of its atoms' entries in place while the list's
/// offsets and shifts are read through a shared reference. Valid as long as the list
/// is neither rebuilt nor dropped.
#[derive(Debug)]
pub struct EntriesMut {
    segs: Vec<*mut NeighEntry>,
    flat: *mut NeighEntry,
}

// SAFETY: users write only the entries of their own atoms (disjoint ranges)
unsafe impl Send for EntriesMut {}
unsafe impl Sync for EntriesMut {}

impl EntriesMut {
    /// Atom i's entries of `list` (the list these pointers were taken from): the
    /// first one and their number; `(null, 0)` for an atom the list does not cover.
    ///
    /// # Safety
    /// `list` is the list of [`NeighList::entries_mut`], unchanged since.
    #[inline]
    pub unsafe fn atom(&self, list: &NeighList, i: usize) -> (*mut NeighEntry, usize) {
        if i + 1 >= list.offsets.len() {
            return (std::ptr::null_mut(), 0);
        }
        let (a, b) = (list.offsets[i], list.offsets[i + 1]);
        if self.segs.is_empty() {
            return (self.flat.add(a), b - a);
        }
        let k = i / NeighList::SEGMENT;
        let base = list.offsets[k * NeighList::SEGMENT];
        (self.segs[k].add(a - base), b - a)
    }
}

/// The pairs of the half list that lie inside one cutoff at the current positions,
/// found by the first style that scanned the list in a force evaluation (sph/rhosum)
/// and reused by the next one with the same cutoff (sph/taitwater/morris under
/// hybrid/overlay), so that it skips the skin's pairs.
///
/// The scan reorders each atom's entries of the half list in place: those inside the
/// cutoff first, then the skin's, each in their previous order. Atom i's pairs are
/// then the first `count[i]` of its entries (no copy: the list costs 4 bytes per
/// atom). The next scan starts from that order, so the pairs' order (and with it the
/// summation order of the sums over pairs) depends on the list's history only, not
/// on the number of threads.
#[derive(Debug, Clone, Default)]
pub struct TightList {
    /// Force evaluation the list belongs to (`Force::neval`); 0: none.
    pub neval: u64,
    /// Every pair within this cutoff squared is in the list (the smallest cutoff
    /// of the type pairs it was filtered with).
    pub cutsq: f64,
    /// Atom i's first `count[i]` entries of the half list are its pairs.
    pub count: Vec<u32>,
}

impl TightList {
    /// Does this list of evaluation `neval` hold every pair within cutoff² `cutsq`
    /// (its own cutoff is at least that)?
    pub fn covers(&self, neval: u64, cutsq: f64) -> bool {
        self.neval != 0 && self.neval == neval && self.cutsq >= cutsq
    }
}

/// The owned atoms that are an end of a bond of a bond list, each with its bonds in
/// list order: the bond compute adds each atom's bond forces in the order of one loop
/// over the list, atom by atom and so in parallel, with the same sums.
#[derive(Debug, Clone, Default)]
pub struct BondEnds {
    /// Length of the bond list and number of owned atoms it was made for.
    pub nbonds: usize,
    pub nlocal: usize,
    /// The atoms with bonds, ascending.
    pub atom: Vec<u32>,
    /// `ends[start[k]..start[k + 1]]` are the bonds of `atom[k]`.
    pub start: Vec<u32>,
    /// Bond index times 2, plus 1 where the atom is the bond's `j` (its force is
    /// subtracted).
    pub ends: Vec<u32>,
}

impl BondEnds {
    /// The ends of `list`'s bonds among atoms `0..nlocal`. `None` when a partner is
    /// a ghost (`j >= nlocal`) or the list is too long for 32-bit indices.
    pub fn new(list: &[BondEntry], nlocal: usize) -> Option<BondEnds> {
        if list.len() >= (u32::MAX / 2) as usize || nlocal >= u32::MAX as usize {
            return None;
        }
        let mut count = vec![0u32; nlocal + 1];
        for b in list {
            if b.i >= nlocal || b.j >= nlocal {
                return None;
            }
            count[b.i] += 1;
            count[b.j] += 1;
        }
        let mut e = BondEnds {
            nbonds: list.len(),
            nlocal,
            ..Default::default()
        };
        // first slot of each atom in `ends`
        let mut at = vec![0u32; nlocal];
        let mut total = 0u32;
        for (a, &c) in count[..nlocal].iter().enumerate() {
            if c > 0 {
                e.atom.push(a as u32);
                e.start.push(total);
                at[a] = total;
                total += c;
            }
        }
        e.start.push(total);
        e.ends = vec![0; total as usize];
        for (k, b) in list.iter().enumerate() {
            let k = k as u32;
            e.ends[at[b.i] as usize] = 2 * k;
            at[b.i] += 1;
            e.ends[at[b.j] as usize] = 2 * k + 1;
            at[b.j] += 1;
        }
        Some(e)
    }
}

/// One active bond of the bond list: the owning local atom `i`, the partner's
/// closest image `j` (a local index, or `nlocal + g` for ghost `g` of
/// [`crate::engine::comm::Comm`]) and the (positive) bond type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BondEntry {
    pub i: usize,
    pub j: usize,
    pub btype: usize,
}

/// `neigh_modify exclude ...`: pairs left out of the pair neighbour list when it is
/// built (LAMMPS's `Neighbor::exclusion`). Ghosts carry their owner's type, mask and
/// molecule, so an image pair is tested like the owned pair.
#[derive(Debug, Clone, Default)]
pub struct Exclusions {
    /// `exclude type I J` (checked against the atom types at run init).
    pub types: Vec<(i64, i64)>,
    /// `exclude group G1 G2`: group bits.
    pub groups: Vec<(u32, u32)>,
    /// `exclude molecule/intra G` (true) or `molecule/inter G` (false): group bit.
    pub molecules: Vec<(u32, bool)>,
}

impl Exclusions {
    /// Run init: every `exclude type` names an existing atom type (LAMMPS's
    /// `Neighbor::init`).
    pub fn check_types(&self, ntypes: usize) -> crate::error::Result<()> {
        let n = ntypes as i64;
        let bad = |t: i64| t <= 0 || t > n;
        if self.types.iter().any(|&(a, b)| bad(a) || bad(b)) {
            crate::bail!("Invalid atom type in neighbor exclusion list");
        }
        Ok(())
    }

    /// True when any exclusion is set.
    pub fn any(&self) -> bool {
        !(self.types.is_empty() && self.groups.is_empty() && self.molecules.is_empty())
    }

    /// Is the pair of local atoms `i`, `j` (or their images) excluded?
    #[inline]
    pub fn excluded(&self, atoms: &crate::system::Atoms, i: usize, j: usize) -> bool {
        let (ti, tj) = (atoms.typ[i] as i64, atoms.typ[j] as i64);
        if self
            .types
            .iter()
            .any(|&(a, b)| (a == ti && b == tj) || (a == tj && b == ti))
        {
            return true;
        }
        let (mi, mj) = (atoms.mask[i], atoms.mask[j]);
        if self
            .groups
            .iter()
            .any(|&(g1, g2)| (mi & g1 != 0 && mj & g2 != 0) || (mi & g2 != 0 && mj & g1 != 0))
        {
            return true;
        }
        self.molecules.iter().any(|&(g, intra)| {
            mi & g != 0 && mj & g != 0 && ((atoms.molecule[i] == atoms.molecule[j]) == intra)
        })
    }
}

/// Neighbour settings (`neighbor`, `neigh_modify`, `comm_modify`) and the state of the
/// lists.
#[derive(Debug, Clone)]
pub struct Neighbor {
    /// `neighbor SKIN style`; `None` → the unit style's default (`sim.units.skin`).
    pub skin: Option<f64>,
    /// `bin` or `nsq` (both build the same list here).
    pub style: String,
    /// `neigh_modify every/delay/check/once`.
    pub every: i64,
    pub delay: i64,
    pub check: bool,
    pub once: bool,
    /// `neigh_modify one/page` (accepted, printed).
    pub one: i64,
    pub page: i64,
    /// `comm_modify cutoff` (ghost cutoff lower bound) and `vel`.
    pub comm_cutoff: f64,
    pub comm_vel: bool,
    /// `neigh_modify binsize` (0 = half the neighbour cutoff); rlmp's lists pick their
    /// own bins, this only feeds LAMMPS's bin checks ([`check_bins`]).
    pub binsize_user: f64,
    /// `neigh_modify exclude` settings.
    pub exclude: Exclusions,

    /// Largest neighbour cutoff (largest pair cutoff + skin; 0 without a pair style).
    pub cutneighmax: f64,
    /// Smallest neighbour cutoff over type pairs.
    pub cutneighmin: f64,
    /// Ghost cutoff: max(cutneighmax, comm_modify cutoff).
    pub cutghost: f64,
    /// Per type pair (cut + skin)^2, or 0 when the types do not interact.
    pub cutneighsq: Vec<Vec<f64>>,
    /// Skin used by the current run (resolved from `skin` at init).
    pub skin_used: f64,

    /// Steps since the last build.
    pub ago: i64,
    /// Builds in the current run (thermo `nbuild`); the setup build is not counted.
    pub nbuild: i64,
    /// Dangerous builds in the current run (thermo `ndanger`).
    pub ndanger: i64,
    /// Step of the last build.
    pub lastcall: i64,
    /// Positions at the last build, for the distance check.
    pub xhold: Vec<Vec3>,
    pub boxlo_hold: Vec3,
    pub boxhi_hold: Vec3,
    /// The box can change (shrink-wrapped faces): the trigger distance shrinks with it.
    pub boxcheck: bool,

    /// The pair list (empty without a pair style).
    pub list: NeighList,
    /// The active bonds, rebuilt at every build.
    pub bondlist: Vec<BondEntry>,
    /// Per-bond separation, force factor and energy of the last bond compute (kept
    /// so that a step allocates nothing).
    pub bond_terms: Vec<Option<(crate::system::Vec3, f64, f64)>>,
    /// Each owned atom's bonds of `bondlist`, in list order (made with it), for the
    /// parallel force sums of the bond compute.
    pub bond_ends: BondEnds,
    /// A fix asked for a rebuild on this step (LAMMPS's `next_reneighbor` of a fix
    /// with `force_reneighbor`, e.g. fix bond/break after a break); -1: none.
    pub force_rebuild_at: i64,
    /// Number of LAMMPS's ghost atoms at the last build (`None`: not counted yet,
    /// see [`Neighbor::ghost_count`]).
    pub nghost: Option<usize>,
    /// LAMMPS-order ghosts of the last build (used by the bond compute).
    pub comm: super::comm::Comm,
    /// vest as the ghosts (periodic images) carry it, when it differs from the owners'
    /// current vest: at run setup LAMMPS's ghosts hold the vest copied by `borders()`,
    /// before fix sph's `setup_pre_force` sets vest = v. `None`: images see `atoms.vest`.
    pub vest_ghost: Option<Vec<Vec3>>,
    /// The in-cutoff pairs of the current force evaluation (see [`TightList`]).
    pub tight: TightList,
    /// The half list's pairs within the force cutoffs plus an inner skin, for the
    /// pair styles that ask for it (see [`super::inner`]).
    pub inner: super::inner::Inner,
    /// The pair style's half list is derived from a full list (sph/rhosum under
    /// hybrid): LAMMPS then keeps a pair with a periodic image on the side where the
    /// image lies above (z, y, x) the owned atom; otherwise the half/bin/newton stencil
    /// rule decides (see [`Neighbor::ghost_is_j`]).
    pub halffull: bool,

    /// `thermo_modify lost` policy (set by the output layer).
    pub lost_policy: LostPolicy,
    /// `thermo_modify lostbond` policy.
    pub lostbond_policy: LostPolicy,
    /// Atoms dropped (outside fixed boundaries) since the last [`check_lost`].
    pub nlost_pending: usize,
    /// Atoms dropped in total.
    pub nlost_total: usize,
    /// A lost-atom warning was printed already (warn policy prints it once).
    pub lost_warned: bool,

    /// The box before the first shrink-wrap reset (used when `Domain::minlo/minhi` are
    /// not set), for the `s`/`m` margins and minimum extents.
    pub box0: Option<(Vec3, Vec3)>,
    /// Next step at which atoms are sorted (LAMMPS's `atom->nextsort`).
    pub nextsort: i64,
    /// Signature of the last printed "Neighbor list info" block (printed again only
    /// when it changes).
    pub info_printed: Option<String>,
}

impl Default for Neighbor {
    fn default() -> Self {
        Neighbor {
            skin: None,
            style: "bin".into(),
            every: 1,
            delay: 0,
            check: true,
            once: false,
            one: 2000,
            page: 100000,
            comm_cutoff: 0.0,
            comm_vel: false,
            binsize_user: 0.0,
            exclude: Exclusions::default(),
            cutneighmax: 0.0,
            cutneighmin: 0.0,
            cutghost: 0.0,
            cutneighsq: Vec::new(),
            skin_used: 0.0,
            ago: -1,
            nbuild: 0,
            ndanger: 0,
            lastcall: -1,
            xhold: Vec::new(),
            boxlo_hold: Vec3::zeros(),
            boxhi_hold: Vec3::zeros(),
            boxcheck: false,
            list: NeighList::default(),
            bondlist: Vec::new(),
            bond_terms: Vec::new(),
            bond_ends: BondEnds::default(),
            force_rebuild_at: -1,
            nghost: None,
            comm: Default::default(),
            vest_ghost: None,
            tight: TightList::default(),
            inner: Default::default(),
            halffull: false,
            lost_policy: LostPolicy::Error,
            lostbond_policy: LostPolicy::Error,
            nlost_pending: 0,
            nlost_total: 0,
            lost_warned: false,
            box0: None,
            nextsort: 0,
            info_printed: None,
        }
    }
}

/// Coordinates `b` lie above `a` in LAMMPS's (z, y, x) order (x equal counts).
fn above(a: &Vec3, b: &Vec3) -> bool {
    if b.z != a.z {
        return b.z > a.z;
    }
    if b.y != a.y {
        return b.y > a.y;
    }
    b.x >= a.x
}

/// For a pair of owned atom at `xi` and the periodic image at `xj`: true when LAMMPS's
/// half list stores it as (i, ghost j), false when as (j, ghost i). `bins` is
/// `Some` for the half/bin/newton stencil rule, `None` for the half-from-full rule.
pub fn ghost_is_j(bins: Option<&super::lmplist::Bins>, xi: &Vec3, xj: &Vec3) -> bool {
    if let Some(b) = bins {
        let (ci, cj) = (b.coord(xi), b.coord(xj));
        let ki = [ci[2], ci[1], ci[0]];
        let kj = [cj[2], cj[1], cj[0]];
        if ki != kj {
            return kj > ki;
        }
    }
    above(xi, xj)
}

impl Neighbor {
    /// LAMMPS's `Neighbor::decide()`: called once per step after initial_integrate;
    /// true when the lists must be rebuilt this step. `x` are the current positions,
    /// `boxlo/boxhi` the current box.
    pub fn decide(&mut self, x: &[Vec3], boxlo: &Vec3, boxhi: &Vec3) -> bool {
        self.ago += 1;
        if self.ago >= self.delay && self.ago % self.every.max(1) == 0 {
            if self.once {
                return false;
            }
            if !self.check {
                return true;
            }
            self.check_distance(x, boxlo, boxhi)
        } else {
            false
        }
    }

    /// The skin/2 displacement test, with dangerous-build counting.
    fn check_distance(&mut self, x: &[Vec3], boxlo: &Vec3, boxhi: &Vec3) -> bool {
        let xlen = x.len();
        let deltasq = if self.boxcheck {
            let d1 = (boxlo - self.boxlo_hold).norm();
            let d2 = (boxhi - self.boxhi_hold).norm();
            let delta = (0.5 * (self.skin_used - (d1 + d2))).max(0.0);
            delta * delta
        } else {
            0.25 * self.skin_used * self.skin_used
        };
        // per chunk a branch-free pass (it vectorises; rayon's `any` tested its stop
        // flag atom by atom), the chunks in parallel from PAR_STREAM atoms
        use rayon::prelude::*;
        const CHUNK: usize = 4096;
        let moved = |xs: &[Vec3], hs: &[Vec3]| {
            xs.iter().zip(hs).fold(false, |m, (xi, xh)| {
                m | ((xi - xh).norm_squared() > deltasq)
            })
        };
        let n = x.len().min(self.xhold.len());
        let (x, xh) = (&x[..n], &self.xhold[..n]);
        let mut flag = if n < crate::system::PAR_STREAM {
            x.chunks(CHUNK)
                .zip(xh.chunks(CHUNK))
                .any(|(a, b)| moved(a, b))
        } else {
            x.par_chunks(CHUNK)
                .zip(xh.par_chunks(CHUNK))
                .any(|(a, b)| moved(a, b))
        };
        // atoms added since the last build (no hold position) force a rebuild
        if n != self.xhold.len() || n != xlen {
            flag = true;
        }
        if flag && self.ago == self.every.max(self.delay) {
            self.ndanger += 1;
        }
        flag
    }

    /// Number of LAMMPS's ghost atoms at the last build, counted from the positions
    /// and box of that build when the build did not count them.
    pub fn ghost_count(&mut self, domain: &crate::system::Domain) -> usize {
        if let Some(n) = self.nghost {
            return n;
        }
        let mut d = domain.clone();
        d.boxlo = self.boxlo_hold;
        d.boxhi = self.boxhi_hold;
        let c = super::comm::Comm::borders_of(&self.xhold, &d, self.cutghost, false);
        self.nghost = Some(c.nghost());
        c.nghost()
    }

    /// Record a build: reset `ago`, remember positions and box for the next check.
    pub fn mark_built(&mut self, step: i64, x: &[Vec3], boxlo: &Vec3, boxhi: &Vec3) {
        self.ago = 0;
        self.lastcall = step;
        self.xhold.clear();
        self.xhold.extend_from_slice(x);
        self.boxlo_hold = *boxlo;
        self.boxhi_hold = *boxhi;
    }
}

/// The list cutoff² of type pair (a, b) in a `cutneighsq` table
/// ([`Neighbor::cutneighsq`]); 0 (no pair) outside it.
#[inline]
pub fn type_pair_cutsq(cutneighsq: &[Vec<f64>], a: usize, b: usize) -> f64 {
    cutneighsq
        .get(a)
        .and_then(|r| r.get(b))
        .copied()
        .unwrap_or(0.0)
}

/// Called by thermo output (LAMMPS's `Thermo::lost_check`): reports atoms lost since
/// the last call according to `lost_policy`: an ERROR `Lost atoms: original N current
/// M`, a WARNING (printed once), or nothing.
pub fn check_lost(sim: &mut crate::sim::Sim) -> crate::error::Result<()> {
    let n = sim.neighbor.nlost_pending;
    if n == 0 {
        return Ok(());
    }
    let cur = sim.atoms.len();
    let orig = cur + n;
    sim.neighbor.nlost_pending = 0;
    match sim.neighbor.lost_policy {
        LostPolicy::Error => crate::bail!("Lost atoms: original {orig} current {cur}"),
        LostPolicy::Warn => {
            if !sim.neighbor.lost_warned {
                sim.neighbor.lost_warned = true;
                sim.warning(&format!("Lost atoms: original {orig} current {cur}"));
            }
            Ok(())
        }
        LostPolicy::Ignore => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A list with periodic images, an atom with its own image, a special pair and
    /// atoms without neighbours, in the pushed (one array) and the segmented form.
    fn lists() -> Vec<NeighList> {
        let n = 2 * NeighList::SEGMENT + 5;
        let e = |j: usize, shift: u16, special: u8| NeighEntry {
            j: j as u32,
            shift,
            special,
        };
        let per_atom = |i: usize| -> Vec<NeighEntry> {
            match i % 4 {
                0 => vec![],
                1 => vec![e((i + 1) % n, 0, 0), e(i, 3, 0), e((i + 7) % n, 1, 2)],
                2 => vec![e((i + 2) % n, 0, 1)],
                _ => (0..9)
                    .map(|k| e((i + k + 1) % n, (k % 4) as u16, 0))
                    .collect(),
            }
        };
        let mut flat = NeighList {
            shifts: vec![Vec3::zeros(); 4],
            offsets: vec![0],
            ..Default::default()
        };
        let mut seg = flat.clone();
        for i in 0..n {
            flat.entries.extend(per_atom(i));
            flat.offsets.push(flat.entries.len());
        }
        let mut buf = Vec::new();
        for i in 0..n {
            buf.extend(per_atom(i));
            let base = seg.offsets[(i / NeighList::SEGMENT) * NeighList::SEGMENT];
            seg.offsets.push(base + buf.len());
            if (i + 1) % NeighList::SEGMENT == 0 || i + 1 == n {
                seg.segments.push(std::mem::take(&mut buf));
            }
        }
        vec![flat, seg]
    }

    /// `entries_mut` points at each atom's own entries (both storage forms; none for
    /// an atom outside the list), and `pairs` gives the first `count[i]` of them,
    /// clamped to the atom's entries.
    #[test]
    fn entries_mut_and_tight_pairs() {
        for mut list in lists() {
            let n = list.inum();
            let w = list.entries_mut();
            for i in 0..n {
                let (p, len) = unsafe { w.atom(&list, i) };
                let e = list.neighbors(i);
                assert_eq!(len, e.len());
                if len > 0 {
                    assert_eq!(p as *const NeighEntry, e.as_ptr());
                }
            }
            assert_eq!(unsafe { w.atom(&list, n) }.1, 0);
            assert!(unsafe { w.atom(&NeighList::default(), 0) }.0.is_null());
            let tight = TightList {
                neval: 1,
                cutsq: 1.0,
                count: (0..n as u32).map(|i| i % 3).collect(),
            };
            for i in 0..n {
                let all = list.neighbors(i);
                let c = (i % 3).min(all.len());
                assert_eq!(list.pairs(Some(&tight), i), &all[..c]);
                assert_eq!(list.pairs(None, i), all);
            }
            // an atom past the counts, and an empty list
            assert!(list.pairs(Some(&TightList::default()), 1).is_empty());
            assert!(NeighList::default().pairs(Some(&tight), 0).is_empty());
        }
    }

    #[test]
    fn decide_every_delay_check() {
        let mut n = Neighbor {
            skin_used: 0.2,
            ..Default::default()
        };
        let lo = Vec3::zeros();
        let hi = Vec3::new(1.0, 1.0, 1.0);
        let x0 = vec![Vec3::zeros()];
        n.mark_built(0, &x0, &lo, &hi);
        // not moved: no rebuild
        assert!(!n.decide(&x0, &lo, &hi));
        // moved more than skin/2 at ago == 2 (not dangerous with every 1 delay 0)
        let x1 = vec![Vec3::new(0.11, 0.0, 0.0)];
        assert!(n.decide(&x1, &lo, &hi));
        assert_eq!(n.ndanger, 0);
        n.mark_built(2, &x1, &lo, &hi);
        // first check after a build is the dangerous one
        let x2 = vec![Vec3::new(0.3, 0.0, 0.0)];
        assert!(n.decide(&x2, &lo, &hi));
        assert_eq!(n.ndanger, 1);
        // delay and every
        n.mark_built(3, &x2, &lo, &hi);
        n.every = 2;
        n.delay = 4;
        let x3 = vec![Vec3::new(1.0, 0.0, 0.0)];
        assert!(!n.decide(&x3, &lo, &hi)); // ago 1
        assert!(!n.decide(&x3, &lo, &hi)); // ago 2 < delay
        assert!(!n.decide(&x3, &lo, &hi)); // ago 3
        assert!(n.decide(&x3, &lo, &hi)); // ago 4
        assert_eq!(n.ndanger, 2);
        n.check = false;
        n.mark_built(7, &x3, &lo, &hi);
        n.delay = 0;
        assert!(!n.decide(&x3, &lo, &hi)); // ago 1, odd
        assert!(n.decide(&x3, &lo, &hi)); // ago 2
    }
}

/// The errors of LAMMPS's `NBinStandard::setup_bins` (neighbor style bin), checked
/// where LAMMPS sets up its bins (run setup, and each rebuild of a changing box):
/// a domain of more than `INT_MAX` bins along a side, bins much smaller than the
/// cutoff (a box far thinner than the cutoff), more than `INT_MAX` bins in all.
/// rlmp's own lists bin differently; these keep its verdicts LAMMPS's.
pub fn check_bins(sim: &crate::sim::Sim) -> crate::error::Result<()> {
    let nb = &sim.neighbor;
    if nb.style != "bin" {
        return Ok(());
    }
    let dom = &sim.domain;
    let prd = dom.prd();
    let three = dom.dimension == 3;
    let mut optimal = if nb.binsize_user > 0.0 {
        nb.binsize_user
    } else {
        0.5 * nb.cutneighmax
    };
    if optimal == 0.0 {
        optimal = prd.x;
    }
    let inv = 1.0 / optimal;
    let max = i32::MAX as f64;
    if (0..3).any(|d| !(prd[d] * inv <= max)) {
        crate::bail!("Domain too large for neighbor bins");
    }
    let mut mbins = 1.0;
    for d in 0..3 {
        // a 2d box has one bin in z, whose size LAMMPS checks too
        let nbin = if d == 2 && !three {
            1.0
        } else {
            (prd[d] * inv).trunc().max(1.0)
        };
        let bininv = nbin / prd[d];
        if optimal * bininv > 100.0 {
            crate::bail!("Cannot use neighbor bins - box size << cutoff");
        }
        if d == 2 && !three {
            continue;
        }
        // lowest and highest bins a ghost atom can be in, one more each side
        const SMALL: f64 = 1.0e-6;
        let clo = dom.boxlo[d] - nb.cutghost - SMALL * prd[d];
        let mut lo = ((clo - dom.boxlo[d]) * bininv).trunc();
        if clo < dom.boxlo[d] {
            lo -= 1.0;
        }
        let chi = dom.boxhi[d] + nb.cutghost + SMALL * prd[d];
        let hi = ((chi - dom.boxlo[d]) * bininv).trunc();
        mbins *= (hi + 1.0) - (lo - 1.0) + 1.0;
    }
    if !(mbins <= max) {
        crate::bail!("Too many neighbor bins");
    }
    Ok(())
}
