//! Score files: scored descriptions as JSON Lines, one `{"label": 3, "probs": [0.1, ...]}` a
//! line (the probabilities over the rooms of that description's floor, and the intended room),
//! and the summary of the conformal sets formed on them.
//!
//! Lines may differ in length; blank lines are skipped. Probabilities must be finite,
//! non-negative and sum to 1 within [`agent::conformal::PROB_SUM_TOLERANCE`]; a label counts
//! from 0 and must name one of the line's rooms. Every error names the file and the line, and
//! says what was expected in the words of the file (`probs[2]`, `"label"`).

use std::path::{Path, PathBuf};

use serde::Deserialize;

use agent::conformal::{ConformalError, validate_probs};

/// Why a score file cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ScoreFileError {
    /// The file cannot be read.
    #[error("reading {}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The file is not UTF-8 text.
    #[error("{}: not UTF-8 text (byte {offset})", path.display())]
    NotText {
        /// The file.
        path: PathBuf,
        /// Where the first bad byte is.
        offset: usize,
    },
    /// A line is not JSON of a score row.
    #[error("{}:{line}: bad JSON", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// The line, from 1.
        line: usize,
        /// The parser's error.
        #[source]
        source: serde_json::Error,
    },
    /// A line is wrong.
    #[error("{}:{line}: {message}", path.display())]
    Line {
        /// The file.
        path: PathBuf,
        /// The line, counting from 1.
        line: usize,
        /// What is wrong, in the words of the file.
        message: String,
    },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Line {
    label: Option<usize>,
    probs: Vec<f64>,
}

/// The rows of one score file and, where given, their labels.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ScoreRows {
    /// The probabilities of each row.
    pub probs: Vec<Vec<f64>>,
    /// The label of each row, where the line has one.
    pub labels: Vec<Option<usize>>,
    /// The file's line number of each row, counting from 1.
    pub lines: Vec<usize>,
}

impl ScoreRows {
    /// Every row's label, or the error naming the first line without one (calibration pairs
    /// need them all).
    pub fn all_labels(&self, path: &Path, why: &str) -> Result<Vec<usize>, ScoreFileError> {
        self.labels
            .iter()
            .zip(&self.lines)
            .map(|(label, &line)| {
                label.ok_or_else(|| ScoreFileError::Line {
                    path: path.to_path_buf(),
                    line,
                    message: format!("missing \"label\" ({why})"),
                })
            })
            .collect()
    }

    /// The labels when every row has one, `None` when none has; an error naming the first line
    /// without one when only some have.
    pub fn labels_all_or_none(&self, path: &Path) -> Result<Option<Vec<usize>>, ScoreFileError> {
        let labelled = self.labels.iter().filter(|l| l.is_some()).count();
        if labelled == 0 {
            return Ok(None);
        }
        self.all_labels(path, "other lines have one: give it on all lines or none")
            .map(Some)
    }
}

/// A row error in the words of the file (the library names rows by index, a user needs the
/// field).
fn describe_row_error(e: &ConformalError) -> String {
    match e {
        ConformalError::EmptyRow { .. } => {
            "\"probs\" is empty (a floor needs at least one room)".into()
        }
        ConformalError::BadProbability { room, value, .. } => {
            format!("probs[{room}] = {value} is not a finite non-negative number")
        }
        ConformalError::NotNormalised { sum, tolerance, .. } => {
            format!("probs sum to {sum}, expected 1 within {tolerance}")
        }
        other => other.to_string(),
    }
}

/// Parses the bytes of a score file; `path` names it in errors. An empty file gives no rows
/// (the caller decides whether that is an error).
///
/// # Errors
///
/// [`ScoreFileError::NotText`] and [`ScoreFileError::Line`].
pub fn parse(bytes: &[u8], path: &Path) -> Result<ScoreRows, ScoreFileError> {
    let text = std::str::from_utf8(bytes).map_err(|e| ScoreFileError::NotText {
        path: path.to_path_buf(),
        offset: e.valid_up_to(),
    })?;
    let mut rows = ScoreRows::default();
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        if raw.trim().is_empty() {
            continue;
        }
        let bad = |message: String| ScoreFileError::Line {
            path: path.to_path_buf(),
            line: line_no,
            message,
        };
        let trimmed = raw.trim_start();
        if !trimmed.starts_with('{') {
            let start: String = trimmed.chars().take(24).collect();
            return Err(bad(format!(
                "expected an object {{\"label\": <room>, \"probs\": [...]}}, found {start:?}"
            )));
        }
        let line: Line = serde_json::from_str(raw).map_err(|source| {
            // Python's json.dumps writes NaN and Infinity, which are not JSON: say so, since the
            // parser only says where it stopped.
            if ["NaN", "Infinity"].iter().any(|w| raw.contains(w)) {
                bad(
                    "NaN or Infinity is not a JSON number (every probability must be finite)"
                        .into(),
                )
            } else {
                ScoreFileError::Json {
                    path: path.to_path_buf(),
                    line: line_no,
                    source,
                }
            }
        })?;
        validate_probs(0, &line.probs).map_err(|e| bad(describe_row_error(&e)))?;
        if let Some(label) = line.label
            && label >= line.probs.len()
        {
            return Err(bad(format!(
                "label {label} is out of range for {} rooms (labels count from 0)",
                line.probs.len()
            )));
        }
        rows.probs.push(line.probs);
        rows.labels.push(line.label);
        rows.lines.push(line_no);
    }
    Ok(rows)
}

/// Reads a score file (see [`parse`]).
///
/// # Errors
///
/// [`ScoreFileError::Io`], and those of [`parse`].
pub fn read(path: &Path) -> Result<ScoreRows, ScoreFileError> {
    let bytes = std::fs::read(path).map_err(|source| ScoreFileError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(&bytes, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The error with its causes, as the command line prints them.
    fn err(text: &str) -> String {
        agent::error_chain(&parse(text.as_bytes(), Path::new("s.jsonl")).unwrap_err())
    }

    #[test]
    fn rows_are_read_and_bad_lines_named() {
        let rows = parse(
            b"{\"label\": 1, \"probs\": [0.25, 0.75]}\n\n{\"probs\": [1.0]}\n",
            Path::new("s.jsonl"),
        )
        .unwrap();
        assert_eq!(rows.lines, vec![1, 3]);
        assert_eq!(rows.labels, vec![Some(1), None]);
        assert!(
            rows.labels_all_or_none(Path::new("s.jsonl"))
                .unwrap_err()
                .to_string()
                .contains("s.jsonl:3: missing \"label\"")
        );
        assert!(err("{\"probs\": [0.5, -0.5, 1.0]}").contains("s.jsonl:1: probs[1] = -0.5"));
        assert!(err("{\"probs\": [0.5, 0.6]}").contains("probs sum to 1.1"));
        assert!(err("{\"probs\": []}").contains("\"probs\" is empty"));
        assert!(err("{\"label\": 2, \"probs\": [1.0]}").contains("label 2 is out of range"));
        assert!(err("{\"probs\": [1.0], \"x\": 1}").contains("unknown field `x`"));
        assert!(
            err("{\"probs\": [NaN]}").contains("s.jsonl:1: NaN or Infinity is not a JSON number")
        );
        assert!(err("{\"probs\": [0.5, 0.5").contains("s.jsonl:1: bad JSON"));
        assert!(
            err("[0.5, 0.5]").contains("s.jsonl:1: expected an object {\"label\": <room>"),
            "{}",
            err("[0.5, 0.5]")
        );
        let e = parse(b"{\"probs\": [1.0]}\n\xff", Path::new("s.jsonl")).unwrap_err();
        assert!(e.to_string().contains("not UTF-8 text (byte 17)"), "{e}");
    }
}
