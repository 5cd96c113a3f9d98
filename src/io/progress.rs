//! Progress of a run or a sweep: a bar on a terminal; off a terminal (a
//! batch job's log), a line every `--progress-every` with the share of the
//! ticks done and the time to go.

use std::sync::atomic::{AtomicU64, Ordering};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Writes `line` and its newline to stderr in one `write`, not in the pieces
/// `eprintln!` writes (each argument and the newline apart). Under `mpirun`
/// every rank's stderr is forwarded through one stream: a line written in
/// pieces can be cut by another rank's (CI once read "MPI rank MPI rank 2 of
/// 3"). A line under the pipe's atomic size (4096 bytes) arrives whole.
pub fn line_to_stderr(line: &str) {
    use std::io::Write as _;
    let mut bytes = Vec::with_capacity(line.len() + 1);
    bytes.extend_from_slice(line.as_bytes());
    bytes.push(b'\n');
    // Nothing to do if stderr is gone: the line was news, not a result.
    let _ = std::io::stderr().lock().write_all(&bytes);
}

/// Progress of a run: a bar on a terminal; off a terminal (a batch job's
/// log), one line every `log_every`.
pub struct Progress {
    bar: ProgressBar,
    done: AtomicU64,
    total: u64,
    message: String,
    clock: std::sync::Mutex<LogClock>,
    log_every: Option<std::time::Duration>,
}

/// When the last progress line was written, and the point (time, ticks done)
/// the rate is measured from: the start of a fresh run; for a resumed run,
/// its first report, the ticks restored from the checkpoint, which arrive at
/// once and would otherwise make the rate look many times too high.
struct LogClock {
    last_line: std::time::Instant,
    rate_from: Option<(std::time::Instant, u64)>,
}

impl LogClock {
    /// At `time`, with `done` of `total` ticks done: whether a line is due
    /// (`every` after the last), and if so the seconds since the rate's
    /// starting point and the seconds to go at that rate.
    fn line(
        &mut self,
        time: std::time::Instant,
        done: u64,
        total: u64,
        every: std::time::Duration,
    ) -> Option<(f64, f64)> {
        let Some((since, from)) = self.rate_from else {
            // The first report of a resumed run: the restored ticks.
            self.rate_from = Some((time, done));
            return None;
        };
        if time - self.last_line < every {
            return None;
        }
        self.last_line = time;
        let elapsed = (time - since).as_secs_f64();
        let rate = done.saturating_sub(from) as f64 / elapsed.max(1e-9);
        Some((elapsed, total.saturating_sub(done) as f64 / rate.max(1e-9)))
    }
}

impl Progress {
    /// `resumed`: the run takes up a checkpoint, so its first ticks are
    /// restored, not stepped.
    pub fn new(total: u64, message: String, log_every: std::time::Duration, resumed: bool) -> Self {
        use std::io::IsTerminal;
        let now = std::time::Instant::now();
        Self {
            bar: progress_bar(total, message.clone()),
            done: AtomicU64::new(0),
            total,
            message,
            clock: std::sync::Mutex::new(LogClock {
                last_line: now,
                rate_from: (!resumed).then_some((now, 0)),
            }),
            log_every: (!std::io::stderr().is_terminal()).then_some(log_every),
        }
    }

    /// Counts `ticks` more ticks done.
    pub fn add(&self, ticks: u64) {
        let now = self.done.fetch_add(ticks, Ordering::Relaxed) + ticks;
        self.bar.set_position(now);
        let Some(every) = self.log_every else { return };
        let Ok(mut clock) = self.clock.try_lock() else {
            return;
        };
        let time = std::time::Instant::now();
        let Some((elapsed, eta)) = clock.line(time, now, self.total, every) else {
            return;
        };
        let percent = 100.0 * now as f64 / self.total.max(1) as f64;
        line_to_stderr(&format!(
            "{}: {percent:.1}% of the ticks, {elapsed:.0} s elapsed, about {eta:.0} s to go",
            self.message
        ));
    }

    /// Counts `ticks` as done without their entering the rate: work that an
    /// earlier process did (a sweep's finished points).
    pub fn restored(&self, ticks: u64) {
        let now = self.done.fetch_add(ticks, Ordering::Relaxed) + ticks;
        self.bar.set_position(now);
        if let Ok(mut clock) = self.clock.lock()
            && let Some((_, from)) = clock.rate_from.as_mut()
        {
            *from += ticks;
        }
    }

    /// Writes a line of news (a point started or finished) above the bar on a
    /// terminal, or into the log off one.
    pub fn note(&self, line: &str) {
        match self.log_every {
            Some(_) => line_to_stderr(line),
            None => self.bar.println(line),
        }
    }

    /// Clears the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// A progress bar of `total` ticks on standard error (drawn on a terminal only).
fn progress_bar(total: u64, message: String) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(
            "{msg} [{bar:40}] {percent}% ticks, {elapsed} elapsed, eta {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_message(message);
    bar
}

#[cfg(test)]
mod tests {
    use super::LogClock;
    use std::time::{Duration, Instant};

    #[test]
    fn a_resumed_run_measures_its_rate_from_the_restored_ticks_on() {
        let start = Instant::now();
        let mut clock = LogClock {
            last_line: start,
            rate_from: None,
        };
        let every = Duration::from_secs(60);
        // Half of 10 000 ticks restored at once, then 1000 more in 100 s.
        assert_eq!(clock.line(start, 5000, 10_000, every), None);
        let (elapsed, eta) = clock
            .line(start + Duration::from_secs(100), 6000, 10_000, every)
            .expect("a line is due");
        assert_eq!(elapsed, 100.0);
        assert!((eta - 400.0).abs() < 1e-9, "{eta}");
        assert_eq!(
            clock.line(start + Duration::from_secs(130), 6300, 10_000, every),
            None,
            "the next line is due only a minute after this one"
        );
    }

    #[test]
    fn a_fresh_run_measures_its_rate_from_its_start() {
        let start = Instant::now();
        let mut clock = LogClock {
            last_line: start,
            rate_from: Some((start, 0)),
        };
        let (_, eta) = clock
            .line(
                start + Duration::from_secs(100),
                2500,
                10_000,
                Duration::ZERO,
            )
            .expect("a line is due");
        assert!((eta - 300.0).abs() < 1e-9, "{eta}");
    }
}
