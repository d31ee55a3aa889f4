//! `fvsc reproduce` (the paper's comparison) and `fvsc simulate` (one controller, one run).

use std::collections::BTreeMap;
use std::path::PathBuf;

use clap::{Parser, Subcommand};
use fvsc::scenario::{Cell, ScenarioFile, Table, CONTROLLERS, N};
use rayon::prelude::*;

#[derive(Parser)]
#[command(
    name = "fvsc",
    about = "PD + fuzzy variable structure compensation on the PUMA 560"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The paper's comparison: every controller, sine without and with 40 % noise.
    Reproduce {
        /// Scenario file.
        #[arg(long, default_value = "scenarios/paper.toml")]
        scenario: PathBuf,
        /// Write the table as JSON here.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Write one CSV per run into this folder.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Run the noise scenario with K seeds in parallel and report mean ± std.
        #[arg(long, default_value_t = 1)]
        seeds: u64,
    },
    /// One controller, one run, CSV out.
    Simulate {
        /// Scenario file (gains, plant, reference).
        #[arg(long)]
        config: PathBuf,
        /// Controller key (pd, pd_fvsc, pd_fvsc_serial, smc_sign, smc_sat, fuzzy_smc).
        #[arg(long, default_value = "pd_fvsc")]
        controller: String,
        /// Add the scenario's band-limited noise.
        #[arg(long)]
        noise: bool,
        /// CSV output path.
        #[arg(long, default_value = "run.csv")]
        out: PathBuf,
    },
}

fn fmt3(v: &[f64], digits: usize) -> String {
    v.iter()
        .map(|x| format!("{x:.digits$}"))
        .collect::<Vec<_>>()
        .join(" / ")
}

fn print_table(table: &Table) {
    for (scenario, cells) in &table.scenarios {
        println!("\nscenario {scenario} (per joint 1 / 2 / 3)");
        println!(
            "{:<16} {:>22} {:>28} {:>28} {:>28} {:>24}",
            "controller",
            "overshoot %",
            "RMS error (rad)",
            "max |e| (rad)",
            "chattering (N m/s)",
            "RMS torque (N m)"
        );
        for key in CONTROLLERS {
            if let Some(c) = cells.get(key) {
                println!(
                    "{:<16} {:>22} {:>28} {:>28} {:>28} {:>24}",
                    key,
                    fmt3(&c.overshoot_pct, 2),
                    fmt3(&c.rms_error, 5),
                    fmt3(&c.max_abs_error, 5),
                    fmt3(&c.chattering, 0),
                    fmt3(&c.rms_torque, 1)
                );
            }
        }
    }
}

fn run() -> fvsc::Result<()> {
    match Cli::parse().command {
        Command::Reproduce {
            scenario,
            json,
            csv,
            seeds,
        } => {
            let file = ScenarioFile::load(&scenario)?;
            let std = file.noise_std()?;
            println!("noise: band-limited white torque, std = {} N m (0.4 x peak |tau| of noise-free PD), hold {} s", fmt3(&std, 2), file.noise.sample_time);
            let jobs: Vec<(&str, &str)> = ["sine", "sine_noise"]
                .iter()
                .flat_map(|s| CONTROLLERS.iter().map(move |c| (*s, *c)))
                .collect();
            let results: Vec<fvsc::Result<(String, String, Cell, fvsc::sim::SimResult)>> = jobs
                .par_iter()
                .map(|(s, c)| {
                    let noise = if *s == "sine_noise" {
                        Some(&std[..])
                    } else {
                        None
                    };
                    let r = file.run(c, noise, file.noise.seed)?;
                    Ok((s.to_string(), c.to_string(), file.cell(&r), r))
                })
                .collect();
            let mut table = Table::default();
            for r in results {
                let (s, c, cell, run) = r?;
                if let Some(dir) = &csv {
                    std::fs::create_dir_all(dir).map_err(|e| fvsc::Error::Io {
                        path: dir.display().to_string(),
                        reason: e.to_string(),
                    })?;
                    run.to_csv(&dir.join(format!("{s}_{c}.csv")))?;
                }
                table
                    .scenarios
                    .entry(s)
                    .or_insert_with(BTreeMap::new)
                    .insert(c, cell);
            }
            print_table(&table);
            if seeds > 1 {
                let bar = indicatif::ProgressBar::new(seeds * CONTROLLERS.len() as u64);
                let runs: Vec<fvsc::Result<(String, Cell)>> = (0..seeds)
                    .into_par_iter()
                    .flat_map(|seed| CONTROLLERS.par_iter().map(move |c| (seed, *c)))
                    .map(|(seed, c)| {
                        let r = file.run(c, Some(&std), file.noise.seed + seed)?;
                        bar.inc(1);
                        Ok((c.to_string(), file.cell(&r)))
                    })
                    .collect();
                bar.finish_and_clear();
                let mut by: BTreeMap<String, Vec<Cell>> = BTreeMap::new();
                for r in runs {
                    let (c, cell) = r?;
                    by.entry(c).or_default().push(cell);
                }
                println!("\nsine_noise over {seeds} seeds: RMS error mean ± std (rad), per joint");
                for key in CONTROLLERS {
                    let cells = &by[key];
                    let stats: Vec<String> = (0..N)
                        .map(|j| {
                            let v: Vec<f64> = cells.iter().map(|c| c.rms_error[j]).collect();
                            let m = v.iter().sum::<f64>() / v.len() as f64;
                            let s = (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>()
                                / (v.len() as f64 - 1.0).max(1.0))
                            .sqrt();
                            format!("{m:.5} ± {s:.5}")
                        })
                        .collect();
                    println!("{key:<16} {}", stats.join(" / "));
                }
            }
            if let Some(path) = json {
                let text = serde_json::to_string_pretty(&table)
                    .map_err(|e| fvsc::Error::Config(e.to_string()))?;
                std::fs::write(&path, text).map_err(|e| fvsc::Error::Io {
                    path: path.display().to_string(),
                    reason: e.to_string(),
                })?;
            }
            Ok(())
        }
        Command::Simulate {
            config,
            controller,
            noise,
            out,
        } => {
            let file = ScenarioFile::load(&config)?;
            let std = if noise { Some(file.noise_std()?) } else { None };
            let r = file.run(&controller, std.as_deref(), file.noise.seed)?;
            r.to_csv(&out)?;
            let cell = file.cell(&r);
            println!(
                "{controller}: RMS error {} rad, overshoot {} %, wrote {}",
                fmt3(&cell.rms_error, 5),
                fmt3(&cell.overshoot_pct, 2),
                out.display()
            );
            Ok(())
        }
    }
}

fn main() {
    if let Err(e) = run() {
        eprintln!("fvsc: {e}");
        std::process::exit(1);
    }
}
