//! Peak resident memory (VmHWM, the kernel's high-water mark of RSS) of a process.
//!
//! A child `mfde` reports its own peak at exit when [`REPORT_PEAK_ENV`] is set: it reads
//! `/proc/self/status` as its last action, so the figure covers the whole command
//! (FMU unpacking, every thread, the result files) and nothing of the parent.

/// Set this environment variable (to anything) and `mfde` prints [`PEAK_MARKER`]
/// followed by its peak RSS in kB on stderr when it exits.
pub const REPORT_PEAK_ENV: &str = "MFDE_REPORT_PEAK_RSS";
/// The start of the line that carries the peak RSS on a child's stderr.
pub const PEAK_MARKER: &str = "mfde-peak-rss-kb:";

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

/// Prints the peak RSS line if the parent asked for it; called by `mfde` at exit.
pub fn report_peak_if_asked() {
    if std::env::var_os(REPORT_PEAK_ENV).is_some()
        && let Some(kb) = peak_rss_kb()
    {
        eprintln!("{PEAK_MARKER} {kb}");
    }
}

/// The peak RSS (kB) a child reported on its stderr.
pub fn reported_peak_kb(stderr: &str) -> Option<u64> {
    let line = stderr.lines().rev().find(|l| l.starts_with(PEAK_MARKER))?;
    line[PEAK_MARKER.len()..].trim().parse().ok()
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
    fn finds_the_reported_line_after_other_output() {
        let stderr = format!("warning: x\n{PEAK_MARKER} 4321\n");
        assert_eq!(reported_peak_kb(&stderr), Some(4321));
        assert_eq!(reported_peak_kb("nothing here"), None);
    }
}
