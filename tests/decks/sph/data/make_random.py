#!/usr/bin/env python3
"""Write the disordered SPH configurations read by inputs/sph/step_*.in.

Jittered lattices (so no two particles are very close) with random types,
densities, energies, heat capacities and velocities; fixed seeds, so running
this again rewrites the same files.  Usage: python3 make_random.py (in this
directory).
"""
import random


def write(name, dim, n, lengths, ntypes, seed, masses):
    rng = random.Random(seed)
    a = [lengths[d] / n[d] for d in range(3)]
    atoms = []
    tag = 0
    for k in range(n[2] if dim == 3 else 1):
        for j in range(n[1]):
            for i in range(n[0]):
                tag += 1
                idx = (i, j, k)
                x = [(idx[d] + 0.5 + rng.uniform(-0.3, 0.3)) * a[d] for d in range(dim)]
                if dim == 2:
                    x.append(0.0)
                t = rng.randint(1, ntypes)
                rho = rng.uniform(0.9, 1.1)
                e = rng.uniform(1.0, 2.0)
                cv = rng.uniform(1.0, 2.0)
                v = [rng.uniform(-0.5, 0.5) for _ in range(dim)]
                if dim == 2:
                    v.append(0.0)
                atoms.append((tag, t, rho, e, cv, x, v))
    with open(name, "w") as f:
        f.write(f"# disordered SPH configuration (make_random.py, seed {seed})\n\n")
        f.write(f"{len(atoms)} atoms\n{ntypes} atom types\n\n")
        for d, ax in enumerate("xyz"):
            lo, hi = (0.0, lengths[d]) if (dim == 3 or d < 2) else (-0.5, 0.5)
            f.write(f"{lo!r} {hi!r} {ax}lo {ax}hi\n")
        f.write("\nMasses\n\n")
        for t in range(1, ntypes + 1):
            f.write(f"{t} {masses[t - 1]!r}\n")
        f.write("\nAtoms # sph\n\n")
        for tag, t, rho, e, cv, x, v in atoms:
            f.write(f"{tag} {t} {rho!r} {e!r} {cv!r} {x[0]!r} {x[1]!r} {x[2]!r}\n")
        f.write("\nVelocities\n\n")
        for tag, t, rho, e, cv, x, v in atoms:
            f.write(f"{tag} {v[0]!r} {v[1]!r} {v[2]!r}\n")


write("random3d.data", 3, (7, 6, 6), (7.0, 6.0, 6.0), 3, 20251, (1.0, 1.2, 0.8))
write("random2d.data", 2, (16, 14, 1), (16.0, 14.0, 1.0), 3, 20252, (1.0, 1.2, 0.8))
# A box smaller than the cutoff: each atom meets several images of its neighbours
# and of itself.
write("tiny3d.data", 3, (3, 2, 2), (3.0, 2.0, 2.0), 2, 20253, (1.0, 1.5))
# Half the spacing of random3d.data, for sph/lj with h = 1.5**(-1/6) (where its
# long-range correction vanishes).
write("dense3d.data", 3, (7, 6, 6), (3.5, 3.0, 3.0), 2, 20254, (0.125, 0.15))
