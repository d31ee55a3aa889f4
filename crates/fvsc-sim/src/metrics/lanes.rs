//! [`MetricsAccumulator::push`] for up to eight runs at once, for the lock-step simulator
//! ([`crate::lockstep`]): the running sums of every joint of every lane as arrays over the
//! lanes, updated with selects instead of each run's branches, so that the compiler turns them
//! into SIMD arithmetic.
//!
//! Each lane keeps its own run's sums in its own order (one instant after the other, as the
//! run alone adds them), so a run's metrics are the same bits in lanes and alone: the lanes
//! compute both sides of every branch of `push` and select the side the run alone would take.
//! A run whose metrics need more than the tracking sums (a set-point reference's step
//! metrics, or the torque columns of the high-frequency share) stays out of the lanes and
//! pushes its own accumulator.

use super::{Joint, MetricsAccumulator};

/// Runs per group (the lock-step simulator's lanes).
pub(crate) const LANES: usize = 8;

type L = [f64; LANES];
type C = [usize; LANES];

/// One joint's running sums ([`Joint`]'s tracking fields) in every lane.
#[derive(Clone, Copy, Debug)]
struct JointLanes {
    n: C,
    sum_e2: L,
    max_abs: L,
    sum_abs: L,
    sum_t_abs: L,
    first: [L; 3],
    t_first: L,
    last: [L; 3],
    t_last: L,
    tail_sum: L,
    tail_n: C,
    q_des_min: L,
    q_des_max: L,
    q_min: L,
    q_max: L,
    window_sum_e: L,
    window_sum_e2: L,
    window_tv: L,
    window_n: C,
    e_min: L,
    e_max: L,
    window_sum_tau2: L,
    window_peak_tau: L,
    sum_tau2: L,
    peak_tau: L,
    total_variation: L,
    tau_prev: L,
}

impl JointLanes {
    const ZERO: JointLanes = JointLanes {
        n: [0; LANES],
        sum_e2: [0.0; LANES],
        max_abs: [0.0; LANES],
        sum_abs: [0.0; LANES],
        sum_t_abs: [0.0; LANES],
        first: [[0.0; LANES]; 3],
        t_first: [0.0; LANES],
        last: [[0.0; LANES]; 3],
        t_last: [0.0; LANES],
        tail_sum: [0.0; LANES],
        tail_n: [0; LANES],
        q_des_min: [0.0; LANES],
        q_des_max: [0.0; LANES],
        q_min: [0.0; LANES],
        q_max: [0.0; LANES],
        window_sum_e: [0.0; LANES],
        window_sum_e2: [0.0; LANES],
        window_tv: [0.0; LANES],
        window_n: [0; LANES],
        e_min: [0.0; LANES],
        e_max: [0.0; LANES],
        window_sum_tau2: [0.0; LANES],
        window_peak_tau: [0.0; LANES],
        sum_tau2: [0.0; LANES],
        peak_tau: [0.0; LANES],
        total_variation: [0.0; LANES],
        tau_prev: [0.0; LANES],
    };
}

/// Calls `$m!(field)` for every field of [`JointLanes`] that is a [`Joint`] field of the same
/// name: the load and the store list them once.
macro_rules! same_name_fields {
    ($m:ident) => {
        $m!(sum_e2);
        $m!(max_abs);
        $m!(sum_abs);
        $m!(sum_t_abs);
        $m!(t_first);
        $m!(t_last);
        $m!(tail_sum);
        $m!(window_sum_e);
        $m!(window_sum_e2);
        $m!(window_tv);
        $m!(window_sum_tau2);
        $m!(window_peak_tau);
        $m!(sum_tau2);
        $m!(peak_tau);
        $m!(total_variation);
        $m!(tau_prev);
        $m!(n);
        $m!(tail_n);
        $m!(window_n);
    };
}

/// The running metrics of up to eight runs of `N` joints, one run per lane.
#[derive(Clone, Debug)]
pub(crate) struct MetricsLanes<const N: usize> {
    joints: [JointLanes; N],
    /// Per lane: the first instant after the transient ([`MetricsAccumulator`]'s `skip`).
    skip: C,
    /// Per lane: the first instant of the last 10 % (`tail_start`).
    tail_start: C,
    /// Which lanes hold a run's sums.
    held: [bool; LANES],
    /// The instant's inputs, joint by joint, and the lanes that take it.
    q: [L; N],
    q_des: [L; N],
    tau: [L; N],
    taken: [bool; LANES],
}

impl<const N: usize> MetricsLanes<N> {
    /// No lane held.
    pub(crate) fn new() -> Self {
        Self {
            joints: [JointLanes::ZERO; N],
            skip: [0; LANES],
            tail_start: [0; LANES],
            held: [false; LANES],
            q: [[0.0; LANES]; N],
            q_des: [[0.0; LANES]; N],
            tau: [[0.0; LANES]; N],
            taken: [false; LANES],
        }
    }

    /// Takes `acc`'s sums into lane `l` when its metrics are the tracking sums alone (no step
    /// metrics, no torque columns) of `N` joints; `false` (and nothing taken) otherwise.
    pub(crate) fn load(&mut self, l: usize, acc: &MetricsAccumulator) -> bool {
        if acc.step.is_some() || acc.torque.is_some() || acc.joints.len() != N {
            return false;
        }
        self.skip[l] = acc.skip;
        self.tail_start[l] = acc.tail_start;
        for (lanes, a) in self.joints.iter_mut().zip(&acc.joints) {
            macro_rules! load {
                ($f:ident) => {
                    lanes.$f[l] = a.$f;
                };
            }
            same_name_fields!(load);
            (lanes.first[0][l], lanes.first[1][l], lanes.first[2][l]) = a.first;
            (lanes.last[0][l], lanes.last[1][l], lanes.last[2][l]) = a.last;
            (lanes.q_des_min[l], lanes.q_des_max[l]) = a.q_des_range;
            (lanes.q_min[l], lanes.q_max[l]) = a.q_range;
            (lanes.e_min[l], lanes.e_max[l]) = a.e_range;
        }
        self.held[l] = true;
        true
    }

    /// Whether lane `l` holds a run's sums (its run's instants go through [`Self::take`]).
    pub(crate) fn holds(&self, l: usize) -> bool {
        self.held[l]
    }

    /// Hands lane `l`'s sums back to `acc` (which it was loaded from) and frees the lane.
    pub(crate) fn store(&mut self, l: usize, acc: &mut MetricsAccumulator) {
        if !std::mem::take(&mut self.held[l]) {
            return;
        }
        for (lanes, a) in self.joints.iter().zip(acc.joints.iter_mut()) {
            store_joint(lanes, l, a);
        }
    }

    /// Lane `l`'s inputs at this instant: positions, desired positions, torques (`N` each).
    pub(crate) fn take(&mut self, l: usize, q: &[f64], q_des: &[f64; N], tau: &[f64; N]) {
        for j in 0..N {
            self.q[j][l] = q[j];
            self.q_des[j][l] = q_des[j];
            self.tau[j][l] = tau[j];
        }
        self.taken[l] = true;
    }

    /// Instant `k` (at time `t`, the same in every lane of a group) into every lane that took
    /// it ([`Self::take`]): [`MetricsAccumulator::push`] lane by lane, the same bits.
    pub(crate) fn push(&mut self, k: usize, t: f64) {
        let on = std::mem::replace(&mut self.taken, [false; LANES]);
        let mut tail = [false; LANES];
        let mut window = [false; LANES];
        for l in 0..LANES {
            tail[l] = on[l] && k >= self.tail_start[l];
            window[l] = on[l] && k >= self.skip[l];
        }
        for j in 0..N {
            push_joint(
                &mut self.joints[j],
                (&self.q[j], &self.q_des[j], &self.tau[j]),
                t,
                (&on, &tail, &window),
            );
        }
    }
}

/// `if m { a } else { b }`.
#[inline(always)]
fn pick(m: bool, a: f64, b: f64) -> f64 {
    if m {
        a
    } else {
        b
    }
}

/// One joint of [`MetricsLanes::push`]: every lane computes [`MetricsAccumulator::push`]'s
/// update and keeps it where its masks say the run alone makes it.
#[inline(always)]
fn push_joint(
    acc: &mut JointLanes,
    (q, q_des, tau): (&L, &L, &L),
    t: f64,
    (on, tail, window): (&[bool; LANES], &[bool; LANES], &[bool; LANES]),
) {
    for l in 0..LANES {
        let (qj, dj, tj) = (q[l], q_des[l], tau[l]);
        let e = dj - qj;
        let a = e.abs();
        let (on, tail, window) = (on[l], tail[l], window[l]);
        let first = on && acc.n[l] == 0;
        acc.sum_e2[l] = pick(on, acc.sum_e2[l] + e * e, acc.sum_e2[l]);
        acc.max_abs[l] = pick(on, acc.max_abs[l].max(a), acc.max_abs[l]);
        acc.sum_abs[l] = pick(on, acc.sum_abs[l] + a, acc.sum_abs[l]);
        acc.sum_t_abs[l] = pick(on, acc.sum_t_abs[l] + t * a, acc.sum_t_abs[l]);
        let cur = [a, e * e, t * a];
        for (i, c) in cur.into_iter().enumerate() {
            acc.first[i][l] = pick(first, c, acc.first[i][l]);
            acc.last[i][l] = pick(on, c, acc.last[i][l]);
        }
        acc.t_first[l] = pick(first, t, acc.t_first[l]);
        acc.t_last[l] = pick(on, t, acc.t_last[l]);
        acc.tail_sum[l] = pick(tail, acc.tail_sum[l] + e, acc.tail_sum[l]);
        acc.tail_n[l] += tail as usize;
        acc.q_des_min[l] = pick(window, acc.q_des_min[l].min(dj), acc.q_des_min[l]);
        acc.q_des_max[l] = pick(window, acc.q_des_max[l].max(dj), acc.q_des_max[l]);
        acc.q_min[l] = pick(window, acc.q_min[l].min(qj), acc.q_min[l]);
        acc.q_max[l] = pick(window, acc.q_max[l].max(qj), acc.q_max[l]);
        acc.window_sum_e[l] = pick(window, acc.window_sum_e[l] + e, acc.window_sum_e[l]);
        acc.window_sum_e2[l] = pick(window, acc.window_sum_e2[l] + e * e, acc.window_sum_e2[l]);
        let tv = (tj - acc.tau_prev[l]).abs();
        let window_tv = window && acc.window_n[l] > 0;
        acc.window_tv[l] = pick(window_tv, acc.window_tv[l] + tv, acc.window_tv[l]);
        acc.window_n[l] += window as usize;
        acc.e_min[l] = pick(window, acc.e_min[l].min(e), acc.e_min[l]);
        acc.e_max[l] = pick(window, acc.e_max[l].max(e), acc.e_max[l]);
        acc.window_sum_tau2[l] = pick(
            window,
            acc.window_sum_tau2[l] + tj * tj,
            acc.window_sum_tau2[l],
        );
        acc.window_peak_tau[l] = pick(
            window,
            acc.window_peak_tau[l].max(tj.abs()),
            acc.window_peak_tau[l],
        );
        acc.sum_tau2[l] = pick(on, acc.sum_tau2[l] + tj * tj, acc.sum_tau2[l]);
        acc.peak_tau[l] = pick(on, acc.peak_tau[l].max(tj.abs()), acc.peak_tau[l]);
        let total_variation = on && acc.n[l] > 0;
        acc.total_variation[l] = pick(
            total_variation,
            acc.total_variation[l] + tv,
            acc.total_variation[l],
        );
        acc.tau_prev[l] = pick(on, tj, acc.tau_prev[l]);
        acc.n[l] += on as usize;
    }
}

/// Lane `l` of `lanes` into `a`.
fn store_joint(lanes: &JointLanes, l: usize, a: &mut Joint) {
    macro_rules! store {
        ($f:ident) => {
            a.$f = lanes.$f[l];
        };
    }
    same_name_fields!(store);
    a.first = (lanes.first[0][l], lanes.first[1][l], lanes.first[2][l]);
    a.last = (lanes.last[0][l], lanes.last[1][l], lanes.last[2][l]);
    a.q_des_range = (lanes.q_des_min[l], lanes.q_des_max[l]);
    a.q_range = (lanes.q_min[l], lanes.q_max[l]);
    a.e_range = (lanes.e_min[l], lanes.e_max[l]);
}
