//! `curves.csv`: one row per method, setting and alpha.
//!
//! The header is exactly [`HEADER`]. Methods are `lac-plus1`, `lac`, `lac-nonempty`, `aps`,
//! `raps`, `ask-when-unsure`, `lac-plus1-by-detail`, `ask-when-unsure-by-detail` (swept over
//! alpha), `simple-set` (swept over its threshold 1 - alpha), and `no-help`,
//! `top-k`, `prompt-set`, `binary-set` with an empty alpha (one operating point each; the LLM
//! baselines only when they ran). The setting `average` is the mean over the settings run.
//! `help_rate` counts every question, so an empty set (an open question) is help; `empty_rate`
//! is the share of empty sets; `unassisted_error` the share of instructions on which the agent
//! acts alone on a wrong room (the loss `ask-when-unsure` controls). Numbers are written in Rust's shortest round-trip form, so the
//! file is byte-identical for equal results.

use std::path::Path;

use crate::ExperimentError;
use crate::journal::write_atomic;
use crate::report::CurveRow;

/// The header line of `curves.csv` (without its newline).
pub const HEADER: &str = "method,setting,alpha,success,help_rate,avg_set_size,normalized_set_size,coverage,empty_rate,\
     unassisted_error";

/// The CSV text of `rows` (header included).
pub fn to_csv(rows: &[CurveRow]) -> String {
    let mut out = String::with_capacity(64 * (rows.len() + 1));
    out.push_str(HEADER);
    out.push('\n');
    for r in rows {
        let alpha = r.alpha.map(|a| a.to_string()).unwrap_or_default();
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{}\n",
            r.method,
            r.setting,
            alpha,
            r.success,
            r.help_rate,
            r.avg_set_size,
            r.normalized_set_size,
            r.coverage,
            r.empty_rate,
            r.unassisted_error
        ));
    }
    out
}

/// Writes `curves.csv` atomically.
pub fn write_csv(path: &Path, rows: &[CurveRow]) -> Result<(), ExperimentError> {
    write_atomic(path, to_csv(rows).as_bytes())
}

/// Parses a `curves.csv` written by [`to_csv`] (for tools and tests).
pub fn parse_csv(text: &str) -> Result<Vec<CurveRow>, ExperimentError> {
    let mut lines = text.lines();
    let bad = |line: usize, m: String| ExperimentError::Format {
        path: "curves.csv".into(),
        message: format!("line {line}: {m}"),
    };
    match lines.next() {
        Some(h) if h == HEADER => {}
        other => return Err(bad(1, format!("header {other:?}, expected {HEADER:?}"))),
    }
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 10 {
            return Err(bad(i + 2, format!("{} fields, expected 10", f.len())));
        }
        let num = |s: &str| {
            s.parse::<f64>()
                .map_err(|e| bad(i + 2, format!("{s:?} is not a number: {e}")))
        };
        rows.push(CurveRow {
            method: f[0].parse().map_err(|e: String| bad(i + 2, e))?,
            setting: f[1].into(),
            alpha: if f[2].is_empty() {
                None
            } else {
                Some(num(f[2])?)
            },
            success: num(f[3])?,
            help_rate: num(f[4])?,
            avg_set_size: num(f[5])?,
            normalized_set_size: num(f[6])?,
            coverage: num(f[7])?,
            empty_rate: num(f[8])?,
            unassisted_error: num(f[9])?,
        });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contender::Contender;

    #[test]
    fn csv_round_trips_with_exact_header() {
        let rows = vec![
            CurveRow {
                method: Contender::Lac,
                setting: "brief".into(),
                alpha: Some(0.07),
                success: 0.93,
                help_rate: 0.5,
                avg_set_size: 2.25,
                normalized_set_size: 0.1,
                coverage: 0.93,
                empty_rate: 0.0,
                unassisted_error: 0.07,
            },
            CurveRow {
                method: Contender::NoHelp,
                setting: "average".into(),
                alpha: None,
                success: 1.0 / 3.0,
                help_rate: 0.0,
                avg_set_size: 1.0,
                normalized_set_size: 0.05,
                coverage: 1.0 / 3.0,
                empty_rate: 0.0,
                unassisted_error: 2.0 / 3.0,
            },
        ];
        let text = to_csv(&rows);
        assert!(text.starts_with(
            "method,setting,alpha,success,help_rate,avg_set_size,normalized_set_size,coverage,\
             empty_rate,unassisted_error\n"
        ));
        assert!(
            text.contains("lac,brief,0.07,0.93,0.5,2.25,0.1,0.93,0,0.07\n"),
            "{text}"
        );
        assert!(text.contains("no-help,average,,"), "{text}");
        assert_eq!(parse_csv(&text).unwrap(), rows);
        assert!(parse_csv("a,b\n").is_err());
    }
}
