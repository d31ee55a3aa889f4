//! The batch machinery of `fvsc.Robot`: what one call computes ([`Op`]), one row, a chunk of
//! rows on one `Data`, and how a batch is split across threads (`FVSC_NUM_THREADS`).

use std::sync::OnceLock;

use puma_dyn::{Data, Model, RneaBatchData};
use pyo3::prelude::*;

use crate::errors::FvscError;

/// Rows per thread below which a batch is not split.
pub const PAR_MIN_ROWS: usize = 1024;

/// Rows per piece of a split batch (a multiple of the SIMD width of `rnea_batch`).
pub(crate) const PIECE_ROWS: usize = 512;

/// What one call computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Op {
    Rnea,
    Gravity,
    Nle,
    MassMatrix,
    Coriolis,
    Aba,
    ForwardDynamics,
    ForwardKinematics,
    Jacobian,
}

impl Op {
    /// Whether the op is O(n³) per row (a dense mass matrix and its factorisation).
    pub(crate) fn dense(self) -> bool {
        matches!(self, Op::MassMatrix | Op::Coriolis | Op::ForwardDynamics)
    }
    /// Shape of one result for `n` DOF, as `(dims, ndim)`.
    pub(crate) fn row_shape(self, n: usize) -> ([usize; 2], usize) {
        match self {
            Op::Rnea | Op::Gravity | Op::Nle | Op::Aba | Op::ForwardDynamics => ([n, 0], 1),
            Op::MassMatrix | Op::Coriolis => ([n, n], 2),
            Op::ForwardKinematics => ([4, 4], 2),
            Op::Jacobian => ([6, n], 2),
        }
    }
}

/// The most joints a dense op ([`Op::dense`]) takes: a 1024-joint row takes about a second.
pub(crate) const MAX_DENSE_DOF: usize = 1024;

/// `op` for one state: `args` are the op's arguments (each of length `nv`), `out` its result,
/// row-major.
pub(crate) fn compute_row(
    model: &Model,
    data: &mut Data,
    op: Op,
    args: [&[f64]; 3],
    out: &mut [f64],
) -> Result<(), puma_dyn::Error> {
    let [q, b, c] = args;
    let n = model.nv();
    let mut matrix = |m: &puma_dyn::nalgebra::DMatrix<f64>| {
        for (i, row) in out.chunks_exact_mut(n).enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = m[(i, j)];
            }
        }
    };
    match op {
        Op::Rnea => out.copy_from_slice(puma_dyn::rnea(model, data, q, b, c)?.as_slice()),
        Op::Gravity => out.copy_from_slice(puma_dyn::gravity(model, data, q)?.as_slice()),
        Op::Nle => out.copy_from_slice(puma_dyn::nonlinear_effects(model, data, q, b)?.as_slice()),
        Op::Aba => out.copy_from_slice(puma_dyn::aba(model, data, q, b, c)?.as_slice()),
        Op::ForwardDynamics => {
            out.copy_from_slice(puma_dyn::forward_dynamics(model, data, q, b, c)?.as_slice())
        }
        Op::MassMatrix => matrix(puma_dyn::crba(model, data, q)?),
        Op::Coriolis => matrix(puma_dyn::coriolis_matrix(model, data, q, b)?),
        Op::ForwardKinematics => {
            let h = puma_dyn::end_effector_placement(model, data, q)?.to_homogeneous();
            for (k, x) in out.iter_mut().enumerate() {
                *x = h[(k / 4, k % 4)];
            }
        }
        Op::Jacobian => {
            let jac = puma_dyn::jacobian(model, data, q)?;
            for (k, x) in out.iter_mut().enumerate() {
                *x = jac[(k / n, k % n)];
            }
        }
    }
    Ok(())
}

/// The inputs of one batch: each argument's data and row stride (`nv`, or 0 for a 1-D
/// argument used for every row).
#[derive(Clone, Copy)]
pub(crate) struct Inputs<'a> {
    pub(crate) data: [&'a [f64]; 3],
    pub(crate) stride: [usize; 3],
    pub(crate) nv: usize,
}

impl<'a> Inputs<'a> {
    fn row(&self, k: usize) -> [&'a [f64]; 3] {
        let n = self.nv;
        core::array::from_fn(|i| {
            let s = k * self.stride[i];
            self.data[i].get(s..s + n).unwrap_or(&[])
        })
    }
}

/// Rows `first..` of a batch into `out` (`per` values per row); the error names its row.
/// Inverse dynamics of stacked states (every argument 2-D) goes through `rnea_batch`, whatever
/// the number of rows, so that a row's torques do not depend on where it sits (they are a few
/// ulps from one-state `rnea`); on any error the rows are redone one by one, for the row's
/// message.
pub(crate) fn compute_chunk(
    model: &Model,
    (data, batch): (&mut Data, &mut Option<RneaBatchData>),
    op: Op,
    inputs: Inputs<'_>,
    first: usize,
    out: &mut [f64],
    per: usize,
) -> Result<(), (usize, puma_dyn::Error)> {
    let n = inputs.nv;
    let rows = out.len() / per.max(1);
    if op == Op::Rnea && inputs.stride == [n; 3] {
        let span = first * n..(first + rows) * n;
        let [q, v, a] = inputs.data.map(|d| d.get(span.clone()).unwrap_or(&[]));
        let batch = batch.get_or_insert_with(|| RneaBatchData::new(model));
        if puma_dyn::rnea_batch(model, batch, q, v, a, out).is_ok() {
            return Ok(());
        }
    }
    compute_rows(model, data, op, inputs, first, out, per)
}

/// Rows `first..` of a batch into `out`, one at a time.
pub(crate) fn compute_rows(
    model: &Model,
    data: &mut Data,
    op: Op,
    inputs: Inputs<'_>,
    first: usize,
    out: &mut [f64],
    per: usize,
) -> Result<(), (usize, puma_dyn::Error)> {
    for (k, row) in out.chunks_exact_mut(per).enumerate() {
        compute_row(model, data, op, inputs.row(first + k), row).map_err(|e| (first + k, e))?;
    }
    Ok(())
}

/// The thread cap: the available parallelism, lowered by `FVSC_NUM_THREADS` (a positive
/// integer; anything else is an error naming it). Never above the core count.
pub(crate) fn thread_cap() -> PyResult<usize> {
    static MAX: OnceLock<Result<usize, String>> = OnceLock::new();
    let cores = std::thread::available_parallelism().map_or(1, |t| t.get());
    MAX.get_or_init(|| match std::env::var("FVSC_NUM_THREADS") {
        Err(std::env::VarError::NotPresent) => Ok(cores),
        Err(e) => Err(format!("FVSC_NUM_THREADS is not valid text: {e}")),
        Ok(s) => match s.trim().parse::<usize>() {
            Ok(t) if t > 0 => Ok(t.min(cores)),
            _ => Err(format!(
                "FVSC_NUM_THREADS must be a positive integer (threads, at most the {cores} cores are used), got {s:?}"
            )),
        },
    })
    .clone()
    .map_err(FvscError::new_err)
}

/// How many threads a batch of `rows` uses, at most `cap`.
pub(crate) fn threads_for(rows: usize, cap: usize) -> usize {
    (rows / PAR_MIN_ROWS).clamp(1, cap.max(1))
}
