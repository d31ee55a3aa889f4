//! Forward dynamics over many states at once: [`aba_batch`] (one model) and
//! [`aba_batch_each`] (a model per row), eight states at a time in lanes. The lanes run a
//! model's generated kernel or plant kernel where it has one (then the bits of [`crate::aba`]
//! row by row), else the generic passes of `aba_passes` over [`Lanes`] (the instructions picked
//! at run time as in [`crate::rnea_batch`]), which match [`crate::aba`] to a few ulps.

use crate::algorithm::aba_passes::{aba_passes, AbaWork};
use crate::algorithm::rnea_batch::Isa;
use crate::data::Data;
use crate::error::{Error, Result};
use crate::kernel::{Eight, Fd};
use crate::lanes::{Lanes, LANES};
use crate::model::Model;
use crate::plant_params::PARAMS_PER_JOINT;

/// The workspace of [`aba_batch`] and [`aba_batch_each`], made once per model (and per
/// thread); it serves every model with the same joint count.
#[derive(Clone, Debug)]
pub struct AbaBatchData {
    pub(super) isa: Isa,
    pub(super) work: AbaWork<Lanes>,
    q: Vec<Lanes>,
    v: Vec<Lanes>,
    /// The gathered torques (`tau` holds them less friction, what the kernels take).
    tau_in: Vec<Lanes>,
    pub(super) tau: Vec<Lanes>,
    qdd: Vec<Lanes>,
    /// A plant kernel's inputs, one plant per lane.
    pub(super) params: Vec<Lanes>,
    scratch: Vec<f64>,
    pivots: Vec<f64>,
    /// One lane's `q`, `qd` and `tau` for [`crate::aba_lane`].
    pub(super) row: Vec<f64>,
    one: AbaWork<f64>,
    /// For [`aba_batch_each`]'s rows one at a time and [`crate::aba_lane`].
    pub(super) data: Data,
}

impl AbaBatchData {
    /// A workspace for `model`, running on [`Isa::best`].
    pub fn new(model: &Model) -> Self {
        Self::build(model, Isa::best())
    }

    /// A workspace for `model` running on `isa`, or `None` if this CPU lacks it.
    pub fn with_isa(model: &Model, isa: Isa) -> Option<Self> {
        isa.available().then(|| Self::build(model, isa))
    }

    /// The instructions this workspace runs on.
    pub fn isa(&self) -> Isa {
        self.isa
    }

    fn build(model: &Model, isa: Isa) -> Self {
        let n = model.nv();
        let z = Lanes::default();
        Self {
            isa,
            work: AbaWork::new(n),
            q: vec![z; n],
            v: vec![z; n],
            tau_in: vec![z; n],
            tau: vec![z; n],
            qdd: vec![z; n],
            params: vec![z; n * PARAMS_PER_JOINT],
            scratch: vec![0.0; n],
            pivots: vec![0.0; n],
            row: vec![0.0; 3 * n],
            one: AbaWork::new(n),
            data: Data::new(model),
        }
    }
}

/// The sizes of a batch: its rows, after checking every argument (`q`, `qd`, `tau`, `qdd`
/// of length `rows · nv`) and the workspace against `model`.
fn batch_rows(
    model: &Model,
    data: &AbaBatchData,
    args: [(&'static str, &[f64]); 4],
) -> Result<usize> {
    let n = model.nv();
    if data.work.len() != n {
        return Err(Error::SizeMismatch {
            what: "batch data (dof)",
            expected: n,
            got: data.work.len(),
        });
    }
    let rows = args[3].1.len().checked_div(n).unwrap_or(0);
    for (what, x) in args {
        if x.len() != rows * n || (n == 0 && !x.is_empty()) {
            return Err(Error::SizeMismatch {
                what,
                expected: rows * n,
                got: x.len(),
            });
        }
    }
    Ok(rows)
}

/// Forward dynamics of `m` stacked states, eight at a time: [`crate::aba`] row by row
/// (actuator terms included), bit for bit where the model has a kernel or plant kernel
/// ([`Model::kernel`], [`Model::plant_kernel`]), else to a few ulps.
///
/// Arguments: `q`, `qd` (= q̇), `tau` and `qdd` are row-major `m × nv` (each of length `m · nv`,
/// the same `m`); the inputs must be finite. Writes the accelerations into `qdd`. Errors name
/// the row and joint (`q[row, joint]`); a non-positive articulated pivot is
/// [`Error::SingularMassMatrix`], and overflowing results are errors too.
pub fn aba_batch(
    model: &Model,
    data: &mut AbaBatchData,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    qdd: &mut [f64],
) -> Result<()> {
    let rows = batch_rows(
        model,
        data,
        [("q", q), ("qd", qd), ("tau", tau), ("qdd", qdd)],
    )?;
    let n = model.nv();
    let fd = model.fd();
    let lanes = match fd {
        None => Some(LaneFd::Passes),
        Some(fd) => fd.lanes(data.isa).map(|k| LaneFd::Kernel(k, fd.params())),
    };
    let ok = in_lanes(|_| model, fd, lanes, data, q, qd, tau, qdd, rows);
    let Err(pivot) = ok else {
        return Ok(());
    };
    for (what, x) in [("q", q), ("qd", qd), ("tau", tau)] {
        if let Some(k) = x.iter().position(|x| !x.is_finite()) {
            return Err(Error::NonFinite {
                what: format!("{what}[{}, {}]", k / n, k % n),
                value: x[k],
            });
        }
    }
    if let Some((pivot, value)) = pivot {
        return Err(Error::SingularMassMatrix { pivot, value });
    }
    let k = qdd.iter().position(|x| !x.is_finite()).unwrap_or(0);
    Err(Error::NonFinite {
        what: format!(
            "qdd[{}, {}] (overflow: the arguments are too large)",
            k / n,
            k % n
        ),
        value: qdd[k],
    })
}

/// Forward dynamics of `m` stacked states, row `r` on `models[r]`: [`crate::aba`] row by row,
/// bit for bit. Rows go eight at a time in lanes when every model runs the same generated
/// code with lanes on this workspace's instruction set: one kernel (equal parameters,
/// perhaps other friction), or one plant kernel ([`Model::plant_kernel`]: a Monte Carlo over
/// the payload, link masses, armatures or friction); otherwise one at a time.
///
/// Arguments: `models` has `m` entries of one joint count `nv` (the workspace's); `q`, `qd`,
/// `tau` and `qdd` as for [`aba_batch`]. An error is the first failing row's [`crate::aba`]
/// error (the rows before it are written).
pub fn aba_batch_each(
    models: &[&Model],
    data: &mut AbaBatchData,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    qdd: &mut [f64],
) -> Result<()> {
    let Some(first) = models.first() else {
        let given = [q, qd, tau, &*qdd]
            .iter()
            .map(|x| x.len())
            .max()
            .unwrap_or(0);
        if given == 0 {
            return Ok(());
        }
        return Err(Error::SizeMismatch {
            what: "models (one per row)",
            expected: given / data.work.len().max(1),
            got: 0,
        });
    };
    let rows = batch_rows(
        first,
        data,
        [("q", q), ("qd", qd), ("tau", tau), ("qdd", qdd)],
    )?;
    if models.len() != rows {
        return Err(Error::SizeMismatch {
            what: "models (one per row)",
            expected: rows,
            got: models.len(),
        });
    }
    let n = first.nv();
    if let Some(k) = models.iter().position(|m| m.nv() != n) {
        return Err(Error::SizeMismatch {
            what: "dof of a row's model (every row's must be the first's)",
            expected: n,
            got: models[k].nv(),
        });
    }
    let (shared, lanes) = shared_code(models, data.isa);
    if lanes.is_some()
        && in_lanes(|r| models[r], shared, lanes, data, q, qd, tau, qdd, rows).is_ok()
    {
        return Ok(());
    }
    for (r, model) in models.iter().enumerate() {
        let s = r * n..(r + 1) * n;
        let out = crate::aba(
            model,
            &mut data.data,
            &q[s.clone()],
            &qd[s.clone()],
            &tau[s.clone()],
        )?;
        qdd[s].copy_from_slice(out.as_slice());
    }
    Ok(())
}

/// The forward dynamics every one of `models` runs (`models[0]`'s, when all share its
/// generated code), and its lanes on `isa` (each lane on its own model's parameters).
pub(super) fn shared_code<'m>(
    models: &[&'m Model],
    isa: Isa,
) -> (Option<Fd<'m>>, Option<LaneFd<'m>>) {
    let first = models[0];
    let shared = (first.fd()).filter(|_| models[1..].iter().all(|m| m.same_code(first)));
    let lanes = shared.and_then(|f| Some(LaneFd::PerRow(f.lanes(isa)?, !f.params().is_empty())));
    (shared, lanes)
}

/// What the lane groups run.
#[derive(Clone, Copy)]
pub(super) enum LaneFd<'p> {
    /// One model's kernel or plant kernel, with its inputs (empty for a kernel).
    Kernel(Eight, &'p [f64]),
    /// A kernel or plant kernel on each row's model (`true`: a plant kernel, whose inputs are
    /// each row's parameters).
    PerRow(Eight, bool),
    /// The generic passes on one model.
    Passes,
}

/// The rows `rows` of a batch, row `r` on `model(r)`: in lane groups as `lanes` says, the
/// last group one state at a time when it is at most half full (outside the ISA-specific
/// builds, where the one-state code ran at half speed), and every row one at a time without
/// lanes (then one state at a time is faster, and the same bits).
#[allow(clippy::too_many_arguments)]
fn in_lanes<'m>(
    model: impl Fn(usize) -> &'m Model + Copy,
    fd: Option<Fd<'_>>,
    lanes: Option<LaneFd<'_>>,
    data: &mut AbaBatchData,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    qdd: &mut [f64],
    rows: usize,
) -> core::result::Result<(), Failure> {
    let n = model(0).nv();
    let tail = match lanes {
        None => rows,
        Some(_) if 2 * (rows % LANES) <= LANES => rows % LANES,
        Some(_) => 0,
    };
    let m = (rows - tail) * n;
    let (q1, qd1, t1) = (&q[..m], &qd[..m], &tau[..m]);
    let ok = match lanes {
        _ if m == 0 => Ok(()),
        None => Ok(()),
        Some(lanes) => {
            let isa = data.isa;
            let job = Rows {
                model,
                lanes,
                d: data,
                q: q1,
                v: qd1,
                tau: t1,
                qdd: &mut qdd[..m],
            };
            on_isa(isa, job)
        }
    };
    ok.and_then(|()| one_by_one(model, fd, data, q, qd, tau, qdd, rows - tail..rows))
}

/// Why a group failed: a non-positive pivot `(joint, value)`, or (`None`) something not
/// finite.
pub(super) type Failure = Option<(usize, f64)>;

/// A lane computation that the ISA wrappers below compile for their instruction set: its
/// `run` is inlined into them.
pub(super) trait LaneJob {
    fn run(self) -> core::result::Result<(), Failure>;
}

/// `job` on this workspace's instruction set.
#[inline(always)]
pub(super) fn on_isa(isa: Isa, job: impl LaneJob) -> core::result::Result<(), Failure> {
    match isa {
        // SAFETY: `AbaBatchData` only holds an `Isa` this CPU has (`Isa::available`).
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => unsafe { avx512(job) },
        // SAFETY: as above.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => unsafe { avx2(job) },
        _ => job.run(),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx2,fma")]
fn avx512(job: impl LaneJob) -> core::result::Result<(), Failure> {
    job.run()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn avx2(job: impl LaneJob) -> core::result::Result<(), Failure> {
    job.run()
}

/// [`groups`] as a [`LaneJob`].
struct Rows<'a, 'p, F> {
    model: F,
    lanes: LaneFd<'p>,
    d: &'a mut AbaBatchData,
    q: &'a [f64],
    v: &'a [f64],
    tau: &'a [f64],
    qdd: &'a mut [f64],
}

impl<'m, F: Fn(usize) -> &'m Model + Copy> LaneJob for Rows<'_, '_, F> {
    #[inline(always)]
    fn run(self) -> core::result::Result<(), Failure> {
        groups(
            self.model, self.lanes, self.d, self.q, self.v, self.tau, self.qdd,
        )
    }
}

/// The rows in groups of [`LANES`] (the last group padded with rest states of row 0's
/// model), row `r` on `model(r)`, checking on the way that inputs, pivots and results are
/// finite and the pivots positive.
#[inline(always)]
fn groups<'m>(
    model: impl Fn(usize) -> &'m Model + Copy,
    lanes: LaneFd<'_>,
    d: &mut AbaBatchData,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
    qdd: &mut [f64],
) -> core::result::Result<(), Failure> {
    let first_model = model(0);
    let n = first_model.nv();
    if n == 0 {
        return Ok(());
    }
    let rows = qdd.len() / n;
    if let LaneFd::Kernel(_, params) = lanes {
        // One model: its inputs in every lane, once per call.
        for (lane, p) in d.params.iter_mut().zip(params) {
            *lane = Lanes([*p; LANES]);
        }
    }
    // `x · 0` is 0 for a finite x and NaN otherwise: one sum per lane checks everything
    // (and vectorises, where `is_finite` branches did not).
    let mut check = [0.0f64; LANES];
    for first in (0..rows).step_by(LANES) {
        let count = LANES.min(rows - first);
        let base = first * n;
        // Row `l` of the group into lane `l` (padding lanes: a rest state).
        let group_rows = base..base + count * n;
        let (qs, vs, ts) = (
            &q[group_rows.clone()],
            &v[group_rows.clone()],
            &tau[group_rows.clone()],
        );
        let (dq, dv, dt) = (&mut d.q[..n], &mut d.v[..n], &mut d.tau_in[..n]);
        for (l, ((qr, vr), tr)) in (qs.chunks_exact(n).zip(vs.chunks_exact(n)))
            .zip(ts.chunks_exact(n))
            .enumerate()
        {
            for i in 0..n {
                (dq[i].0[l], dv[i].0[l], dt[i].0[l]) = (qr[i], vr[i], tr[i]);
            }
        }
        if count < LANES {
            for x in dq.iter_mut().chain(dv.iter_mut()).chain(dt.iter_mut()) {
                x.0[count..].fill(0.0);
            }
        }
        // Each lane's model (padding lanes: row 0's).
        let lane_model = |l: usize| {
            if l < count {
                model(first + l)
            } else {
                first_model
            }
        };
        let AbaBatchData {
            q: dq,
            v: dv,
            tau_in,
            tau: applied,
            qdd: dqdd,
            params,
            work,
            ..
        } = &mut *d;
        let ws = GroupWork {
            params,
            applied,
            work,
        };
        group(
            lane_model, lanes, count, ws, dq, dv, tau_in, dqdd, &mut check,
        )
        .map_err(Some)?;
        let lanes_out = &d.qdd[..n];
        for (l, out) in qdd[group_rows].chunks_exact_mut(n).enumerate() {
            for (x, lane) in out.iter_mut().zip(lanes_out) {
                *x = lane.0[l];
            }
        }
    }
    finite(&check)
}

/// `Ok` when every lane's `x · 0` sum ([`group`]'s `check`) is 0: all of its inputs and results
/// were finite.
pub(super) fn finite(check: &[f64; LANES]) -> core::result::Result<(), Failure> {
    if check.iter().all(|c| *c == 0.0) {
        Ok(())
    } else {
        Err(None)
    }
}

/// The buffers of one lane group: a plant kernel's inputs, the torques less friction, and
/// the passes' workspace (which holds the pivots).
pub(super) struct GroupWork<'a> {
    pub(super) params: &'a mut [Lanes],
    pub(super) applied: &'a mut [Lanes],
    pub(super) work: &'a mut AbaWork<Lanes>,
}

/// One lane group, lane `l` on `lane_model(l)`: friction, then the lane kernel or plant
/// kernel (or the generic passes) into `qdd`. Adds `x · 0` of every input and result to
/// `check` (a lane's sum stays 0 when all of them are finite); fails on the first pivot
/// `(joint, value)` of the first `count` lanes that is not finite and > 0.
#[inline(always)]
// `!(p > 0.0)` is deliberate: NaN must fail.
#[allow(clippy::neg_cmp_op_on_partial_ord, clippy::too_many_arguments)]
pub(super) fn group<'m>(
    lane_model: impl Fn(usize) -> &'m Model + Copy,
    lanes: LaneFd<'_>,
    count: usize,
    ws: GroupWork<'_>,
    q: &[Lanes],
    v: &[Lanes],
    tau: &[Lanes],
    qdd: &mut [Lanes],
    check: &mut [f64; LANES],
) -> core::result::Result<(), (usize, f64)> {
    let first_model = lane_model(0);
    let n = first_model.nv();
    let per_row = matches!(lanes, LaneFd::PerRow(..));
    // How many inputs the lane kernel takes: a plant kernel's parameters, none for a kernel.
    let inputs = match lanes {
        LaneFd::Kernel(_, params) => params.len(),
        LaneFd::PerRow(_, true) => n * PARAMS_PER_JOINT,
        LaneFd::PerRow(_, false) | LaneFd::Passes => 0,
    };
    if let LaneFd::PerRow(_, true) = lanes {
        for l in 0..LANES {
            let params = lane_model(l).fd().map_or(&[][..], |f| f.params());
            for (lane, p) in ws.params.iter_mut().zip(params) {
                lane.0[l] = *p;
            }
        }
    }
    for i in 0..n {
        let (mut visc, mut pos, mut neg) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
        if per_row {
            for l in 0..LANES {
                let act = &lane_model(l).actuators[i];
                (visc[l], pos[l], neg[l]) =
                    (act.viscous, act.coulomb_positive, act.coulomb_negative);
            }
        } else {
            let act = &first_model.actuators[i];
            visc = [act.viscous; LANES];
            pos = [act.coulomb_positive; LANES];
            neg = [act.coulomb_negative; LANES];
        }
        let (x, y, t) = (q[i].0, v[i].0, tau[i].0);
        let mut applied = [0.0; LANES];
        for l in 0..LANES {
            check[l] += x[l] * 0.0 + y[l] * 0.0 + t[l] * 0.0;
            // `Actuator::friction` with two selects (which vectorise): the same bits.
            let coulomb =
                if y[l] > 0.0 { pos[l] } else { 0.0 } + if y[l] < 0.0 { neg[l] } else { 0.0 };
            applied[l] = t[l] - (visc[l] * y[l] + coulomb);
        }
        ws.applied[i].0 = applied;
    }
    match lanes {
        // SAFETY: the lane kernel is compiled for this workspace's ISA, which the CPU has;
        // its inputs are the model's (`params`, as long as the kernel takes).
        LaneFd::Kernel(k, _) | LaneFd::PerRow(k, _) => unsafe {
            let params = &ws.params[..inputs];
            k(q, v, ws.applied, params, qdd, &mut ws.work.pivots)
        },
        LaneFd::Passes => aba_passes(first_model, first_model, ws.work, q, v, ws.applied, qdd),
    }
    // Padding lanes hold a rest state, whose pivots are positive. A pivot is good when it
    // is finite (`p · 0 = 0`) and > 0 (the lowest, by selects that vectorise; NaN is
    // caught by the first test).
    let (mut finite_pivots, mut lowest) = ([0.0f64; LANES], [f64::INFINITY; LANES]);
    for pivot in &ws.work.pivots {
        for l in 0..LANES {
            let p = pivot.0[l];
            finite_pivots[l] += p * 0.0;
            lowest[l] = if p < lowest[l] { p } else { lowest[l] };
        }
    }
    let bad = (0..LANES).fold(false, |bad, l| {
        bad | (finite_pivots[l] != 0.0) | !(lowest[l] > 0.0)
    });
    if bad {
        for (i, pivot) in ws.work.pivots.iter().enumerate() {
            if let Some(&value) = pivot.0[..count]
                .iter()
                .find(|p| !(**p > 0.0 && p.is_finite()))
            {
                return Err((i, value));
            }
        }
    }
    for out in &qdd[..n] {
        for l in 0..LANES {
            check[l] += out.0[l] * 0.0;
        }
    }
    Ok(())
}

/// Rows `rows` one state at a time, row `r` on `model(r)`: the kernel or plant kernel `fd`
/// (shared by every row's model), or the generic passes on `f64`; the same bits as a lane of
/// [`groups`].
#[allow(clippy::too_many_arguments)]
fn one_by_one<'m>(
    model: impl Fn(usize) -> &'m Model,
    fd: Option<Fd<'_>>,
    d: &mut AbaBatchData,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
    qdd: &mut [f64],
    rows: core::ops::Range<usize>,
) -> core::result::Result<(), Failure> {
    let mut finite = true;
    let (tau_eff, pivots) = (&mut d.scratch, &mut d.pivots);
    for row in rows {
        let model = model(row);
        let n = model.nv();
        let s = row * n..(row + 1) * n;
        let (q, v, tau) = (&q[s.clone()], &v[s.clone()], &tau[s.clone()]);
        for i in 0..n {
            finite &= q[i].is_finite() & v[i].is_finite() & tau[i].is_finite();
        }
        subtract_friction(model, v, tau, tau_eff);
        let out = &mut qdd[s];
        match fd.and(model.fd()) {
            Some(fd) => fd.one(q, v, tau_eff, out, pivots),
            None => {
                aba_passes(model, model, &mut d.one, q, v, tau_eff, out);
                pivots.copy_from_slice(&d.one.pivots);
            }
        }
        if let Some(bad) = bad_pivot(pivots) {
            return Err(Some(bad));
        }
        finite &= out.iter().all(|x| x.is_finite());
    }
    if finite {
        Ok(())
    } else {
        Err(None)
    }
}

/// `out = tau − friction(v)`: the torque the articulated passes see.
pub(crate) fn subtract_friction(model: &Model, v: &[f64], tau: &[f64], out: &mut [f64]) {
    for (i, act) in model.actuators.iter().enumerate() {
        out[i] = tau[i] - act.friction(v[i]);
    }
}

/// The first pivot `(joint, value)` that is not finite and > 0.
pub(crate) fn bad_pivot(pivots: &[f64]) -> Option<(usize, f64)> {
    pivots
        .iter()
        .position(|d| !(*d > 0.0 && d.is_finite()))
        .map(|i| (i, pivots[i]))
}
