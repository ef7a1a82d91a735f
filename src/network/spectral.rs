//! Spectral radius of the signed weight matrix W/255 (`utils/weights.py` of PeleNet).
//!
//! W is [target, source] with the mantissas as entries; its spectrum equals that of Wᵀ, so the
//! orientation does not matter. Both seed-2 networks are E/I balanced (row means ≈ 0), so the
//! largest |λ| sits at the rim of a dense bulk of eigenvalues with a relative gap of about 1 %;
//! Krylov methods converge slowly there, so the full dense real Schur form (faer) is used.
//!
//! That is also why the authors' own value for the random network is not its spectral radius:
//! `scipy.sparse.linalg.eigs(W/255, k=1, which='LM')` (ARPACK, `utils/weights.py`) stopped at
//! the pair −0.3137 ± 1.1445i (|λ| = 1.18674, printed 1.187), while the dense spectrum has two
//! larger pairs, 1.1492 ± 0.3192i (|λ| = 1.19272) and −0.5990 ± 1.0297i (|λ| = 1.19126).
//! See docs/model.md §1.3; the tests check that the authors' eigenvalue is in our spectrum.

use anyhow::{anyhow, ensure, Result};
use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{evd_real, evd_scratch, ComputeEigenvectors};
use faer::{Mat, Par};

use crate::network::types::Network;

/// Neurons above which the dense O(N²)-memory, O(N³)-time method is refused.
pub const MAX_DENSE_NEURONS: usize = 20_000;

/// max |λ| of W/255 over all eigenvalues λ, from a dense eigenvalue decomposition.
///
/// Single-threaded, so the result cannot depend on the thread count (about a minute per network, docs/model.md §1.3).
pub fn spectral_radius(net: &Network) -> Result<f64> {
    spectral_radius_with(net, Par::Seq)
}

/// As [`spectral_radius`], with an explicit faer parallelism.
pub fn spectral_radius_with(net: &Network, par: Par) -> Result<f64> {
    let eig = eigenvalues_w255(net, par)?;
    Ok(eig.iter().map(|&(re, im)| re.hypot(im)).fold(0.0, f64::max))
}

/// All eigenvalues (re, im) of W/255, in the order faer's real Schur form yields them.
pub fn eigenvalues_w255(net: &Network, par: Par) -> Result<Vec<(f64, f64)>> {
    let w = dense_weights(net)?;
    let n = w.nrows();
    let mut s_re = Diag::<f64>::zeros(n);
    let mut s_im = Diag::<f64>::zeros(n);
    let scratch = evd_scratch::<f64>(
        n,
        ComputeEigenvectors::No,
        ComputeEigenvectors::No,
        par,
        Default::default(),
    );
    evd_real(
        w.as_ref(),
        s_re.as_mut(),
        s_im.as_mut(),
        None,
        None,
        par,
        MemStack::new(&mut MemBuffer::new(scratch)),
        Default::default(),
    )
    .map_err(|e| anyhow!("spectral_radius: eigenvalue solver did not converge: {e:?}"))?;
    let re = s_re.column_vector();
    let im = s_im.column_vector();
    Ok((0..n).map(|k| (re[k], im[k])).collect())
}

/// W/255 as a dense [target, source] matrix.
fn dense_weights(net: &Network) -> Result<Mat<f64>> {
    let n = net.n_neurons();
    ensure!(n > 0, "spectral_radius: the network has no neurons");
    ensure!(
        n <= MAX_DENSE_NEURONS,
        "spectral_radius: {n} neurons, expected at most {MAX_DENSE_NEURONS} for the dense method"
    );
    let mut w = Mat::<f64>::zeros(n, n);
    for e in net.edges() {
        let (s, t) = (e.source as usize, e.target as usize);
        ensure!(
            s < n && t < n,
            "spectral_radius: edge {s}→{t} outside 0..{n}"
        );
        w[(t, s)] += e.weight_mantissa as f64 / 255.0;
    }
    Ok(w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::types::Edge;

    /// A directed 5-cycle with weight w has eigenvalues w·(5th roots of unity), all |λ| = w:
    /// two complex pairs and one real value, like the rim of the reservoirs' spectra.
    #[test]
    fn cycle_has_known_radius() {
        let edges: Vec<Edge> = (0..5u32)
            .map(|s| Edge {
                source: s,
                target: (s + 1) % 5,
                weight_mantissa: if s < 4 { 51 } else { -51 },
            })
            .collect();
        let net = Network::from_edges(4, 1, 2, 1, vec![None; 4], edges).unwrap();
        // The product of the cycle's weights is −0.2⁵, so λ⁵ = −0.2⁵ and |λ| = 0.2.
        let r = spectral_radius(&net).unwrap();
        assert!((r - 0.2).abs() < 1e-14, "{r}");
        let r2 = spectral_radius_with(&net, Par::rayon(2)).unwrap();
        assert!((r2 - 0.2).abs() < 1e-14, "{r2}");
    }

    /// Upper-triangular: the eigenvalues are the diagonal (self-loops), max |d| / 255.
    #[test]
    fn triangular_radius_is_largest_diagonal() {
        let mut edges = vec![];
        for (i, d) in [10i16, -200, 30].into_iter().enumerate() {
            edges.push(Edge {
                source: i as u32,
                target: i as u32,
                weight_mantissa: d,
            });
        }
        edges.push(Edge {
            source: 2,
            target: 0,
            weight_mantissa: 100,
        });
        edges.sort();
        let net = Network::from_edges(1, 2, 1, 1, vec![None], edges).unwrap();
        let r = spectral_radius(&net).unwrap();
        assert!((r - 200.0 / 255.0).abs() < 1e-14, "{r}");
    }

    #[test]
    fn edges_outside_the_network_are_errors() {
        let edges = vec![Edge {
            source: 0,
            target: 7,
            weight_mantissa: 1,
        }];
        let net = Network::from_edges(1, 0, 1, 0, vec![None], edges).unwrap();
        assert!(spectral_radius(&net).is_err());
    }
}
