//! Progress on stderr with the count, the rate, the time elapsed and the time left: a bar on a
//! terminal (indicatif), otherwise one plain line at most every two seconds and one at the end.

use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// How often a plain line is printed when stderr is not a terminal.
const EVERY: Duration = Duration::from_secs(2);

/// One progress display of `total` items called `unit` (`runs`).
pub struct Progress {
    bar: Option<indicatif::ProgressBar>,
    total: u64,
    unit: &'static str,
    start: Instant,
    /// Items done and when the last plain line was printed.
    plain: Mutex<(u64, Instant)>,
}

/// `1.5 s`, `2 min 05 s`, `1 h 02 min`.
fn duration(s: f64) -> String {
    if !s.is_finite() {
        return "?".into();
    }
    let s = s.max(0.0);
    if s < 60.0 {
        format!("{s:.1} s")
    } else if s < 3600.0 {
        format!("{} min {:02} s", (s / 60.0) as u64, (s % 60.0) as u64)
    } else {
        format!(
            "{} h {:02} min",
            (s / 3600.0) as u64,
            ((s % 3600.0) / 60.0) as u64
        )
    }
}

/// The plain line: `120/640 runs, 85.2 runs/s, elapsed 1.4 s, ETA 6.1 s`.
pub fn line(done: u64, total: u64, unit: &str, elapsed: f64) -> String {
    let rate = if elapsed > 0.0 {
        done as f64 / elapsed
    } else {
        f64::NAN
    };
    let eta = if done > 0 {
        (total - done.min(total)) as f64 / rate
    } else {
        f64::NAN
    };
    let rate = if rate.is_finite() {
        format!("{rate:.1}")
    } else {
        "?".into()
    };
    format!(
        "{done}/{total} {unit}, {rate} {unit}/s, elapsed {}, ETA {}",
        duration(elapsed),
        duration(eta)
    )
}

impl Progress {
    /// A display of `total` items; a bar when stderr is a terminal.
    pub fn new(total: u64, unit: &'static str) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let style = indicatif::ProgressStyle::with_template(&format!(
                "{{pos}}/{{len}} {unit} [{{bar:30}}] {{per_sec}}, elapsed {{elapsed}}, ETA {{eta}}"
            ))
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
            indicatif::ProgressBar::new(total).with_style(style)
        });
        let now = Instant::now();
        Self {
            bar,
            total,
            unit,
            start: now,
            plain: Mutex::new((0, now)),
        }
    }

    /// One more item done.
    pub fn tick(&self) {
        if let Some(bar) = &self.bar {
            bar.inc(1);
            return;
        }
        let mut g = self.plain.lock().unwrap_or_else(|p| p.into_inner());
        g.0 += 1;
        let now = Instant::now();
        if now.duration_since(g.1) >= EVERY && g.0 < self.total {
            g.1 = now;
            let elapsed = now.duration_since(self.start).as_secs_f64();
            eprintln!("{}", line(g.0, self.total, self.unit, elapsed));
        }
    }

    /// Clears the bar, or prints the last plain line.
    pub fn finish(&self) {
        match &self.bar {
            Some(bar) => bar.finish_and_clear(),
            None => {
                let done = self.plain.lock().unwrap_or_else(|p| p.into_inner()).0;
                let elapsed = self.start.elapsed().as_secs_f64();
                eprintln!("{}", line(done, self.total, self.unit, elapsed));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::line;

    #[test]
    fn the_plain_line_has_the_count_the_rate_the_time_and_the_time_left() {
        assert_eq!(
            line(100, 400, "runs", 2.0),
            "100/400 runs, 50.0 runs/s, elapsed 2.0 s, ETA 6.0 s"
        );
        assert_eq!(
            line(0, 10, "runs", 0.0),
            "0/10 runs, ? runs/s, elapsed 0.0 s, ETA ?"
        );
        assert_eq!(
            line(1, 61, "runs", 5.0),
            "1/61 runs, 0.2 runs/s, elapsed 5.0 s, ETA 5 min 00 s"
        );
    }
}
