//! The one matrix product of the crate: single-threaded f32 GEMM with arbitrary strides,
//! over the `gemm` crate.
//!
//! Chosen by measurement (docs/decisions.md): on this project's machines `gemm`'s
//! runtime-dispatched AVX-512 kernels run the TD3 shapes (256 × 400 × 300) at
//! 70–78 GMAC/s per core, about 1.2× `matrixmultiply`, and it falls back to AVX2+FMA or
//! scalar kernels on CPUs without AVX-512. Threads are ours (the callers split the work
//! with `rayon::join`), so `gemm` runs with `Parallelism::None`.

/// `C[m, n] = A[m, k] · B[k, n] + beta · C`, `C` row-major contiguous, `A` and `B` given
/// with (row stride, column stride). `beta` is `0` (overwrite, `C` need not be
/// initialised to anything finite) or `1` (accumulate).
///
/// # Panics
/// If a slice is too short for the given sizes and strides.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(crate) fn gemm(
    m: usize,
    k: usize,
    n: usize,
    a: &[f32],
    (rsa, csa): (usize, usize),
    b: &[f32],
    (rsb, csb): (usize, usize),
    beta: f32,
    c: &mut [f32],
) {
    if m == 0 || n == 0 {
        return;
    }
    assert!(c.len() >= m * n, "gemm: output too short");
    if k > 0 {
        assert!(
            a.len() > (m - 1) * rsa + (k - 1) * csa,
            "gemm: lhs too short"
        );
        assert!(
            b.len() > (k - 1) * rsb + (n - 1) * csb,
            "gemm: rhs too short"
        );
    }
    let as_isize = |v: usize| isize::try_from(v).expect("gemm: stride fits isize");
    // SAFETY: every element the product reads or writes lies inside the slices (checked
    // above); `c` is a distinct mutable borrow, so it aliases neither `a` nor `b`.
    // `gemm` computes dst = alpha·dst + beta·(lhs · rhs) and reads dst only when
    // `read_dst` is true.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            c.as_mut_ptr(),
            1,
            as_isize(n),
            beta != 0.0,
            a.as_ptr(),
            as_isize(csa),
            as_isize(rsa),
            b.as_ptr(),
            as_isize(csb),
            as_isize(rsb),
            beta,
            1.0,
            false,
            false,
            false,
            gemm::Parallelism::None,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::gemm;

    /// Naive triple loop, the reference.
    fn naive(
        m: usize,
        k: usize,
        n: usize,
        a: &[f32],
        sa: (usize, usize),
        b: &[f32],
        sb: (usize, usize),
    ) -> Vec<f32> {
        let mut c = vec![0.0f32; m * n];
        for i in 0..m {
            for j in 0..n {
                c[i * n + j] = (0..k)
                    .map(|p| a[i * sa.0 + p * sa.1] * b[p * sb.0 + j * sb.1])
                    .sum();
            }
        }
        c
    }

    #[test]
    fn matches_the_naive_product_for_every_stride_layout_and_beta() {
        let (m, k, n) = (37, 19, 23);
        let a: Vec<f32> = (0..m * k)
            .map(|i| ((i * 7 % 13) as f32 - 6.0) / 5.0)
            .collect();
        let b: Vec<f32> = (0..k * n)
            .map(|i| ((i * 5 % 11) as f32 - 5.0) / 3.0)
            .collect();
        for sa in [(k, 1), (1, m)] {
            for sb in [(n, 1), (1, k)] {
                let want = naive(m, k, n, &a, sa, &b, sb);
                // beta = 0 overwrites whatever was there, NaN included.
                let mut c = vec![f32::NAN; m * n];
                gemm(m, k, n, &a, sa, &b, sb, 0.0, &mut c);
                for (x, y) in c.iter().zip(&want) {
                    assert!((x - y).abs() < 1e-4, "beta 0 {sa:?} {sb:?}: {x} vs {y}");
                }
                // beta = 1 accumulates.
                gemm(m, k, n, &a, sa, &b, sb, 1.0, &mut c);
                for (x, y) in c.iter().zip(&want) {
                    assert!(
                        (x - 2.0 * y).abs() < 1e-4,
                        "beta 1 {sa:?} {sb:?}: {x} vs {y}"
                    );
                }
            }
        }
    }
}
