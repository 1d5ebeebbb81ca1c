//! Dense LU factorisation with partial pivoting for small fixed-size systems.

/// LU factors of an `N x N` matrix, stored in place (unit lower triangle
/// below the diagonal, `U` above it), the reciprocals of `U`'s diagonal (so a
/// solve multiplies instead of dividing), and the row permutation.
///
/// [`Lu::factor_leading`] factorises only the leading `m x m` block of a
/// matrix of the form `[[A, 0], [C, I]]` (what `I - h γ J` is when the last
/// `N - m` states are quadratures: nothing depends on them); the solve is then
/// `x_1 = A⁻¹ b_1`, `x_2 = b_2 - C x_1`.
/// In-place factors, reciprocal pivots and permutation of [`Lu::factor_full`].
type Factors<const N: usize> = ([[f64; N]; N], [f64; N], [usize; N]);

#[derive(Clone, Copy, Debug)]
pub struct Lu<const N: usize> {
    a: [[f64; N]; N],
    inv_diag: [f64; N],
    perm: [usize; N],
    /// Size of the factorised leading block (`N` for a full factorisation).
    m: usize,
}

// Plain index loops on purpose: with `N` a constant the compiler unrolls them
// and proves every index in bounds, where `skip`/`zip` chains compile to
// generic iterator code in the triangular loops.
#[allow(
    clippy::needless_range_loop,
    clippy::neg_cmp_op_on_partial_ord,
    clippy::manual_swap
)]
impl<const N: usize> Lu<N> {
    /// Factorises `a`; `None` when the matrix is numerically singular.
    #[inline]
    pub fn factor(a: [[f64; N]; N]) -> Option<Self> {
        Self::factor_full(a).map(|(a, inv_diag, perm)| Self {
            a,
            inv_diag,
            perm,
            m: N,
        })
    }

    /// Factorises `a = [[A, 0], [C, I]]` with `A` its leading `m x m` block
    /// (the upper-right block must be zero and the lower-right the identity;
    /// only `A` and `C` are read). `None` when `A` is numerically singular.
    #[inline]
    pub fn factor_leading(a: [[f64; N]; N], m: usize) -> Option<Self> {
        assert!(m <= N, "leading block {m} larger than the matrix {N}");
        if m == N {
            return Self::factor(a);
        }
        let mut scale = f64::MIN_POSITIVE;
        for row in a.iter().take(m) {
            for v in row.iter().take(m) {
                if v.abs() > scale {
                    scale = v.abs();
                }
            }
        }
        let (a, inv_diag, perm) = Self::eliminate(a, m, scale)?;
        for row in a.iter().skip(m) {
            if !row.iter().take(m).all(|v| v.is_finite()) {
                return None;
            }
        }
        Some(Self {
            a,
            inv_diag,
            perm,
            m,
        })
    }

    /// Partial-pivoting LU of the whole matrix.
    #[inline]
    fn factor_full(a: [[f64; N]; N]) -> Option<Factors<N>> {
        // Largest |a_ij| (NaN ignored, as by f64::max), one accumulator per
        // column so that the comparisons are not one serial chain.
        let mut col_max = [f64::MIN_POSITIVE; N];
        for row in &a {
            for j in 0..N {
                let v = row[j].abs();
                if v > col_max[j] {
                    col_max[j] = v;
                }
            }
        }
        let mut scale = f64::MIN_POSITIVE;
        for m in col_max {
            if m > scale {
                scale = m;
            }
        }
        Self::eliminate(a, N, scale)
    }

    /// Gaussian elimination with partial pivoting on the leading `m x m` block
    /// (inlined, so with `m = N` the loops have constant bounds); `None` when a
    /// pivot is below `1e-300 scale` or not finite.
    #[inline(always)]
    fn eliminate(mut a: [[f64; N]; N], m: usize, scale: f64) -> Option<Factors<N>> {
        let mut perm = [0usize; N];
        for (i, p) in perm.iter_mut().enumerate() {
            *p = i;
        }
        let mut inv_diag = [0.0; N];
        for k in 0..m {
            let (mut piv, mut best) = (k, a[k][k].abs());
            for i in k + 1..m {
                if a[i][k].abs() > best {
                    piv = i;
                    best = a[i][k].abs();
                }
            }
            if !(best > 1e-300 * scale) || !best.is_finite() {
                return None;
            }
            if piv != k {
                let row_k = a[k];
                a[k] = a[piv];
                a[piv] = row_k;
                perm.swap(k, piv);
            }
            let r = 1.0 / a[k][k];
            inv_diag[k] = r;
            // One copy of the pivot row: the updates below then read it from
            // registers instead of reloading it through a possible alias.
            let pivot_row = a[k];
            for i in k + 1..m {
                let f = a[i][k] * r;
                a[i][k] = f;
                for j in k + 1..m {
                    a[i][j] -= f * pivot_row[j];
                }
            }
        }
        Some((a, inv_diag, perm))
    }

    /// Solves `A x = b`.
    #[inline]
    pub fn solve(&self, b: &[f64; N]) -> [f64; N] {
        if self.m < N {
            return self.solve_leading(b);
        }
        self.substitute(b, N)
    }

    /// Forward and back substitution through the leading `m x m` factors
    /// (inlined, so with `m = N` the loops have constant bounds); the entries
    /// from `m` on are left zero.
    #[inline(always)]
    fn substitute(&self, b: &[f64; N], m: usize) -> [f64; N] {
        let mut x = [0.0; N];
        for i in 0..m {
            let mut s = b[self.perm[i]];
            for j in 0..i {
                s -= self.a[i][j] * x[j];
            }
            x[i] = s;
        }
        for i in (0..m).rev() {
            let mut s = x[i];
            for j in i + 1..m {
                s -= self.a[i][j] * x[j];
            }
            x[i] = s * self.inv_diag[i];
        }
        x
    }

    /// The block solve of [`Lu::factor_leading`].
    fn solve_leading(&self, b: &[f64; N]) -> [f64; N] {
        let m = self.m;
        let mut x = self.substitute(b, m);
        for i in m..N {
            let mut s = b[i];
            for j in 0..m {
                s -= self.a[i][j] * x[j];
            }
            x[i] = s;
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_system_that_needs_pivoting() {
        let a = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 1.0]];
        let x_true = [1.0, -2.0, 0.5];
        let mut b = [0.0; 3];
        for i in 0..3 {
            for j in 0..3 {
                b[i] += a[i][j] * x_true[j];
            }
        }
        let x = Lu::factor(a).unwrap().solve(&b);
        for i in 0..3 {
            assert!((x[i] - x_true[i]).abs() < 1e-14, "{x:?}");
        }
    }

    #[test]
    fn leading_block_factorisation_solves_the_block_triangular_system() {
        // [[A, 0], [C, I]] with A needing a pivot.
        let w = [
            [0.0, 2.0, 0.0, 0.0],
            [3.0, 1.0, 0.0, 0.0],
            [0.5, -1.0, 1.0, 0.0],
            [2.0, 4.0, 0.0, 1.0],
        ];
        let x_true = [1.5, -0.25, 2.0, -3.0];
        let mut b = [0.0; 4];
        for i in 0..4 {
            for j in 0..4 {
                b[i] += w[i][j] * x_true[j];
            }
        }
        let block = Lu::factor_leading(w, 2).unwrap().solve(&b);
        let full = Lu::factor(w).unwrap().solve(&b);
        for i in 0..4 {
            assert!((block[i] - x_true[i]).abs() < 1e-14, "{block:?}");
            assert!((block[i] - full[i]).abs() < 1e-14);
        }
        assert!(Lu::factor_leading([[1.0, 0.0], [f64::NAN, 1.0]], 1).is_none());
        assert!(Lu::factor_leading([[0.0, 0.0], [1.0, 1.0]], 1).is_none());
    }

    #[test]
    fn refuses_a_singular_matrix() {
        assert!(Lu::factor([[1.0, 2.0], [2.0, 4.0]]).is_none());
    }
}
