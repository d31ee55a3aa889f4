//! What a run keeps: the recorder's choice ([`Record`]), the recorded rows ([`Trace`]) and the
//! finished run ([`SimResult`]).

use crate::error::{Result, SimError};
use crate::metrics::JointMetrics;

/// What a run keeps besides its metrics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Record {
    /// Every control instant (the default).
    #[default]
    All,
    /// Every n-th control instant (`k % n == 0`), n ≥ 1.
    Every(usize),
    /// No trace: only the online metrics (constant memory).
    MetricsOnly,
}

impl Record {
    pub(crate) fn keeps(&self, k: usize) -> bool {
        match *self {
            Record::All => true,
            Record::Every(n) => k.is_multiple_of(n),
            Record::MetricsOnly => false,
        }
    }
}

/// The recorded rows of a run, each table flat and row-major (`rows × dof`, `theta` `rows ×
/// n_parameters`).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Trace {
    /// Joints.
    pub dof: usize,
    /// Adaptive parameters per row (0 for laws that do not adapt).
    pub n_parameters: usize,
    /// Times (s).
    pub t: Vec<f64>,
    /// Positions.
    pub q: Vec<f64>,
    /// Velocities.
    pub qd: Vec<f64>,
    /// Desired positions.
    pub q_des: Vec<f64>,
    /// Errors `q_des − q`.
    pub error: Vec<f64>,
    /// Applied torques (after saturation).
    pub tau: Vec<f64>,
    /// External disturbance torque.
    pub disturbance: Vec<f64>,
    /// PD part of the torque.
    pub tau_pd: Vec<f64>,
    /// Model-based part.
    pub tau_model: Vec<f64>,
    /// Switching / fuzzy / adaptive part.
    pub tau_switching: Vec<f64>,
    /// The controller's adaptive parameters after each step.
    pub theta: Vec<f64>,
}

/// The per-joint tables of a [`Trace`], in CSV order, with their names.
pub const TABLES: [&str; 9] = [
    "q",
    "qd",
    "q_des",
    "error",
    "tau",
    "disturbance",
    "tau_pd",
    "tau_model",
    "tau_switching",
];

impl Trace {
    /// An empty trace for `dof` joints and `n_parameters` adaptive parameters with room for
    /// the rows `record` keeps of `instants` control instants (one allocation per table, not a
    /// doubling per growth); a trace too large for memory is an error, not an abort.
    pub(crate) fn for_run(
        dof: usize,
        n_parameters: usize,
        record: Record,
        instants: usize,
    ) -> Result<Self> {
        let rows = match record {
            Record::All => instants,
            Record::Every(e) => (instants - 1) / e.max(1) + 1,
            Record::MetricsOnly => 0,
        };
        let oom = |per_row: usize| SimError::OutOfMemory {
            what: format!(
                "the trace ({rows} rows; record fewer with Record::Every or MetricsOnly)"
            ),
            bytes: rows as f64 * per_row as f64 * 8.0,
        };
        let mut trace = Trace {
            dof,
            n_parameters,
            ..Trace::default()
        };
        trace.t.try_reserve_exact(rows).map_err(|_| oom(1))?;
        let reserve = |v: &mut Vec<f64>, per_row: usize| -> Result<()> {
            let len = rows.checked_mul(per_row).ok_or_else(|| oom(per_row))?;
            v.try_reserve_exact(len).map_err(|_| oom(per_row))
        };
        for v in trace.tables_mut() {
            reserve(v, dof)?;
        }
        reserve(&mut trace.theta, n_parameters)?;
        Ok(trace)
    }

    /// Appends one row: time, state `x = (q, q̇)`, desired positions, the law's terms, the
    /// disturbance and the adaptive parameters.
    pub(crate) fn push<const N: usize>(
        &mut self,
        t: f64,
        x: &[f64],
        q_des: &[f64; N],
        terms: &fvsc_core::control::Terms<f64, N>,
        disturbance: &[f64; N],
        theta: &[f64],
    ) {
        self.t.push(t);
        self.q.extend_from_slice(&x[..N]);
        self.qd.extend_from_slice(&x[N..2 * N]);
        self.q_des.extend_from_slice(q_des);
        self.error.extend((0..N).map(|j| q_des[j] - x[j]));
        self.tau.extend_from_slice(&terms.torque);
        self.disturbance.extend_from_slice(disturbance);
        self.tau_pd.extend_from_slice(&terms.pd);
        self.tau_model.extend_from_slice(&terms.model);
        self.tau_switching.extend_from_slice(&terms.switching);
        self.theta.extend_from_slice(theta);
    }

    fn tables_mut(&mut self) -> [&mut Vec<f64>; 9] {
        [
            &mut self.q,
            &mut self.qd,
            &mut self.q_des,
            &mut self.error,
            &mut self.tau,
            &mut self.disturbance,
            &mut self.tau_pd,
            &mut self.tau_model,
            &mut self.tau_switching,
        ]
    }

    /// Recorded rows.
    pub fn rows(&self) -> usize {
        self.t.len()
    }
    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// The per-joint tables in [`TABLES`] order.
    pub fn tables(&self) -> [&[f64]; 9] {
        [
            &self.q,
            &self.qd,
            &self.q_des,
            &self.error,
            &self.tau,
            &self.disturbance,
            &self.tau_pd,
            &self.tau_model,
            &self.tau_switching,
        ]
    }
    /// Column `j < dof` of a per-joint table.
    pub fn column(&self, table: &[f64], j: usize) -> Vec<f64> {
        if j >= self.dof {
            return Vec::new();
        }
        table.iter().skip(j).step_by(self.dof).copied().collect()
    }
    /// Row `k` of a per-joint table.
    pub fn row<'t>(&self, table: &'t [f64], k: usize) -> &'t [f64] {
        &table[k * self.dof..(k + 1) * self.dof]
    }

    /// Every column as CSV text: the run file's columns ([`crate::run_file::column_names`]:
    /// `t, q_0.., qd_0.., q_des_0.., error_0.., tau_0.., disturbance_0.., tau_pd_0..,
    /// tau_model_0.., tau_switching_0.., theta_0..`, every index 0-based).
    pub fn to_csv_string(&self) -> String {
        use std::fmt::Write as _;
        let mut out = crate::run_file::column_names(self.dof, self.n_parameters).join(",");
        out.push('\n');
        for k in 0..self.rows() {
            let _ = write!(out, "{}", self.t[k]);
            for table in self.tables() {
                for v in self.row(table, k) {
                    let _ = write!(out, ",{v}");
                }
            }
            let p = self.n_parameters;
            for v in &self.theta[k * p..(k + 1) * p] {
                let _ = write!(out, ",{v}");
            }
            out.push('\n');
        }
        out
    }

    /// Writes [`Trace::to_csv_string`] to `path`, atomically
    /// ([`crate::output::write_atomic`]).
    pub fn to_csv(&self, path: &std::path::Path) -> Result<()> {
        crate::output::write_bytes_atomic(path, self.to_csv_string().as_bytes())
    }
}

/// A finished run: the recorded rows (per [`Record`]) and the metrics of every control instant.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct SimResult {
    /// What the recorder kept.
    pub trace: Trace,
    /// Per-joint metrics over every control instant (not only the recorded ones).
    pub metrics: Vec<JointMetrics>,
    /// Control instants simulated.
    pub steps: usize,
    /// The control period (s).
    pub control_dt: f64,
}
