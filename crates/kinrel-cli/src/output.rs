//! Printing results: one JSON document, or a readable table.

use serde::Serialize;

/// Writes formatted text to stdout. A closed stdout (a pipe whose reader exited, as in
/// `kinrel … | head -1`) ends the program quietly with success; another write error ends it
/// with an error message and exit code 1. `println!` would panic instead.
pub fn write_stdout(args: std::fmt::Arguments, newline: bool) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let r = out.write_fmt(args).and_then(|()| if newline { out.write_all(b"\n") } else { Ok(()) });
    if let Err(e) = r {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: cannot write to standard output: {e}");
        std::process::exit(1);
    }
}

/// `println!` that does not panic on a closed stdout (see [`write_stdout`]).
#[macro_export]
macro_rules! outln {
    () => { $crate::output::write_stdout(format_args!(""), true) };
    ($($t:tt)*) => { $crate::output::write_stdout(format_args!($($t)*), true) };
}

/// `print!` that does not panic on a closed stdout (see [`write_stdout`]).
#[macro_export]
macro_rules! out {
    ($($t:tt)*) => { $crate::output::write_stdout(format_args!($($t)*), false) };
}

/// Prints `value` as pretty JSON on stdout.
pub fn print_json<T: Serialize>(value: &T) -> anyhow::Result<()> {
    crate::outln!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}

/// Formats a list of numbers for a table.
pub fn fmt_list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| fmt_num(*x)).collect();
    format!("[{}]", items.join(", "))
}

/// Formats one number with 6 significant digits.
pub fn fmt_num(x: f64) -> String {
    if x == 0.0 {
        "0".to_owned()
    } else if x.abs() >= 1e-3 && x.abs() < 1e6 {
        let s = format!("{x:.6}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" { "0".to_owned() } else { s.to_owned() }
    } else {
        format!("{x:.6e}")
    }
}

/// A method's name as printed: with the sampling of fuzzy inputs where a probabilistic method
/// sampled them (`mcs (triangular sampling)`), so that the two MCS lines of a fuzzy study differ.
pub fn method_label(r: &kinrel::analysis::report::MethodResult) -> String {
    match r.sample_fuzzy_as {
        Some(s) => format!("{} ({} sampling)", r.method, s.name()),
        None => r.method.clone(),
    }
}

/// A probability of failure as printed: the estimate, and for a Monte Carlo run without one
/// failure the upper end of its 95 % (Wilson) interval, which is what the run shows:
/// `0 (p_f < 2.6e-5 at 95 %, no failure in 150000 samples)`.
pub fn pf_text(r: &kinrel::analysis::report::MethodResult) -> Option<String> {
    let pf = r.pf?;
    Some(match (r.failures, r.pf_ci95, r.samples) {
        (Some(0), Some([_, hi]), Some(n)) => {
            format!("{} (p_f < {} at 95 %, no failure in {n} samples)", fmt_num(pf), fmt_num(hi))
        }
        _ => fmt_num(pf),
    })
}
