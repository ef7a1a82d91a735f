//! [`elastic_net_residual`] for many targets that share one design X, with the same iterates.
//!
//! The read-out fits 21 targets on one 4800 × 3601 design. Fitted one by one, every target
//! streams X from memory in each of its sweeps; here the targets run side by side in groups of
//! [`LANES`] (one SIMD register of f64), so each read of a column serves a whole group:
//! * the residuals of a group are stored row-major (`r[i]` holds row i of all its targets), and
//!   the dot x_kᵀ(r + x_kβ_k) and the update r −= x_k·Δβ_k are vector operations across targets;
//! * X is kept without its zeros ([`SparseDesign`], as f64 values or as byte codes of a small
//!   table; [`elastic_net_sparse_many`] takes one built without a dense X): a zero x_ik adds an
//!   exact zero to the dot and leaves r_i unchanged, so skipping it changes no bit (at most the
//!   sign of a zero);
//! * the non-zeros of a column are split by row class i mod 4 and summed in row order within
//!   each class, the four partial sums combined as `dot` does: each target's x_kᵀ(…) is the
//!   per-target path's, bit for bit;
//! * the per-sweep recomputation r = y − Xβ is accumulated during the sweep (β_j is final for
//!   the sweep once coordinate j is visited, and the subtractions run in the same order j = 0..p),
//!   which saves a second pass over X;
//! * each target keeps its own freeze flags, change and convergence test (statsmodels' rules, as
//!   in [`super::coord_descent`]); a converged target leaves its group's work.
//!
//! So in IEEE arithmetic every target's coefficients, sweeps, updates and convergence flag equal
//! [`elastic_net_residual`]'s exactly. That argument needs finite numbers (0·∞ is not 0), so a
//! target that meets a non-finite value anywhere (X, y, a coefficient, a residual) is refitted on
//! the per-target path, whose NaN behaviour is statsmodels'. The kernels are compiled for
//! AVX-512 and AVX2 and picked at run time; Rust never contracts a·b + c into an FMA, so every
//! instruction set gives the same bits.

use super::coord_descent::{
    column, coordinate_update, elastic_net_residual, ElasticNetFit, ElasticNetOptions,
};
use super::sparse::{elastic_net_residual_sparse, SparseDesign, Values};
use faer::MatRef;
use rayon::prelude::*;

/// Targets per group: one 512-bit register of f64.
pub const LANES: usize = 8;

/// One row of a group (a value per target), aligned so that a row is one cache line.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
struct Lanes([f64; LANES]);

impl Lanes {
    const ZERO: Lanes = Lanes([0.0; LANES]);
}

/// How a kernel reads a stored value: the f64 itself, or a byte code through its table.
trait Decode: Copy + Sync {
    type Stored: Copy + Sync;
    fn value(self, s: Self::Stored) -> f64;
}

#[derive(Clone, Copy)]
struct Real;

impl Decode for Real {
    type Stored = f64;
    #[inline(always)]
    fn value(self, s: f64) -> f64 {
        s
    }
}

#[derive(Clone, Copy)]
struct Table<'a>(&'a [f64; 256]);

impl Decode for Table<'_> {
    type Stored = u8;
    #[inline(always)]
    fn value(self, s: u8) -> f64 {
        self.0[usize::from(s)]
    }
}

/// A [`SparseDesign`]'s index and stored values, as the kernels read them.
struct SparseColumns<'a, D: Decode> {
    segments: &'a [[usize; 6]],
    rows: &'a [u32],
    stored: &'a [D::Stored],
    decode: D,
}

impl<D: Decode> SparseColumns<'_, D> {
    #[inline(always)]
    fn entries(&self, k: usize, l: usize) -> (&[u32], &[D::Stored]) {
        let (a, b) = (self.segments[k][l], self.segments[k][l + 1]);
        (&self.rows[a..b], &self.stored[a..b])
    }
}

/// x_kᵀ(r + x_k·b) for every lane: the four row classes as four independent accumulators (in
/// lock-step, so the additions pipeline), each in row order, then `(a0 + a1) + (a2 + a3) + tail`
/// as in `dot`. The tail starts at −0.0 like `Iterator::sum`.
#[inline(always)]
fn partial_residual_dot<D: Decode>(
    cols: &SparseColumns<'_, D>,
    k: usize,
    r: &[Lanes],
    b: Lanes,
) -> Lanes {
    let classes: [(&[u32], &[D::Stored]); 4] = std::array::from_fn(|l| cols.entries(k, l));
    let common = classes.iter().map(|c| c.0.len()).min().unwrap_or(0);
    let mut acc = [Lanes::ZERO; 4];
    let term = |a: &mut Lanes, i: u32, x: D::Stored| {
        let x = cols.decode.value(x);
        let ri = &r[i as usize].0;
        for t in 0..LANES {
            a.0[t] += x * (ri[t] + x * b.0[t]);
        }
    };
    for m in 0..common {
        for (a, c) in acc.iter_mut().zip(&classes) {
            term(a, c.0[m], c.1[m]);
        }
    }
    for (a, c) in acc.iter_mut().zip(&classes) {
        for (&i, &x) in c.0[common..].iter().zip(&c.1[common..]) {
            term(a, i, x);
        }
    }
    let mut tail = Lanes([-0.0; LANES]);
    let (rows, values) = cols.entries(k, 4);
    for (&i, &x) in rows.iter().zip(values) {
        term(&mut tail, i, x);
    }
    let mut out = Lanes::ZERO;
    for t in 0..LANES {
        out.0[t] = (acc[0].0[t] + acc[1].0[t]) + (acc[2].0[t] + acc[3].0[t]) + tail.0[t];
    }
    out
}

/// r −= x_k·delta and fresh −= x_k·beta on the non-zeros of column k (every row class).
#[inline(always)]
fn update_residuals<D: Decode>(
    cols: &SparseColumns<'_, D>,
    k: usize,
    r: &mut [Lanes],
    delta: Lanes,
    fresh: Option<(&mut [Lanes], Lanes)>,
) {
    let (a, b) = (cols.segments[k][0], cols.segments[k][5]);
    let (rows, values) = (&cols.rows[a..b], &cols.stored[a..b]);
    match fresh {
        Some((fresh, beta)) => {
            for (&i, &x) in rows.iter().zip(values) {
                let x = cols.decode.value(x);
                let (ri, fi) = (&mut r[i as usize].0, &mut fresh[i as usize].0);
                for t in 0..LANES {
                    ri[t] -= x * delta.0[t];
                    fi[t] -= x * beta.0[t];
                }
            }
        }
        None => {
            for (&i, &x) in rows.iter().zip(values) {
                let x = cols.decode.value(x);
                let ri = &mut r[i as usize].0;
                for t in 0..LANES {
                    ri[t] -= x * delta.0[t];
                }
            }
        }
    }
}

/// What one group's run found out, per lane.
struct GroupFit {
    beta: Vec<Lanes>,
    sweeps: [usize; LANES],
    updates: [usize; LANES],
    converged: [bool; LANES],
    /// Lanes that met a non-finite value (refitted on the per-target path).
    tainted: u8,
}

/// The data every group reads.
struct Shared<'a, D: Decode> {
    cols: SparseColumns<'a, D>,
    xtx: &'a [f64],
    nobs: f64,
    opts: &'a ElasticNetOptions,
}

/// Coordinate descent for the `width` ≤ 8 targets of `y` (row-major lanes): statsmodels'
/// sweep loop of `coord_descent::coordinate_descent`, lane by lane.
#[inline(always)]
fn run_group_generic<D: Decode>(s: &Shared<'_, D>, y: &[Lanes], width: usize) -> GroupFit {
    let p = s.xtx.len();
    let opts = s.opts;
    let real: u8 = if width == LANES {
        u8::MAX
    } else {
        (1u8 << width) - 1
    };
    let mut live = real;
    let mut tainted = 0u8;
    for row in y {
        for t in 0..width {
            if !row.0[t].is_finite() {
                tainted |= 1 << t;
            }
        }
    }
    let mut beta = vec![Lanes::ZERO; p];
    let mut frozen = vec![0u8; p];
    let mut r = y.to_vec();
    let mut fresh = y.to_vec();
    let mut sweeps = [0usize; LANES];
    let mut updates = [0usize; LANES];
    let mut converged = [false; LANES];
    for itr in 0..opts.maxiter {
        live &= !tainted;
        if live == 0 {
            break;
        }
        // The recomputed residual is only needed if another sweep follows.
        let last = itr + 1 == opts.maxiter;
        let mut change = [0.0f64; LANES];
        for k in 0..p {
            let active = live & !frozen[k];
            if active == 0 {
                continue;
            }
            let xr = partial_residual_dot(&s.cols, k, &r, beta[k]);
            let mut delta = Lanes::ZERO;
            let mut kept = Lanes::ZERO;
            let (mut any_delta, mut any_kept) = (false, false);
            for t in (0..width).filter(|t| active & (1 << t) != 0) {
                updates[t] += 1;
                let old = beta[k].0[t];
                let mut new =
                    coordinate_update(old, xr.0[t], s.xtx[k], s.nobs, opts.alpha[k], opts.l1_wt);
                if itr > 0 && new.abs() < opts.zero_tol {
                    frozen[k] |= 1 << t;
                    new = 0.0;
                }
                beta[k].0[t] = new;
                let d = new - old;
                if !(xr.0[t].is_finite() && d.is_finite()) {
                    tainted |= 1 << t;
                }
                change[t] = change[t].max(d.abs());
                if new != old {
                    delta.0[t] = d;
                    any_delta = true;
                }
                if new != 0.0 {
                    kept.0[t] = new;
                    any_kept = true;
                }
            }
            let fresh = (any_kept && !last).then_some((&mut fresh[..], kept));
            if any_delta || fresh.is_some() {
                update_residuals(&s.cols, k, &mut r, delta, fresh);
            }
        }
        // A non-finite residual would have met zeros of X that the sparse dot skips.
        for (ri, fi) in r.iter().zip(&fresh) {
            for t in (0..width).filter(|t| live & (1 << t) != 0) {
                if !(ri.0[t].is_finite() && fi.0[t].is_finite()) {
                    tainted |= 1 << t;
                }
            }
        }
        let swept = live;
        for t in (0..width).filter(|t| swept & (1 << t) != 0) {
            sweeps[t] = itr + 1;
            if change[t] < opts.cnvrg_tol {
                converged[t] = true;
                live &= !(1 << t);
            }
        }
        if !last {
            std::mem::swap(&mut r, &mut fresh);
            fresh.copy_from_slice(y);
        }
    }
    GroupFit {
        beta,
        sweeps,
        updates,
        converged,
        tainted: tainted & real,
    }
}

crate::simd::simd_variants! {
    /// [`run_group_generic`] on f64 values for the widest instruction set this CPU has.
    fn run_group(s: &Shared<'_, Real>, y: &[Lanes], width: usize) -> GroupFit = run_group_generic;
    portable run_group_portable, avx2 run_group_avx2, avx512 run_group_avx512 ["avx512f"]
}

crate::simd::simd_variants! {
    /// [`run_group_generic`] on coded values for the widest instruction set this CPU has.
    fn run_group_coded(s: &Shared<'_, Table<'_>>, y: &[Lanes], width: usize) -> GroupFit =
        run_group_generic;
    portable run_group_coded_portable, avx2 run_group_coded_avx2,
    avx512 run_group_coded_avx512 ["avx512f"]
}

/// [`elastic_net_residual`] for every column of `ys` (one target each): the same coefficients,
/// sweeps, coordinate updates and convergence flags, computed group by group (module docs).
/// Groups run in parallel on the rayon pool; each group's arithmetic is sequential, so the
/// results do not depend on the thread count.
pub fn elastic_net_residual_many(
    x: MatRef<'_, f64>,
    ys: MatRef<'_, f64>,
    opts: &ElasticNetOptions,
) -> anyhow::Result<Vec<ElasticNetFit>> {
    if x.nrows() != ys.nrows() {
        anyhow::bail!(
            "regression: X has {} rows but the targets have {}",
            x.nrows(),
            ys.nrows()
        );
    }
    if ys.ncols() == 0 {
        return Ok(Vec::new());
    }
    super::check_shapes(x, &target(ys, 0))?;
    opts.validate(x.ncols())?;
    let owned;
    let x = if x.row_stride() == 1 {
        x
    } else {
        owned = x.to_owned();
        owned.as_ref()
    };
    let finite_x = (0..x.ncols()).all(|k| column(x, k).iter().all(|v| v.is_finite()));
    if !finite_x {
        // Non-finite X: the per-target path for everything (module docs).
        return (0..ys.ncols())
            .map(|t| elastic_net_residual(x, &target(ys, t), opts))
            .collect();
    }
    let design = SparseDesign::from_dense(x)?;
    run_many(&design, ys, opts, |y| elastic_net_residual(x, y, opts))
}

/// [`elastic_net_residual_many`] on a sparse design (which holds finite values only): the same
/// results as on the dense design it stands for, bit for bit.
pub fn elastic_net_sparse_many(
    x: &SparseDesign,
    ys: MatRef<'_, f64>,
    opts: &ElasticNetOptions,
) -> anyhow::Result<Vec<ElasticNetFit>> {
    if x.nrows() != ys.nrows() {
        anyhow::bail!(
            "regression: X has {} rows but the targets have {}",
            x.nrows(),
            ys.nrows()
        );
    }
    if x.nrows() == 0 || x.ncols() == 0 {
        anyhow::bail!("regression: X is empty ({} × {})", x.nrows(), x.ncols());
    }
    if ys.ncols() == 0 {
        return Ok(Vec::new());
    }
    opts.validate(x.ncols())?;
    run_many(x, ys, opts, |y| elastic_net_residual_sparse(x, y, opts))
}

fn target(ys: MatRef<'_, f64>, t: usize) -> Vec<f64> {
    (0..ys.nrows()).map(|i| ys[(i, t)]).collect()
}

/// The groups of targets on the kernel for the design's value storage; `per_target` refits a
/// target that met a non-finite value.
fn run_many(
    design: &SparseDesign,
    ys: MatRef<'_, f64>,
    opts: &ElasticNetOptions,
    per_target: impl Fn(&[f64]) -> anyhow::Result<ElasticNetFit>,
) -> anyhow::Result<Vec<ElasticNetFit>> {
    let n_groups = ys.ncols().div_ceil(LANES);
    let lanes_of = |g: usize| {
        let width = LANES.min(ys.ncols() - g * LANES);
        let y: Vec<Lanes> = (0..ys.nrows())
            .map(|i| {
                let mut row = Lanes::ZERO;
                for t in 0..width {
                    row.0[t] = ys[(i, g * LANES + t)];
                }
                row
            })
            .collect();
        (y, width)
    };
    let nobs = design.nrows() as f64;
    let groups: Vec<(GroupFit, usize)> = match &design.values {
        Values::Real(values) => {
            let shared = Shared {
                cols: SparseColumns {
                    segments: &design.segments,
                    rows: &design.rows,
                    stored: values,
                    decode: Real,
                },
                xtx: &design.xtx,
                nobs,
                opts,
            };
            (0..n_groups)
                .into_par_iter()
                .map(|g| {
                    let (y, width) = lanes_of(g);
                    (run_group(&shared, &y, width), width)
                })
                .collect()
        }
        Values::Coded { codes, table } => {
            let shared = Shared {
                cols: SparseColumns {
                    segments: &design.segments,
                    rows: &design.rows,
                    stored: codes,
                    decode: Table(table),
                },
                xtx: &design.xtx,
                nobs,
                opts,
            };
            (0..n_groups)
                .into_par_iter()
                .map(|g| {
                    let (y, width) = lanes_of(g);
                    (run_group_coded(&shared, &y, width), width)
                })
                .collect()
        }
    };
    let mut fits = Vec::with_capacity(ys.ncols());
    for (g, (fit, width)) in groups.iter().enumerate() {
        for t in 0..*width {
            if fit.tainted & (1 << t) != 0 {
                fits.push(per_target(&target(ys, g * LANES + t))?);
                continue;
            }
            let params = fit
                .beta
                .iter()
                .map(|b| {
                    if b.0[t].abs() < opts.zero_tol {
                        0.0
                    } else {
                        b.0[t]
                    }
                })
                .collect();
            fits.push(ElasticNetFit {
                params,
                sweeps: fit.sweeps[t],
                coordinate_updates: fit.updates[t],
                converged: Some(fit.converged[t]),
            });
        }
    }
    Ok(fits)
}

#[cfg(test)]
mod isa_tests {
    use super::*;
    use faer::Mat;

    /// The group kernels give the same bits on every instruction set this CPU has (the
    /// dispatcher may pick any of them on another machine), and the coded kernel the same bits
    /// as the f64 one.
    #[test]
    fn group_kernels_agree_bit_for_bit_on_every_instruction_set_this_cpu_has() {
        let (n, p) = (203, 37);
        let mut s = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        // Sparse binned-count-like columns, one of them all zero.
        let codes = Mat::from_fn(n, p, |_, k| {
            let v = next();
            if k == 5 || v < 0.6 {
                0u8
            } else {
                (v * 10.0).floor() as u8
            }
        });
        let table: Vec<f64> = (0..=10).map(|c| c as f64 / 10.0).collect();
        let x = Mat::from_fn(n, p, |i, k| table[usize::from(codes[(i, k)])]);
        let y: Vec<Lanes> = (0..n)
            .map(|_| Lanes(std::array::from_fn(|_| next() * 4.0 - 2.0)))
            .collect();
        let real = SparseDesign::from_dense(x.as_ref()).unwrap();
        let coded = SparseDesign::from_codes(n, p, &table, |k, buf| {
            for (i, b) in buf.iter_mut().enumerate() {
                *b = codes[(i, k)];
            }
        })
        .unwrap();
        let opts = ElasticNetOptions::statsmodels(0.001, 0.05, p);
        let Values::Real(values) = &real.values else {
            unreachable!("from_dense stores f64")
        };
        let Values::Coded { codes, table } = &coded.values else {
            unreachable!("from_codes stores codes")
        };
        let shared = Shared {
            cols: SparseColumns {
                segments: &real.segments,
                rows: &real.rows,
                stored: values,
                decode: Real,
            },
            xtx: &real.xtx,
            nobs: n as f64,
            opts: &opts,
        };
        let shared_coded = Shared {
            cols: SparseColumns {
                segments: &coded.segments,
                rows: &coded.rows,
                stored: codes,
                decode: Table(table),
            },
            xtx: &coded.xtx,
            nobs: n as f64,
            opts: &opts,
        };
        let bits = |f: GroupFit| {
            let beta: Vec<u64> = f.beta.iter().flat_map(|l| l.0.map(f64::to_bits)).collect();
            (beta, f.sweeps, f.updates, f.converged, f.tainted)
        };
        for width in [LANES, 5] {
            let portable = bits(run_group_portable(&shared, &y, width));
            assert!(portable.0.iter().any(|&b| f64::from_bits(b) != 0.0));
            assert_eq!(bits(run_group(&shared, &y, width)), portable);
            assert_eq!(bits(run_group_coded(&shared_coded, &y, width)), portable);
            assert_eq!(
                bits(run_group_coded_portable(&shared_coded, &y, width)),
                portable
            );
            #[cfg(target_arch = "x86_64")]
            {
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU supports AVX2 (checked on the line above).
                    let (avx2, coded) = unsafe {
                        (
                            run_group_avx2(&shared, &y, width),
                            run_group_coded_avx2(&shared_coded, &y, width),
                        )
                    };
                    assert_eq!(bits(avx2), portable, "AVX2, width {width}");
                    assert_eq!(bits(coded), portable, "AVX2 coded, width {width}");
                }
                if std::arch::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the CPU supports AVX-512F (checked on the line above).
                    let (avx512, coded) = unsafe {
                        (
                            run_group_avx512(&shared, &y, width),
                            run_group_coded_avx512(&shared_coded, &y, width),
                        )
                    };
                    assert_eq!(bits(avx512), portable, "AVX-512, width {width}");
                    assert_eq!(bits(coded), portable, "AVX-512 coded, width {width}");
                }
            }
        }
    }
}
