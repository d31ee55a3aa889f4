//! Forward dynamics of eight states held in lanes: [`aba_lanes`] (every lane) and
//! [`aba_lane`] (one lane), lane `l` on its own model, with the bits of [`crate::aba`] lane
//! by lane. For callers that keep their states in the lane kernels' layout (fvsc-sim's
//! lock-step RK4): nothing is copied into it and back.

use crate::algorithm::aba_batch::{finite, group, on_isa, shared_code, GroupWork, LaneJob};
use crate::algorithm::aba_batch::{AbaBatchData, Failure, LaneFd};
use crate::error::{Error, Result};
use crate::lanes::{Lanes, LANES};
use crate::model::Model;

/// The lane group on the caller's lanes, as a [`LaneJob`].
struct InLanes<'a, 'p, 'm> {
    models: &'a [&'m Model],
    lanes: LaneFd<'p>,
    ws: GroupWork<'a>,
    q: &'a [Lanes],
    v: &'a [Lanes],
    tau: &'a [Lanes],
    qdd: &'a mut [Lanes],
}

impl LaneJob for InLanes<'_, '_, '_> {
    #[inline(always)]
    fn run(self) -> core::result::Result<(), Failure> {
        let mut check = [0.0f64; LANES];
        let models = self.models;
        group(
            |l| models[l],
            self.lanes,
            LANES,
            self.ws,
            self.q,
            self.v,
            self.tau,
            self.qdd,
            &mut check,
        )
        .map_err(Some)?;
        finite(&check)
    }
}

/// Checks that `data` was made for `nv` joints and that `q`, `qd`, `tau` and `qdd` have `nv`
/// entries each.
fn check_sizes(
    nv: usize,
    data: &AbaBatchData,
    q: &[Lanes],
    qd: &[Lanes],
    tau: &[Lanes],
    qdd: &[Lanes],
) -> Result<()> {
    if data.work.len() != nv {
        return Err(Error::SizeMismatch {
            what: "batch data (dof)",
            expected: nv,
            got: data.work.len(),
        });
    }
    for (what, x) in [("q", q), ("qd", qd), ("tau", tau), ("qdd", qdd)] {
        if x.len() != nv {
            return Err(Error::SizeMismatch {
                what,
                expected: nv,
                got: x.len(),
            });
        }
    }
    Ok(())
}

/// Forward dynamics of [`LANES`] states held in lanes, lane `l` on `models[l]`:
/// [`crate::aba`] lane by lane, bit for bit. The lanes run one lane kernel when every model
/// runs the same generated code with lanes on this workspace's instruction set (as in
/// [`crate::aba_batch_each`]); otherwise, and when a lane fails, each lane runs
/// [`aba_lane`].
///
/// Arguments: `models` has [`LANES`] entries of one joint count `nv` (the workspace's); `q`,
/// `qd` (= q̇), `tau` and `qdd` have `nv` entries, entry `i` holding joint `i` of every lane
/// (`q[i].0[l]`). A lane without a state of its own should hold one its model can take (a
/// rest state: zeros). An error is the first failing lane's [`crate::aba`] error (the lanes
/// before it are written).
pub fn aba_lanes(
    models: &[&Model],
    data: &mut AbaBatchData,
    q: &[Lanes],
    qd: &[Lanes],
    tau: &[Lanes],
    qdd: &mut [Lanes],
) -> Result<()> {
    if models.len() != LANES {
        return Err(Error::SizeMismatch {
            what: "models (one per lane)",
            expected: LANES,
            got: models.len(),
        });
    }
    let n = models[0].nv();
    if let Some(k) = models.iter().position(|m| m.nv() != n) {
        return Err(Error::SizeMismatch {
            what: "dof of a lane's model (every lane's must be the first's)",
            expected: n,
            got: models[k].nv(),
        });
    }
    check_sizes(n, data, q, qd, tau, qdd)?;
    if let (_, Some(lanes)) = shared_code(models, data.isa) {
        let isa = data.isa;
        let AbaBatchData {
            tau: applied,
            params,
            work,
            ..
        } = &mut *data;
        let ws = GroupWork {
            params,
            applied,
            work,
        };
        let job = InLanes {
            models,
            lanes,
            ws,
            q,
            v: qd,
            tau,
            qdd: &mut *qdd,
        };
        if on_isa(isa, job).is_ok() {
            return Ok(());
        }
    }
    for (l, model) in models.iter().enumerate() {
        aba_lane(model, data, l, q, qd, tau, qdd)?;
    }
    Ok(())
}

/// Lane `lane` of [`aba_lanes`]' arguments on `model`: [`crate::aba`] on that lane's state,
/// its accelerations into lane `lane` of `qdd` (the other lanes are left as they are).
///
/// Arguments: `lane < LANES`; `q`, `qd`, `tau` and `qdd` have `nv` entries (`model`'s, which
/// must be the workspace's). An error is [`crate::aba`]'s.
pub fn aba_lane(
    model: &Model,
    data: &mut AbaBatchData,
    lane: usize,
    q: &[Lanes],
    qd: &[Lanes],
    tau: &[Lanes],
    qdd: &mut [Lanes],
) -> Result<()> {
    if lane >= LANES {
        return Err(Error::SizeMismatch {
            what: "lane (below LANES)",
            expected: LANES,
            got: lane,
        });
    }
    let n = model.nv();
    check_sizes(n, data, q, qd, tau, qdd)?;
    let (row, one) = (&mut data.row, &mut data.data);
    let (rq, rest) = row.split_at_mut(n);
    let (rv, rt) = rest.split_at_mut(n);
    for i in 0..n {
        (rq[i], rv[i], rt[i]) = (q[i].0[lane], qd[i].0[lane], tau[i].0[lane]);
    }
    let out = crate::aba(model, one, rq, rv, rt)?;
    for (x, a) in qdd.iter_mut().zip(out.iter()) {
        x.0[lane] = *a;
    }
    Ok(())
}
