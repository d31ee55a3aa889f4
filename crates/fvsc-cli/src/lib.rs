#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

use std::ffi::OsString;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use clap::{Parser, Subcommand};

mod parquet_out;
mod progress;
use fvsc_sim::output::{check_output, write_bytes_atomic};
use fvsc_sim::reproduce::Options;
use fvsc_sim::{reproduce, Record, ScenarioSpec, SimError};
pub use progress::line as progress_line;
use progress::Progress;

#[derive(Parser)]
#[command(
    name = "fvsc",
    version,
    about = "PD + fuzzy variable structure compensation on the PUMA 560"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// One controller in one case of a scenario (`simulate`, `pil`).
#[derive(clap::Args)]
struct RunArgs {
    /// Scenario file (default: the built-in scenarios/paper.toml).
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Controller name in the scenario (`pil`: pd_fvsc or a model-free fuzzy_sliding_mode).
    #[arg(long, default_value = fvsc_sim::scenario::PROPOSED)]
    controller: String,
    /// Case name in the scenario.
    #[arg(long, default_value = "paper_fig")]
    case: String,
}

#[derive(Subcommand)]
enum Command {
    /// The paper's comparison: every controller in every case of the scenario.
    Reproduce {
        /// Scenario file (default: the built-in scenarios/paper.toml).
        #[arg(long)]
        scenario: Option<PathBuf>,
        /// Write the table as JSON here.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Write one CSV per run (every control instant) into this folder.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Also run every noisy case with K seeds in parallel and report mean ± std.
        #[arg(long, default_value_t = 1)]
        seeds: u64,
        /// Instead, the PD-stiffness sweep: PD and the proposed controller with the PD's
        /// natural frequency ×1, ×½, ×¼ (same damping ratio) in the paper_fig cases.
        #[arg(long)]
        stiffness: bool,
        /// Also draw the analogues of the paper's Fig. 4 and Fig. 5 and the stiffness sweep to
        /// this PNG (matplotlib, in the Python package: `$FVSC_PYTHON`, else `python3`).
        #[arg(long, conflicts_with = "csv")]
        plot: Option<PathBuf>,
    },
    /// A study (sweep / Monte Carlo, `fvsc_sim::study::StudySpec`): every run on every core.
    Study {
        /// Study file (TOML), e.g. crates/fvsc-sim/scenarios/robustness.toml.
        file: PathBuf,
        /// Output: one row per run, `.parquet`, `.csv` or `.json`.
        #[arg(long, default_value = "study.csv")]
        out: PathBuf,
    },
    /// A fair comparison (`fvsc_sim::compare::CompareSpec`): every controller tuned by one
    /// protocol under one torque-activity budget, then re-run on held-out seeds and across a
    /// robustness set. The file is checked here; the search runs on Optuna in the Python
    /// package (`python3 -m fvsc compare`, or `$FVSC_PYTHON`), each trial in Rust.
    Compare {
        /// Comparison file (TOML), e.g. crates/fvsc-sim/scenarios/compare.toml.
        file: PathBuf,
        /// Output directory: report.md, its figures and summary.csv.
        #[arg(long, default_value = "compare")]
        out: PathBuf,
        /// Report the trials as they finish (count, rate, elapsed, ETA).
        #[arg(long)]
        progress: bool,
    },
    /// Generated dynamics (`puma_dyn::codegen`): straight-line Rust for one model's RNEA,
    /// mass matrix and forward dynamics, attached with `Model::with_kernel(&file::KERNEL)`.
    Codegen {
        /// A URDF file (its chain of revolute/prismatic joints), or `--built-in`.
        urdf: Option<PathBuf>,
        /// Rewrite the built-in kernels under crates/puma-dyn/src/generated/ (from the
        /// repository root).
        #[arg(long)]
        built_in: bool,
        /// Output file for a URDF's kernel.
        #[arg(long, default_value = "kernel.rs")]
        out: PathBuf,
    },
    /// Processor in the loop: one controller in one case with the controller on the emulated
    /// Cortex-M4F (QEMU mps2-an386, the firmware in firmware/) and the plant on the host.
    Pil {
        #[command(flatten)]
        run: RunArgs,
        /// Run length (s; default: the scenario's).
        #[arg(long)]
        duration: Option<f64>,
        /// Firmware image (default: $FVSC_FIRMWARE, else
        /// firmware/target/thumbv7em-none-eabihf/release/fvsc-firmware).
        #[arg(long)]
        firmware: Option<PathBuf>,
        /// QEMU executable.
        #[arg(long, default_value = "qemu-system-arm")]
        qemu: String,
        /// Longest wait for one reply of the board (s).
        #[arg(long, default_value_t = 10.0)]
        timeout: f64,
        /// Also run the same f32 law on the host and the f64 law: exit 1 unless the board's
        /// loop equals the host f32 loop bit for bit; print the distance to the f64 loop.
        #[arg(long)]
        check: bool,
        /// Write QEMU's single-step execution trace here (for counting instructions per step;
        /// slow, and about 70 bytes per executed instruction).
        #[arg(long)]
        trace: Option<PathBuf>,
        /// Write the board's trace as CSV here.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// One controller in one case: its trace as CSV, or a Parquet run file.
    Simulate {
        #[command(flatten)]
        run: RunArgs,
        /// Keep every n-th control instant in the output.
        #[arg(long, default_value_t = 1)]
        every: usize,
        /// Output, chosen by its extension: `.csv` (the trace), or `.parquet` (the trace, its
        /// metrics and its provenance: `fvsc.read_result` reads it, `fvsc.rerun` reruns it bit
        /// for bit). Any other extension is an error.
        #[arg(long, default_value = "run.csv")]
        out: PathBuf,
    },
}

fn spec(path: &Option<PathBuf>) -> fvsc_sim::Result<ScenarioSpec> {
    match path {
        Some(p) => ScenarioSpec::load(p),
        None => Ok(ScenarioSpec::paper()),
    }
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> SimError + '_ {
    move |source| SimError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// What a run of the command line gets from its caller besides the arguments.
#[derive(Default)]
pub struct Context<'a> {
    /// The Python interpreter that runs the parts written in Python (`compare`'s search,
    /// `reproduce --plot`): the `fvsc` package's own interpreter when it calls, else
    /// `$FVSC_PYTHON`, else `python3`.
    pub python: Option<OsString>,
    /// Set from another thread (Ctrl-C in Python) to stop the work at its next control instant.
    pub cancel: Option<&'a AtomicBool>,
}

impl Context<'_> {
    fn python(&self) -> OsString {
        self.python
            .clone()
            .or_else(|| std::env::var_os("FVSC_PYTHON"))
            .unwrap_or_else(|| "python3".into())
    }

    /// Runs `python -m fvsc._pycli ARGS` (the parts written in Python), returning its exit code.
    fn python_part(&self, args: &[OsString]) -> fvsc_sim::Result<i32> {
        let python = self.python();
        let status = std::process::Command::new(&python)
            .args(["-m", "fvsc._pycli"])
            .args(args)
            .status()
            .map_err(|source| SimError::Io {
                path: python.to_string_lossy().into_owned(),
                source,
            })?;
        Ok(status.code().unwrap_or(1))
    }
}

/// Runs one command; `Ok(code)` is the process's exit code.
fn run(command: Command, ctx: &Context) -> fvsc_sim::Result<i32> {
    match command {
        // `main_with` runs it (its errors are fvsc_pil's).
        Command::Pil { .. } => Err(SimError::spec("pil", "run by main_with")),
        Command::Reproduce {
            plot: Some(plot),
            scenario,
            json,
            seeds,
            stiffness,
            ..
        } => {
            // The figure is matplotlib's: the Python package runs the same reproduce and prints
            // the same table, then draws it.
            check_output(&plot, &["png"], "--plot")?;
            if let Some(path) = &json {
                check_output(path, &["json"], "--json")?;
            }
            let mut args: Vec<OsString> = vec!["reproduce".into(), "--plot".into(), plot.into()];
            if let Some(s) = scenario {
                args.extend(["--scenario".into(), s.into()]);
            }
            if let Some(j) = json {
                args.extend(["--json".into(), j.into()]);
            }
            args.extend(["--seeds".into(), seeds.to_string().into()]);
            if stiffness {
                args.push("--stiffness".into());
            }
            ctx.python_part(&args)
        }
        Command::Reproduce {
            scenario,
            json,
            csv,
            seeds,
            stiffness,
            plot: None,
        } => {
            let spec = spec(&scenario)?;
            if let Some(path) = &json {
                check_output(path, &["json"], "--json")?;
            }
            let spec = if stiffness {
                fvsc_sim::reproduce::stiffness_sweep(
                    &spec,
                    &[fvsc_sim::scenario::PD, fvsc_sim::scenario::PROPOSED],
                    &fvsc_sim::scenario::STIFFNESS_CASES,
                )?
            } else {
                spec
            };
            let cases = spec.case_names();
            let traces = match csv {
                Some(_) => cases
                    .iter()
                    .flat_map(|c| spec.controllers.keys().map(move |k| (c.clone(), k.clone())))
                    .collect(),
                None => Vec::new(),
            };
            let runs = cases.len() as u64 * spec.controllers.len() as u64 * seeds.max(1);
            let bar = Progress::new(runs, "runs");
            let tick = || bar.tick();
            let report = reproduce(
                &spec,
                &Options {
                    seeds,
                    traces,
                    progress: Some(&tick),
                    cancel: ctx.cancel,
                },
            );
            bar.finish();
            let report = report?;
            println!("{report}");
            if let Some(dir) = &csv {
                std::fs::create_dir_all(dir).map_err(io(dir))?;
                for (case, controller, run) in &report.traces {
                    run.trace
                        .to_csv(&dir.join(format!("{case}_{controller}.csv")))?;
                }
            }
            if let Some(path) = json {
                write_bytes_atomic(&path, report.to_json().as_bytes())?;
            }
            Ok(0)
        }
        Command::Study { file, out } => {
            let spec = fvsc_sim::StudySpec::load(&file)?;
            spec.validate()?;
            // The output is checked before the first run, not after the last.
            check_output(&out, &["parquet", "csv", "json"], "--out")?;
            let (points, runs) = spec.size();
            let bar = Progress::new(runs as u64, "runs");
            let tick = || bar.tick();
            let rows = fvsc_sim::run_study(&spec, None, Some(&tick), ctx.cancel);
            bar.finish();
            let rows = rows?;
            match out.extension().and_then(|e| e.to_str()) {
                Some("json") => {
                    write_bytes_atomic(&out, fvsc_sim::study::to_json(&rows).as_bytes())?
                }
                Some("csv") => {
                    write_bytes_atomic(&out, fvsc_sim::study::to_csv(&spec, &rows).as_bytes())?
                }
                _ => parquet_out::write(&out, &spec, &rows)?,
            };
            let failed = rows.iter().filter(|r| r.error.is_some()).count();
            println!(
                "{runs} runs ({points} points) -> {}; {failed} failed",
                out.display()
            );
            Ok(0)
        }
        Command::Compare {
            file,
            out,
            progress,
        } => {
            fvsc_sim::CompareSpec::load(&file)?.validate()?;
            if out.exists() && !out.is_dir() {
                return Err(SimError::spec(
                    "--out",
                    format!("{} exists and is not a directory", out.display()),
                ));
            }
            let mut args: Vec<OsString> =
                vec!["compare".into(), file.into(), "--out".into(), out.into()];
            if progress {
                args.push("--progress".into());
            }
            ctx.python_part(&args)
        }
        Command::Codegen {
            urdf,
            built_in,
            out,
        } => {
            let write = |path: &Path, text: String| write_bytes_atomic(path, text.as_bytes());
            if built_in {
                let dir = Path::new("crates/puma-dyn/src/generated");
                for (file, label, model, lanes) in puma_dyn::codegen::built_in_models() {
                    let path = dir.join(file);
                    write(
                        &path,
                        puma_dyn::codegen::generate(&model, label, "crate", lanes),
                    )?;
                    println!("wrote {}", path.display());
                }
                for (file, label, model) in puma_dyn::codegen::built_in_plants() {
                    let path = dir.join(file);
                    write(
                        &path,
                        puma_dyn::codegen::generate_plant(&model, label, "crate"),
                    )?;
                    println!("wrote {}", path.display());
                }
                return Ok(0);
            }
            let Some(urdf) = urdf else {
                return Err(SimError::BadChoice {
                    path: "codegen".into(),
                    allowed: "a URDF file or --built-in",
                    got: String::new(),
                });
            };
            check_output(&out, &["rs"], "--out")?;
            let model = puma_dyn::model_from_urdf_file(&urdf)
                .map_err(|source| SimError::Dynamics { source })?;
            let text = puma_dyn::codegen::try_generate(&model, model.name(), "puma_dyn", true)
                .map_err(|source| SimError::Dynamics { source })?;
            write(&out, text)?;
            println!("{} ({} DOF) -> {}", model.name(), model.nv(), out.display());
            Ok(0)
        }
        Command::Simulate {
            run:
                RunArgs {
                    scenario,
                    controller,
                    case,
                },
            every,
            out,
        } => {
            let spec = spec(&scenario)?;
            check_output(&out, &["parquet", "csv"], "--out")?;
            let r = if out.extension().and_then(|e| e.to_str()) == Some("parquet") {
                let record = Record::Every(every);
                let prov =
                    fvsc_sim::run_file::scenario_provenance(&spec, &case, &controller, 0, record)?;
                let (r, summary) = fvsc_sim::run_file::run_scenario(&prov, ctx.cancel)?;
                parquet_out::write_run(&out, &r, &summary, &prov)?;
                r
            } else {
                let s = spec.build()?;
                let r = s.run(
                    &case,
                    &controller,
                    0,
                    None,
                    Record::Every(every),
                    ctx.cancel,
                )?;
                r.trace.to_csv(&out)?;
                r
            };
            let col = |f: fn(&fvsc_sim::JointMetrics) -> f64| {
                r.metrics
                    .iter()
                    .map(|m| format!("{:.5}", f(m)))
                    .collect::<Vec<_>>()
                    .join(" / ")
            };
            println!(
                "{controller} in {case}: RMS error {} rad, overshoot {} %, wrote {}",
                col(|m| m.rms_error),
                col(|m| m.overshoot_pct),
                out.display()
            );
            Ok(0)
        }
    }
}

/// `fvsc pil`: the run on the board, and with `check` the host f32 and f64 runs beside it.
#[allow(clippy::too_many_arguments)]
fn pil(
    scenario: &Option<PathBuf>,
    controller: &str,
    case: &str,
    duration: Option<f64>,
    firmware: Option<PathBuf>,
    qemu: String,
    timeout: f64,
    check: bool,
    trace: Option<PathBuf>,
    out: Option<PathBuf>,
    cancel: Option<&AtomicBool>,
) -> Result<bool, Box<dyn std::error::Error>> {
    let mut spec = spec(scenario)?;
    if let Some(d) = duration {
        spec.duration = d;
    }
    if let Some(path) = &out {
        check_output(path, &["csv"], "--out")?;
    }
    if !(timeout.is_finite() && timeout > 0.0 && timeout <= 3600.0) {
        return Err(SimError::bad("--timeout", "must be in (0, 3600] s", timeout).into());
    }
    let s = spec.build()?;
    let firmware = firmware
        .or_else(|| std::env::var_os("FVSC_FIRMWARE").map(PathBuf::from))
        .unwrap_or_else(|| {
            PathBuf::from("firmware/target/thumbv7em-none-eabihf/release/fvsc-firmware")
        });
    let mut opts = fvsc_pil::PilOptions::new(firmware);
    opts.qemu = qemu;
    opts.timeout = std::time::Duration::from_secs_f64(timeout);
    opts.trace = trace;
    let board = fvsc_pil::run_case(
        &s,
        case,
        controller,
        &fvsc_pil::Target::Board(opts),
        Record::All,
        cancel,
    )?;
    let r = &board.result;
    let col = |f: fn(&fvsc_sim::JointMetrics) -> f64| {
        r.metrics
            .iter()
            .map(|m| format!("{:.6}", f(m)))
            .collect::<Vec<_>>()
            .join(" / ")
    };
    let state = board.ready.map_or(0, |b| b.state_bytes);
    println!(
        "{controller} in {case} on the board (QEMU mps2-an386, Cortex-M4F, f32): {} steps, \
         controller state {state} bytes, RMS error {} rad",
        r.trace.t.len(),
        col(|m| m.rms_error)
    );
    if let Some(path) = &out {
        r.trace.to_csv(path)?;
    }
    if !check {
        return Ok(true);
    }
    let host = fvsc_pil::run_case(
        &s,
        case,
        controller,
        &fvsc_pil::Target::HostF32,
        Record::All,
        cancel,
    )?;
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let (a, b) = (&r.trace, &host.result.trace);
    let same =
        bits(&a.q) == bits(&b.q) && bits(&a.qd) == bits(&b.qd) && bits(&a.tau) == bits(&b.tau);
    let f64run = s.run(case, controller, 0, None, Record::All, cancel)?;
    let worst = |x: &[f64], y: &[f64]| {
        x.iter()
            .zip(y)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max)
    };
    println!(
        "host f32 loop: {}; f64 loop: max |q - q_f64| = {:.3e} rad, max |tau - tau_f64| = {:.3e} N m",
        if same { "bit-identical (q, qd, tau at every step)" } else { "DIFFERENT" },
        worst(&a.q, &f64run.trace.q),
        worst(&a.tau, &f64run.trace.tau)
    );
    Ok(same)
}

/// Runs the command line on `args` (`args[0]` is the program's name, as `std::env::args_os`
/// gives it) and returns the exit code: 0 on success, 1 on an error (printed on stderr as
/// `fvsc: …`) or a failed `pil --check`, 2 on a usage error (clap's), the Python part's own
/// code for `compare` and `reproduce --plot`. `--help` and `--version` print and return 0.
/// Never exits the process itself, so the Python package can run it in its own.
pub fn main_with<I, T>(args: I, ctx: &Context) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return e.exit_code();
        }
    };
    // FVSC_ISA sets the whole process's instruction set: a bad value stops here, not silently.
    if let Err(e) = puma_dyn::Isa::from_env() {
        eprintln!("fvsc: {e}");
        return 2;
    }
    let result: Result<i32, Box<dyn std::error::Error>> = match cli.command {
        Command::Pil {
            run:
                RunArgs {
                    scenario,
                    controller,
                    case,
                },
            duration,
            firmware,
            qemu,
            timeout,
            check,
            trace,
            out,
        } => pil(
            &scenario,
            &controller,
            &case,
            duration,
            firmware,
            qemu,
            timeout,
            check,
            trace,
            out,
            ctx.cancel,
        )
        .map(|same| if same { 0 } else { 1 }),
        other => run(other, ctx).map_err(Into::into),
    };
    let code = match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("fvsc: {e}");
            1
        }
    };
    let _ = std::io::stdout().flush();
    code
}
