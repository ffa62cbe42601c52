//! The inner list: the pairs of the half list that lie within their type pair's force
//! cutoff plus a small inner skin, so that a pair kernel that would otherwise walk the
//! whole half list (force cutoff + the deck's skin: 25-45 % of its pairs lie in the
//! skin at the thesis decks' cutoffs) visits only those.
//!
//! The half list itself is rebuilt on LAMMPS's schedule (the deck's skin, `neigh_modify`;
//! wrapping, sorting and output depend on it); the inner list is filtered from it again
//! whenever the half list was rebuilt or some atom has moved more than half the inner
//! skin since the last filtering. Then every pair within its force cutoff is in the
//! inner list (each of its two atoms moved less than half the inner skin), so a kernel
//! that adds exact zeros for pairs outside the cutoff gives the same sums over the
//! inner list as over the half list, up to the grouping of its SIMD lanes (round-off).
//! The pairs keep the half list's order, and the filtering is the same for any number
//! of threads.

use super::neighbor::{NeighEntry, NeighList};
use crate::system::Vec3;

/// Inner skin as a fraction of the deck's skin.
pub const INNER_SKIN_FRACTION: f64 = 0.3;

/// A kernel's cost per visited pair over the filter's cost per half-list pair (the
/// SPH force kernels against a distance test, measured on the thesis decks).
const KERNEL_OVER_FILTER: f64 = 1.5;

/// The inner list and what decides when it is filtered again.
#[derive(Debug, Clone, Default)]
pub struct Inner {
    /// A pair style used it in the last force evaluation: it is filtered (when
    /// needed) before the next one. A style sets this each time it uses the list.
    pub wanted: bool,
    /// The filtered pairs (segments like the half list's; shifts copied).
    pub list: NeighList,
    /// Positions at the last filtering.
    x0: Vec<Vec3>,
    /// Stamp of the half list it was filtered from.
    from: u64,
    /// Force evaluation it was last checked for (`Force::neval`).
    neval: u64,
    /// Filterings so far (for tests and statistics).
    pub filterings: u64,
    /// Force evaluations since the last filtering.
    since: u64,
    /// Inner pairs over half-list pairs at the last filtering.
    ratio: f64,
    /// The inner list is in use until the half list is rebuilt (it is switched off
    /// when filtering costs more than the kernels save, see [`Inner::refresh`]).
    on: bool,
}

impl Inner {
    /// The inner list when it was checked for force evaluation `neval` of the half
    /// list `list` (else `None`: use the half list).
    pub fn get(&self, list: &NeighList, neval: u64) -> Option<&NeighList> {
        (self.on && self.neval == neval && self.from == list.stamp && list.stamp != 0)
            .then_some(&self.list)
    }

    /// Before force evaluation `neval`: filter the inner list again from `list` when
    /// the half list was rebuilt or an atom of `x` moved more than half the inner skin
    /// (`skin` is the deck's skin, `cutneighsq` the half list's per type pair
    /// (cut + skin)², `typ` the atoms' types).
    pub fn refresh(
        &mut self,
        list: &NeighList,
        x: &[Vec3],
        typ: &[i32],
        cutneighsq: &[Vec<f64>],
        skin: f64,
        neval: u64,
    ) {
        self.neval = 0;
        if list.stamp == 0 || skin <= 0.0 || list.inum() > x.len() {
            return;
        }
        let inner = INNER_SKIN_FRACTION * skin;
        let half = 0.5 * inner;
        let moved = || {
            use rayon::prelude::*;
            x.par_iter()
                .with_min_len(8192)
                .zip(self.x0.par_iter())
                .any(|(a, b)| (a - b).norm_squared() > half * half)
        };
        let pays =
            |since: u64, ratio: f64| since as f64 * KERNEL_OVER_FILTER * (1.0 - ratio) >= 1.0;
        if self.from != list.stamp || self.x0.len() != x.len() {
            // a new half list: filter, unless over the last interval the kernels saved
            // less than a filtering costs (then the half list until the next rebuild)
            self.from = list.stamp;
            self.on = self.filterings == 0 || pays(self.since, self.ratio);
            if !self.on {
                self.since = 1;
                return;
            }
        } else if !self.on || !moved() {
            self.since += 1;
            self.neval = neval;
            return;
        } else if !pays(self.since, self.ratio) {
            // due again, but the kernels saved less over the last interval than a
            // filtering costs (fast atoms, a thin skin): the half list until the next
            // rebuild
            self.on = false;
            return;
        }
        self.filter(list, x, typ, cutneighsq, skin, inner);
        self.from = list.stamp;
        self.ratio = self.list.total() as f64 / list.total().max(1) as f64;
        self.since = 1;
        self.neval = neval;
    }

    /// Keep the pairs of `list` within (cut + inner)² of their type pair.
    fn filter(
        &mut self,
        list: &NeighList,
        x: &[Vec3],
        typ: &[i32],
        cutneighsq: &[Vec<f64>],
        skin: f64,
        inner: f64,
    ) {
        use rayon::prelude::*;
        self.filterings += 1;
        self.x0.clear();
        self.x0.extend_from_slice(x);
        let nt = cutneighsq.len();
        // (cut + inner)² per type pair, flattened; 0 where the types do not interact
        let cut: Vec<f64> = cutneighsq
            .iter()
            .flat_map(|row| row.iter())
            .map(|&c| {
                if c > 0.0 {
                    let r = (c.sqrt() - skin + inner).max(0.0);
                    r * r
                } else {
                    0.0
                }
            })
            .collect();
        let n = list.inum();
        let out = &mut self.list;
        out.stamp = list.stamp;
        out.shifts.clear();
        out.shifts.extend_from_slice(&list.shifts);
        out.entries.clear();
        out.offsets.clear();
        out.offsets.push(0);
        const BLOCK: usize = NeighList::SEGMENT;
        let nblk = n.div_ceil(BLOCK);
        let mut segs = std::mem::take(&mut out.segments);
        segs.resize_with(nblk, Vec::new);
        segs.truncate(nblk);
        let shifts = &list.shifts;
        let tclamp = |t: i32| (t.max(0) as usize).min(nt.saturating_sub(1));
        let counts: Vec<Vec<usize>> = segs
            .par_iter_mut()
            .enumerate()
            .map(|(blk, ents)| {
                let lo = blk * BLOCK;
                let hi = (lo + BLOCK).min(n);
                ents.clear();
                let mut counts = Vec::with_capacity(hi - lo);
                for i in lo..hi {
                    let xi = x[i];
                    let row = &cut[tclamp(typ[i]) * nt..];
                    ents.extend(list.neighbors(i).iter().filter(|e: &&NeighEntry| {
                        let j = e.j as usize;
                        let (Some(xj), Some(s)) = (x.get(j), shifts.get(e.shift as usize)) else {
                            return true;
                        };
                        let c = row[tclamp(typ.get(j).copied().unwrap_or(0))];
                        (xi - xj - s).norm_squared() <= c
                    }));
                    counts.push(ents.len());
                }
                if ents.capacity() > ents.len() + ents.len() / 4 + 64 {
                    ents.shrink_to(ents.len() + ents.len() / 16);
                }
                counts
            })
            .collect();
        let mut base = 0;
        for (c, ents) in counts.iter().zip(&segs) {
            out.offsets.extend(c.iter().map(|c| base + c));
            base += ents.len();
        }
        out.segments = segs;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// After moves below half the inner skin the inner list holds every pair within
    /// the force cutoff; a larger move makes it filter again.
    #[test]
    fn holds_every_pair_within_the_cutoff() {
        let n = 3000;
        let mut s = 12345u64;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let l = 10.0;
        let x: Vec<Vec3> = (0..n)
            .map(|_| Vec3::new(rnd() * l, rnd() * l, rnd() * l))
            .collect();
        let typ: Vec<i32> = (0..n).map(|k| 1 + (k % 2) as i32).collect();
        let (cut, skin) = (1.0, 0.4);
        let cutneighsq = vec![
            vec![0.0; 3],
            vec![0.0, (cut + skin) * (cut + skin), 1.96],
            vec![0.0, 1.96, 1.96],
        ];
        let mut list = NeighList::default();
        list.shifts = vec![Vec3::zeros()];
        list.stamp = 7;
        list.offsets.push(0);
        for i in 0..n {
            for j in i + 1..n {
                let c = cutneighsq[typ[i] as usize][typ[j] as usize];
                if (x[i] - x[j]).norm_squared() < c {
                    list.entries.push(NeighEntry {
                        j: j as u32,
                        shift: 0,
                        special: 0,
                    });
                }
            }
            list.offsets.push(list.entries.len());
        }
        let mut inner = Inner::default();
        inner.refresh(&list, &x, &typ, &cutneighsq, skin, 1);
        assert_eq!(inner.filterings, 1);
        assert!(inner.get(&list, 1).is_some() && inner.get(&list, 2).is_none());
        assert!(inner.list.total() < list.total());
        let step = 0.49 * INNER_SKIN_FRACTION * skin / 3f64.sqrt();
        let y: Vec<Vec3> = x
            .iter()
            .map(|p| {
                p + Vec3::new(
                    step * (rnd() - 0.5) * 2.0,
                    step * (rnd() - 0.5) * 2.0,
                    step * (rnd() - 0.5) * 2.0,
                )
            })
            .collect();
        inner.refresh(&list, &y, &typ, &cutneighsq, skin, 2);
        assert_eq!(inner.filterings, 1, "small moves keep the list");
        let il = inner.get(&list, 2).unwrap();
        for i in 0..n {
            let kept: Vec<u32> = il.neighbors(i).iter().map(|e| e.j).collect();
            for e in list.neighbors(i) {
                let j = e.j as usize;
                let c = cutneighsq[typ[i] as usize][typ[j] as usize].sqrt() - skin;
                if (y[i] - y[j]).norm() < c {
                    assert!(
                        kept.contains(&e.j),
                        "pair {i}-{j} within the cutoff is missing"
                    );
                }
            }
        }
        let mut z = y.clone();
        z[5].x += INNER_SKIN_FRACTION * skin;
        inner.refresh(&list, &z, &typ, &cutneighsq, skin, 3);
        assert_eq!(inner.filterings, 2, "a large move filters again");
        assert!(inner.get(&list, 3).is_some());
        // a skin so thin that the inner list saves next to nothing, and atoms that
        // move beyond it at once: the half list is used until the next rebuild
        let mut thin = Inner::default();
        thin.refresh(&list, &x, &typ, &cutneighsq, 0.01, 1);
        assert!(thin.get(&list, 1).is_some());
        thin.refresh(&list, &z, &typ, &cutneighsq, 0.01, 2);
        assert!(thin.get(&list, 2).is_none(), "switched off");
        assert_eq!(thin.filterings, 1);
        list.stamp = 8;
        thin.refresh(&list, &z, &typ, &cutneighsq, 0.01, 3);
        assert!(
            thin.get(&list, 3).is_none(),
            "a rebuild after a short interval: still off"
        );
        // after a long interval it is tried again
        for k in 4..2000 {
            thin.refresh(&list, &z, &typ, &cutneighsq, 0.01, k);
        }
        list.stamp = 9;
        thin.refresh(&list, &z, &typ, &cutneighsq, 0.01, 2000);
        assert!(
            thin.get(&list, 2000).is_some(),
            "on again after a long interval"
        );
    }
}
