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

/// Prints `head` as [`print_json`] prints its `serde_json::Value` (keys sorted, pretty), but with
/// `items` as the array field `key` (left empty or absent in `head`), each item converted and
/// written on its own: the value tree of one item is held at a time instead of the whole
/// document's (for a long path, ~30 KB a point of tree for a FORM result).
pub fn print_json_streamed<T: Serialize, I: Serialize>(head: &T, key: &str, items: &[I]) -> anyhow::Result<()> {
    write_json_streamed(head, key, items, |s| write_stdout(format_args!("{s}"), false))?;
    write_stdout(format_args!(""), true);
    Ok(())
}

/// The text of [`print_json_streamed`] in pieces, to `put` (without the final newline).
fn write_json_streamed<T: Serialize, I: Serialize>(
    head: &T,
    key: &str,
    items: &[I],
    mut put: impl FnMut(&str),
) -> anyhow::Result<()> {
    const MARK: &str = "\u{1}streamed items\u{1}";
    let mut top = serde_json::to_value(head)?;
    let Some(map) = top.as_object_mut() else { anyhow::bail!("a streamed JSON document must be an object") };
    map.insert(key.to_owned(), serde_json::Value::String(MARK.to_owned()));
    let text = serde_json::to_string_pretty(&top)?;
    let mark = serde_json::to_string(MARK)?;
    let Some((before, after)) = text.split_once(&mark) else { anyhow::bail!("the streamed field was not written") };
    put(before);
    if items.is_empty() {
        put("[]");
    } else {
        // The array sits at depth 1 of the document: its items at depth 2 (four spaces), the
        // lines inside an item indented by as much again, the closing bracket at depth 1.
        put("[\n");
        for (k, item) in items.iter().enumerate() {
            let v = serde_json::to_value(item)?;
            let t = serde_json::to_string_pretty(&v)?;
            put("    ");
            put(&t.replace('\n', "\n    "));
            put(if k + 1 < items.len() { ",\n" } else { "\n" });
        }
        put("  ]");
    }
    put(after);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize, Clone)]
    struct Doc {
        zeta: u32,
        points: Vec<Point>,
        alpha: &'static str,
    }

    #[derive(Serialize, Clone)]
    struct Point {
        y: Vec<f64>,
        x: Option<f64>,
        name: String,
        inner: Vec<Vec<u8>>,
    }

    // Reference: serde_json's own pretty printing of the whole document's value (what
    // `print_json(&serde_json::to_value(..))` printed): the same text, byte for byte, with
    // nested arrays and objects inside the items, strings with newlines, and no items at all.
    #[test]
    fn streamed_json_is_the_pretty_value() {
        let p = |k: u8| Point {
            y: vec![1.5, -2.0],
            x: k.is_multiple_of(2).then_some(0.1),
            name: format!("p\n{k} \"q\""),
            inner: vec![vec![k], vec![]],
        };
        for n in [0u8, 1, 3] {
            let doc = Doc { zeta: 7, points: (0..n).map(p).collect(), alpha: "a" };
            let want = serde_json::to_string_pretty(&serde_json::to_value(&doc).unwrap()).unwrap();
            let mut got = String::new();
            let head = Doc { points: Vec::new(), ..doc.clone() };
            write_json_streamed(&head, "points", &doc.points, |s| got.push_str(s)).unwrap();
            assert_eq!(got, want, "{n} items");
        }
    }
}
