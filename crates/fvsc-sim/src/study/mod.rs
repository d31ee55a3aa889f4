//! Studies: parameter sweeps and Monte Carlo robustness over a base [`ScenarioSpec`](crate::ScenarioSpec).
//!
//! A [`StudySpec`] is a base scenario plus factors, each a list of values (a grid) or a
//! distribution (uniform, normal, log-uniform) over any field path of the scenario
//! (`plant.payload.mass`, `plant.mass_scale`, `controllers.pd.kp`, `cases.x.noise.relative`,
//! `control_dt`, …). The grid's points (first factor slowest) times `runs` samples of the
//! distributions (independent draws, or a Latin hypercube) are the study's *points*; every
//! point runs every chosen (case, controller) pair, and those are its numbered *runs*:
//! run `i = (point · cases + case) · controllers + controller`.
//!
//! **Determinism.** A point's sampled values and its noise seed (the case's seed plus
//! [`point_seed`]`(seed, point)`) are functions of the root seed and the point's index only;
//! controllers in a point face the same noise (paired comparisons). So any split of the runs
//! over threads, processes or machines ([`run_study`] with a subset of indices) gives
//! bit-identical rows. A run that fails (diverged, a sampled value out of its domain, …) is
//! a row with its error, never the end of the study.
//!
//! The module's files: `spec` (the format, its checks and the field paths), `sample` (the
//! seeds and the distributions), `run` (running the runs), `table` (the rows as CSV and JSON).
//! A new sampler goes in `sample`, a new output column in `table` (and `Row`).

mod run;
mod sample;
mod spec;
mod table;

pub use run::run_study;
pub use sample::point_seed;
pub use spec::{
    get_path, set_path, Factor, Row, Sampling, StudySpec, MAX_PATH_LEN, MAX_PATH_SEGMENTS, MAX_RUNS,
};
pub use table::{column_names, columns, layout, to_csv, to_json, Column, Source};
