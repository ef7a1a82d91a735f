//! Deterministic decompositions: faer's high-level `thin_svd` / `self_adjoint_eigen` use the
//! global parallelism setting, and their results change in the last bits with the thread count
//! (checked in `regression` tests). The statistics must be bit-identical whatever the thread
//! count, so these wrappers call the same faer kernels with `Par::Seq`.

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self_adjoint_evd, self_adjoint_evd_scratch, ComputeEigenvectors};
use faer::linalg::svd::{svd, svd_scratch, ComputeSvdVectors};
use faer::{Mat, MatRef, Par};

/// Thin SVD A = U·diag(s)·Vᵀ, singular values non-increasing.
pub(crate) fn thin_svd(a: MatRef<'_, f64>) -> anyhow::Result<(Mat<f64>, Vec<f64>, Mat<f64>)> {
    let (m, n) = a.shape();
    let k = m.min(n);
    let mut u = Mat::<f64>::zeros(m, k);
    let mut v = Mat::<f64>::zeros(n, k);
    let mut s = Diag::<f64>::zeros(k);
    let scratch = svd_scratch::<f64>(
        m,
        n,
        ComputeSvdVectors::Thin,
        ComputeSvdVectors::Thin,
        Par::Seq,
        Default::default(),
    );
    let mut mem = MemBuffer::new(scratch);
    svd(
        a,
        s.as_mut(),
        Some(u.as_mut()),
        Some(v.as_mut()),
        Par::Seq,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .map_err(|e| anyhow::anyhow!("SVD of a {m} × {n} matrix did not converge: {e:?}"))?;
    let s = (0..k).map(|i| s.column_vector()[i]).collect();
    Ok((u, s, v))
}

/// Eigen-decomposition of a symmetric matrix (lower triangle used): eigenvalues ascending
/// (as `numpy.linalg.eigh`) and the eigenvectors as columns.
pub(crate) fn eigh(a: MatRef<'_, f64>) -> anyhow::Result<(Vec<f64>, Mat<f64>)> {
    let n = a.nrows();
    let mut u = Mat::<f64>::zeros(n, n);
    let mut s = Diag::<f64>::zeros(n);
    let scratch =
        self_adjoint_evd_scratch::<f64>(n, ComputeEigenvectors::Yes, Par::Seq, Default::default());
    let mut mem = MemBuffer::new(scratch);
    self_adjoint_evd(
        a,
        s.as_mut(),
        Some(u.as_mut()),
        Par::Seq,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .map_err(|e| {
        anyhow::anyhow!("eigen-decomposition of a {n} × {n} matrix did not converge: {e:?}")
    })?;
    Ok(((0..n).map(|i| s.column_vector()[i]).collect(), u))
}

/// Runs `f` with faer's global parallelism set to `par` and restores it afterwards (also on a
/// panic). The lib's unit tests run on parallel threads of one process, so the tests that flip
/// this process-wide setting hold one lock while they do.
#[cfg(test)]
pub(crate) fn with_global_parallelism<T>(par: Par, f: impl FnOnce() -> T) -> T {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    struct Restore(Par);
    impl Drop for Restore {
        fn drop(&mut self) {
            faer::set_global_parallelism(self.0);
        }
    }
    let _lock = LOCK.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    let _restore = Restore(faer::get_global_parallelism());
    faer::set_global_parallelism(par);
    f()
}
