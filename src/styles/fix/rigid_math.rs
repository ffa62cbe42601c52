//! Quaternion and rotation helpers of the rigid-body fixes, in LAMMPS's `MathExtra`
//! and `MathEigen::jacobi3` operation order (so that results agree to the last bit
//! where the inputs do).

// Index loops mirror LAMMPS's per-body and per-component loops (same operation order).
#![allow(clippy::needless_range_loop)]

/// A 3-vector as LAMMPS stores it (`double[3]`).
pub type V3 = [f64; 3];
/// A quaternion (w, i, j, k).
pub type Q4 = [f64; 4];

/// `ans = [ex ey ez] v` (the columns are ex, ey, ez).
#[inline]
pub fn matvec_cols(ex: &V3, ey: &V3, ez: &V3, v: &V3) -> V3 {
    [
        ex[0] * v[0] + ey[0] * v[1] + ez[0] * v[2],
        ex[1] * v[0] + ey[1] * v[1] + ez[1] * v[2],
        ex[2] * v[0] + ey[2] * v[1] + ez[2] * v[2],
    ]
}

/// `ans = [ex ey ez]^T v`.
#[inline]
pub fn transpose_matvec_cols(ex: &V3, ey: &V3, ez: &V3, v: &V3) -> V3 {
    [
        ex[0] * v[0] + ex[1] * v[1] + ex[2] * v[2],
        ey[0] * v[0] + ey[1] * v[1] + ey[2] * v[2],
        ez[0] * v[0] + ez[1] * v[1] + ez[2] * v[2],
    ]
}

/// `ans = m v`.
#[inline]
pub fn matvec(m: &[V3; 3], v: &V3) -> V3 {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

/// `ans = m^T v`.
#[inline]
pub fn transpose_matvec(m: &[V3; 3], v: &V3) -> V3 {
    [
        m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
        m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
        m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2],
    ]
}

/// Normalise a quaternion (`MathExtra::qnormalize`).
#[inline]
pub fn qnormalize(q: &mut Q4) {
    let norm = 1.0 / (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    for c in q.iter_mut() {
        *c *= norm;
    }
}

/// `c = (0, a) * b`, vector times quaternion (`MathExtra::vecquat`).
#[inline]
pub fn vecquat(a: &V3, b: &Q4) -> Q4 {
    [
        -a[0] * b[1] - a[1] * b[2] - a[2] * b[3],
        b[0] * a[0] + a[1] * b[3] - a[2] * b[2],
        b[0] * a[1] + a[2] * b[1] - a[0] * b[3],
        b[0] * a[2] + a[0] * b[2] - a[1] * b[1],
    ]
}

/// `c = a * (0, b)`, quaternion times vector (`MathExtra::quatvec`).
#[inline]
pub fn quatvec(a: &Q4, b: &V3) -> Q4 {
    [
        -a[1] * b[0] - a[2] * b[1] - a[3] * b[2],
        a[0] * b[0] + a[2] * b[2] - a[3] * b[1],
        a[0] * b[1] + a[3] * b[0] - a[1] * b[2],
        a[0] * b[2] + a[1] * b[1] - a[2] * b[0],
    ]
}

/// `c = inv(a) * b`, the vector part (`MathExtra::invquatvec`).
#[inline]
pub fn invquatvec(a: &Q4, b: &Q4) -> V3 {
    [
        -a[1] * b[0] + a[0] * b[1] + a[3] * b[2] - a[2] * b[3],
        -a[2] * b[0] - a[3] * b[1] + a[0] * b[2] + a[1] * b[3],
        -a[3] * b[0] + a[2] * b[1] - a[1] * b[2] + a[0] * b[3],
    ]
}

/// Rotation matrix of a unit quaternion (`MathExtra::quat_to_mat`).
pub fn quat_to_mat(q: &Q4) -> [V3; 3] {
    let w2 = q[0] * q[0];
    let i2 = q[1] * q[1];
    let j2 = q[2] * q[2];
    let k2 = q[3] * q[3];
    let twoij = 2.0 * q[1] * q[2];
    let twoik = 2.0 * q[1] * q[3];
    let twojk = 2.0 * q[2] * q[3];
    let twoiw = 2.0 * q[1] * q[0];
    let twojw = 2.0 * q[2] * q[0];
    let twokw = 2.0 * q[3] * q[0];
    [
        [w2 + i2 - j2 - k2, twoij - twokw, twojw + twoik],
        [twoij + twokw, w2 - i2 + j2 - k2, twojk - twoiw],
        [twoik - twojw, twojk + twoiw, w2 - i2 - j2 + k2],
    ]
}

/// Space-frame principal axes of a quaternion (`MathExtra::q_to_exyz`).
pub fn q_to_exyz(q: &Q4) -> (V3, V3, V3) {
    let ex = [
        q[0] * q[0] + q[1] * q[1] - q[2] * q[2] - q[3] * q[3],
        2.0 * (q[1] * q[2] + q[0] * q[3]),
        2.0 * (q[1] * q[3] - q[0] * q[2]),
    ];
    let ey = [
        2.0 * (q[1] * q[2] - q[0] * q[3]),
        q[0] * q[0] - q[1] * q[1] + q[2] * q[2] - q[3] * q[3],
        2.0 * (q[2] * q[3] + q[0] * q[1]),
    ];
    let ez = [
        2.0 * (q[1] * q[3] + q[0] * q[2]),
        2.0 * (q[2] * q[3] - q[0] * q[1]),
        q[0] * q[0] - q[1] * q[1] - q[2] * q[2] + q[3] * q[3],
    ];
    (ex, ey, ez)
}

/// Unit quaternion of the rotation whose columns are ex, ey, ez
/// (`MathExtra::exyz_to_q`).
pub fn exyz_to_q(ex: &V3, ey: &V3, ez: &V3) -> Q4 {
    let q0sq = 0.25 * (ex[0] + ey[1] + ez[2] + 1.0);
    let q1sq = q0sq - 0.5 * (ey[1] + ez[2]);
    let q2sq = q0sq - 0.5 * (ex[0] + ez[2]);
    let q3sq = q0sq - 0.5 * (ex[0] + ey[1]);
    let mut q = [0.0; 4];
    if q0sq >= 0.25 {
        q[0] = q0sq.sqrt();
        q[1] = (ey[2] - ez[1]) / (4.0 * q[0]);
        q[2] = (ez[0] - ex[2]) / (4.0 * q[0]);
        q[3] = (ex[1] - ey[0]) / (4.0 * q[0]);
    } else if q1sq >= 0.25 {
        q[1] = q1sq.sqrt();
        q[0] = (ey[2] - ez[1]) / (4.0 * q[1]);
        q[2] = (ey[0] + ex[1]) / (4.0 * q[1]);
        q[3] = (ex[2] + ez[0]) / (4.0 * q[1]);
    } else if q2sq >= 0.25 {
        q[2] = q2sq.sqrt();
        q[0] = (ez[0] - ex[2]) / (4.0 * q[2]);
        q[1] = (ey[0] + ex[1]) / (4.0 * q[2]);
        q[3] = (ez[1] + ey[2]) / (4.0 * q[2]);
    } else if q3sq >= 0.25 {
        q[3] = q3sq.sqrt();
        q[0] = (ex[1] - ey[0]) / (4.0 * q[3]);
        q[1] = (ez[0] + ex[2]) / (4.0 * q[3]);
        q[2] = (ez[1] + ey[2]) / (4.0 * q[3]);
    }
    qnormalize(&mut q);
    q
}

/// Space-frame angular velocity from angular momentum, principal axes and moments
/// (`MathExtra::angmom_to_omega`); a zero moment gives no rotation about its axis.
pub fn angmom_to_omega(m: &V3, ex: &V3, ey: &V3, ez: &V3, idiag: &V3) -> V3 {
    let mut wbody = [0.0; 3];
    let axes = [ex, ey, ez];
    for k in 0..3 {
        wbody[k] = if idiag[k] == 0.0 {
            0.0
        } else {
            (m[0] * axes[k][0] + m[1] * axes[k][1] + m[2] * axes[k][2]) / idiag[k]
        };
    }
    [
        wbody[0] * ex[0] + wbody[1] * ey[0] + wbody[2] * ez[0],
        wbody[0] * ex[1] + wbody[1] * ey[1] + wbody[2] * ez[1],
        wbody[0] * ex[2] + wbody[1] * ey[2] + wbody[2] * ez[2],
    ]
}

/// Angular velocity from angular momentum and orientation (`MathExtra::mq_to_omega`).
pub fn mq_to_omega(m: &V3, q: &Q4, moments: &V3) -> V3 {
    let rot = quat_to_mat(q);
    let mut wbody = transpose_matvec(&rot, m);
    for k in 0..3 {
        if moments[k] == 0.0 {
            wbody[k] = 0.0;
        } else {
            wbody[k] /= moments[k];
        }
    }
    matvec(&rot, &wbody)
}

/// Richardson iteration of fix rigid (`MathExtra::richardson`): advance `q` a full
/// step from `dq/dt = ½ ω q`; `w` comes back as ω at the half step.
pub fn richardson(q: &mut Q4, m: &V3, w: &mut V3, moments: &V3, dtq: f64) {
    let wq = vecquat(w, q);
    let mut qfull = [0.0; 4];
    let mut qhalf = [0.0; 4];
    for k in 0..4 {
        qfull[k] = q[k] + dtq * wq[k];
    }
    qnormalize(&mut qfull);
    for k in 0..4 {
        qhalf[k] = q[k] + 0.5 * dtq * wq[k];
    }
    qnormalize(&mut qhalf);
    *w = mq_to_omega(m, &qhalf, moments);
    let wq = vecquat(w, &qhalf);
    for k in 0..4 {
        qhalf[k] += 0.5 * dtq * wq[k];
    }
    qnormalize(&mut qhalf);
    for k in 0..4 {
        q[k] = 2.0 * qhalf[k] - qfull[k];
    }
    qnormalize(q);
}

/// One free-rotor sub-step of Miller et al.'s symplectic NO_SQUISH integrator
/// (`MathExtra::no_squish_rotate`), about body axis `k` (1, 2 or 3).
pub fn no_squish_rotate(k: usize, p: &mut Q4, q: &mut Q4, inertia: &V3, dt: f64) {
    let (kq, kp) = match k {
        1 => ([-q[1], q[0], q[3], -q[2]], [-p[1], p[0], p[3], -p[2]]),
        2 => ([-q[2], -q[3], q[0], q[1]], [-p[2], -p[3], p[0], p[1]]),
        _ => ([-q[3], q[2], -q[1], q[0]], [-p[3], p[2], -p[1], p[0]]),
    };
    let mut phi = p[0] * kq[0] + p[1] * kq[1] + p[2] * kq[2] + p[3] * kq[3];
    if inertia[k - 1] == 0.0 {
        phi = 0.0;
    } else {
        phi /= 4.0 * inertia[k - 1];
    }
    let c_phi = (dt * phi).cos();
    let s_phi = (dt * phi).sin();
    for c in 0..4 {
        p[c] = c_phi * p[c] + s_phi * kp[c];
    }
    for c in 0..4 {
        q[c] = c_phi * q[c] + s_phi * kq[c];
    }
}

/// `MathEigen::jacobi3`: eigenvalues and eigenvectors of a symmetric 3x3 matrix by
/// Jacobi rotations (jacobi_pd's cyclic-max algorithm, at most 50 sweeps). The
/// eigenvectors are the columns of the returned matrix; `increasing` sorts the
/// eigenvalues increasing (LAMMPS 2025), else decreasing (2021). `None` when the
/// iteration did not converge.
pub fn jacobi3(mat: &[V3; 3], increasing: bool) -> Option<(V3, [V3; 3])> {
    const N: usize = 3;
    let mut m = *mat;
    let mut evec = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let max_entry_row = |m: &[V3; 3], i: usize| -> usize {
        let mut j_max = i + 1;
        for j in i + 2..N {
            if m[i][j].abs() > m[i][j_max].abs() {
                j_max = j;
            }
        }
        j_max
    };
    let mut max_idx_row = [0usize; N];
    for i in 0..N - 1 {
        max_idx_row[i] = max_entry_row(&m, i);
    }
    let max_iters = 50 * N * (N - 1) / 2;
    let mut n_iters = 1;
    while n_iters <= max_iters {
        // MaxEntry
        let mut i = 0;
        let mut j = max_idx_row[0];
        let mut max_entry = m[i][j].abs();
        for ii in 1..N - 1 {
            let jj = max_idx_row[ii];
            if m[ii][jj].abs() > max_entry {
                max_entry = m[ii][jj].abs();
                i = ii;
                j = jj;
            }
        }
        if m[i][i] + m[i][j] == m[i][i] && m[j][j] + m[i][j] == m[j][j] {
            m[i][j] = 0.0;
            max_idx_row[i] = max_entry_row(&m, i);
        }
        if m[i][j] == 0.0 {
            break;
        }
        // CalcRot
        let mut t = 1.0;
        let m_jj_ii = m[j][j] - m[i][i];
        if m_jj_ii != 0.0 {
            let mut kappa = m_jj_ii;
            t = 0.0;
            let m_ij = m[i][j];
            if m_ij != 0.0 {
                kappa /= 2.0 * m_ij;
                t = 1.0 / ((1.0 + kappa * kappa).sqrt() + kappa.abs());
                if kappa < 0.0 {
                    t = -t;
                }
            }
        }
        let c = 1.0 / (1.0 + t * t).sqrt();
        let s = c * t;
        // ApplyRot (upper triangle only; the lower one keeps backups)
        m[i][i] -= t * m[i][j];
        m[j][j] += t * m[i][j];
        m[i][j] = 0.0;
        for w in 0..i {
            m[i][w] = m[w][i];
            m[w][i] = c * m[w][i] - s * m[w][j];
            if i == max_idx_row[w] {
                max_idx_row[w] = max_entry_row(&m, w);
            } else if m[w][i].abs() > m[w][max_idx_row[w]].abs() {
                max_idx_row[w] = i;
            }
        }
        for w in i + 1..j {
            m[w][i] = m[i][w];
            m[i][w] = c * m[i][w] - s * m[w][j];
        }
        for w in j + 1..N {
            m[w][i] = m[i][w];
            m[i][w] = c * m[i][w] - s * m[j][w];
        }
        max_idx_row[i] = max_entry_row(&m, i);
        for w in 0..i {
            m[w][j] = s * m[i][w] + c * m[w][j];
            if j == max_idx_row[w] {
                max_idx_row[w] = max_entry_row(&m, w);
            } else if m[w][j].abs() > m[w][max_idx_row[w]].abs() {
                max_idx_row[w] = j;
            }
        }
        for w in i + 1..j {
            m[w][j] = s * m[w][i] + c * m[w][j];
            if j == max_idx_row[w] {
                max_idx_row[w] = max_entry_row(&m, w);
            } else if m[w][j].abs() > m[w][max_idx_row[w]].abs() {
                max_idx_row[w] = j;
            }
        }
        for w in j + 1..N {
            m[j][w] = s * m[w][i] + c * m[j][w];
        }
        if j < N - 1 {
            max_idx_row[j] = max_entry_row(&m, j);
        }
        // ApplyRotLeft on the eigenvector rows
        for v in 0..N {
            let eiv = evec[i][v];
            evec[i][v] = c * evec[i][v] - s * evec[j][v];
            evec[j][v] = s * eiv + c * evec[j][v];
        }
        n_iters += 1;
    }
    let mut eval = [m[0][0], m[1][1], m[2][2]];
    // SortRows
    for i in 0..N - 1 {
        let mut i_max = i;
        for j in i + 1..N {
            let better = if increasing {
                eval[j] < eval[i_max]
            } else {
                eval[j] > eval[i_max]
            };
            if better {
                i_max = j;
            }
        }
        eval.swap(i, i_max);
        evec.swap(i, i_max);
    }
    if n_iters > max_iters {
        return None;
    }
    // rows -> columns
    let mut cols = [[0.0; 3]; 3];
    for r in 0..3 {
        for c in 0..3 {
            cols[c][r] = evec[r][c];
        }
    }
    Some((eval, cols))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobi_diagonalises_and_sorts() {
        let a = [[3.0, 1.0, 0.5], [1.0, 2.0, 0.25], [0.5, 0.25, 1.0]];
        let (ev, vecs) = jacobi3(&a, true).unwrap();
        assert!(ev[0] <= ev[1] && ev[1] <= ev[2]);
        for k in 0..3 {
            let v = [vecs[0][k], vecs[1][k], vecs[2][k]];
            let av = matvec(&a, &v);
            for d in 0..3 {
                assert!((av[d] - ev[k] * v[d]).abs() < 1e-12);
            }
        }
        let (evd, _) = jacobi3(&a, false).unwrap();
        assert!((evd[0] - ev[2]).abs() < 1e-12);
    }

    #[test]
    fn quaternion_round_trip() {
        let mut q = [0.9, -0.2, 0.3, 0.1];
        qnormalize(&mut q);
        let (ex, ey, ez) = q_to_exyz(&q);
        let q2 = exyz_to_q(&ex, &ey, &ez);
        for k in 0..4 {
            assert!((q[k] - q2[k]).abs() < 1e-14);
        }
        // torque-free symmetric rotor about a principal axis keeps omega
        let inertia = [1.0, 1.0, 1.0];
        let m = [0.0, 0.0, 2.0];
        let mut w = angmom_to_omega(&m, &ex, &ey, &ez, &inertia);
        let mut qq = q;
        richardson(&mut qq, &m, &mut w, &inertia, 0.005);
        assert!((w[2] - 2.0).abs() < 1e-12);
    }
}
