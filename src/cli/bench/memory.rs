//! Peak resident memory (VmHWM, the kernel's high-water mark of RSS) and CPU time of a
//! process.
//!
//! A child `mfde` reports both at exit when [`REPORT_PEAK_ENV`] is set: it reads
//! `/proc/self/status` and `/proc/self/stat` as its last action, so the figures cover
//! the whole command (FMU unpacking, every thread, the result files) and nothing of the
//! parent. The CPU time tells how much of a wall time on a loaded machine was waiting.

/// Set this environment variable (to anything) and `mfde` prints [`PEAK_MARKER`]
/// followed by its peak RSS in kB on stderr when it exits.
pub const REPORT_PEAK_ENV: &str = "MFDE_REPORT_PEAK_RSS";
/// The start of the line that carries the peak RSS on a child's stderr.
pub const PEAK_MARKER: &str = "mfde-peak-rss-kb:";
/// The start of the line that carries the CPU time (user + system, all threads, s).
pub const CPU_MARKER: &str = "mfde-cpu-seconds:";
/// Clock ticks per second of /proc/*/stat times (`USER_HZ`, 100 on every Linux ABI).
const USER_HZ: f64 = 100.0;

/// This process's peak RSS in kB, or `None` where `/proc/self/status` has no VmHWM
/// (not Linux).
pub fn peak_rss_kb() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    parse_vm_hwm(&status)
}

fn parse_vm_hwm(status: &str) -> Option<u64> {
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.trim_start_matches("VmHWM:")
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()
}

/// This process's CPU time so far (user + system, every thread), s.
pub fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    parse_cpu_seconds(&stat)
}

fn parse_cpu_seconds(stat: &str) -> Option<f64> {
    // Fields after the parenthesised command name (which may hold spaces): state is
    // field 3, utime and stime are fields 14 and 15.
    let after_name = &stat[stat.rfind(')')? + 1..];
    let mut fields = after_name.split_whitespace().skip(11);
    let user: f64 = fields.next()?.parse().ok()?;
    let system: f64 = fields.next()?.parse().ok()?;
    Some((user + system) / USER_HZ)
}

/// Prints the peak RSS and CPU lines if the parent asked for them; called by `mfde` at
/// exit.
pub fn report_peak_if_asked() {
    if std::env::var_os(REPORT_PEAK_ENV).is_none() {
        return;
    }
    if let Some(kb) = peak_rss_kb() {
        eprintln!("{PEAK_MARKER} {kb}");
    }
    if let Some(seconds) = cpu_seconds() {
        eprintln!("{CPU_MARKER} {seconds}");
    }
}

/// The number after the last `marker` line a child printed on its stderr.
pub fn reported<T: std::str::FromStr>(stderr: &str, marker: &str) -> Option<T> {
    let line = stderr.lines().rev().find(|l| l.starts_with(marker))?;
    line[marker.len()..].trim().parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_high_water_mark() {
        let status = "Name:\tmfde\nVmPeak:\t  99999 kB\nVmHWM:\t   12345 kB\nVmRSS:\t 1 kB\n";
        assert_eq!(parse_vm_hwm(status), Some(12345));
        assert_eq!(parse_vm_hwm("Name:\tmfde\n"), None);
    }

    #[test]
    fn this_process_has_a_peak() {
        assert!(peak_rss_kb().is_some_and(|kb| kb > 0));
    }

    #[test]
    fn reads_user_plus_system_time() {
        let stat = "4242 (mfde (x) y) S 1 2 3 4 5 6 7 8 9 10 250 50 0 0 20 0 3";
        assert_eq!(parse_cpu_seconds(stat), Some(3.0));
        // Spin (reading /proc) until this process's CPU time moves on by a clock tick
        // (1 / USER_HZ s): it must, and by no more than every core running all along.
        let (started, before) = (std::time::Instant::now(), cpu_seconds().expect("readable"));
        let after = loop {
            let now = cpu_seconds().expect("readable");
            if now > before || started.elapsed().as_secs() >= 10 {
                break now;
            }
        };
        let cores = std::thread::available_parallelism().map_or(1, usize::from) as f64;
        let wall = started.elapsed().as_secs_f64();
        assert!(
            after > before && after - before <= wall * cores + 1.0 / USER_HZ,
            "CPU time {before} s then {after} s over {wall} s of spinning on {cores} cores"
        );
    }

    #[test]
    fn finds_the_reported_lines_after_other_output() {
        let stderr = format!("warning: x\n{PEAK_MARKER} 4321\n{CPU_MARKER} 1.25\n");
        assert_eq!(reported::<u64>(&stderr, PEAK_MARKER), Some(4321));
        assert_eq!(reported::<f64>(&stderr, CPU_MARKER), Some(1.25));
        assert_eq!(reported::<u64>("nothing here", PEAK_MARKER), None);
    }
}
