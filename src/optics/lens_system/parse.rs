//! pbrt-v4's lens-file format: one interface per line, `radius thickness eta aperture-diameter`,
//! millimetres, object side first; `#` starts a comment; blank lines are skipped. camsim's
//! extension: an optional fifth column, the Abbe number `V_d` of the medium after the interface
//! (`eta` is then its d-line index; absent or 0 = undispersed), read by
//! [`LensSystem::parse_with_abbe`] (`papers/real-lens-systems.md` §10).

use super::{Interface, LensSystem, LensSystemError};
use thiserror::Error;

/// Why a lens file could not be read: the 1-based line (and column, where one token is at fault).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LensFileError {
    /// An Abbe number (fifth column) that is negative.
    #[error("line {line}: abbe_v_d must be >= 0 (0 = undispersed), got {got}")]
    AbbeNumber {
        /// 1-based line.
        line: usize,
        /// The value given.
        got: f64,
    },
    /// A token that is not a finite decimal number.
    #[error("line {line}, column {column}: `{token}` is not a finite number")]
    NotANumber {
        /// 1-based line.
        line: usize,
        /// 1-based column of the token's first character.
        column: usize,
        /// The token.
        token: String,
    },
    /// A row without four numbers (or five, with the Abbe number).
    #[error(
        "line {line}: expected 4 numbers (radius_mm thickness_mm eta aperture_diameter_mm) and \
         optionally a 5th (abbe_v_d), got {found}"
    )]
    FieldCount {
        /// 1-based line.
        line: usize,
        /// How many tokens the line has.
        found: usize,
    },
    /// The rows parse but do not make a lens system (`row` in the error is the file's line).
    #[error("{0}")]
    System(#[from] LensSystemError),
    /// The file could not be read.
    #[error("cannot read lens file {path}: {message}")]
    Io {
        /// The path as given.
        path: String,
        /// The operating system's message.
        message: String,
    },
}

/// Rows of a lens file, each with the 1-based line it came from and its Abbe number (0 if absent).
pub(super) fn parse_rows(text: &str) -> Result<Vec<(usize, Interface, f64)>, LensFileError> {
    let mut rows = Vec::new();
    for (index, raw) in text.lines().enumerate() {
        let line = index + 1;
        let content = raw.split('#').next().unwrap_or("");
        let tokens = tokens_with_columns(content);
        if tokens.is_empty() {
            continue;
        }
        if !(4..=5).contains(&tokens.len()) {
            return Err(LensFileError::FieldCount {
                line,
                found: tokens.len(),
            });
        }
        let mut v = [0.0; 5];
        for (slot, (column, token)) in v.iter_mut().zip(&tokens) {
            *slot = number(token).ok_or_else(|| LensFileError::NotANumber {
                line,
                column: *column,
                token: (*token).to_string(),
            })?;
        }
        if v[4] < 0.0 {
            return Err(LensFileError::AbbeNumber { line, got: v[4] });
        }
        rows.push((line, Interface::from_row([v[0], v[1], v[2], v[3]]), v[4]));
    }
    Ok(rows)
}

fn number(token: &str) -> Option<f64> {
    token.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// Whitespace-separated tokens with their 1-based character columns.
fn tokens_with_columns(content: &str) -> Vec<(usize, &str)> {
    let mut out = Vec::new();
    let mut start = None;
    for (byte, ch) in content
        .char_indices()
        .chain(std::iter::once((content.len(), ' ')))
    {
        match (ch.is_whitespace(), start) {
            (false, None) => start = Some(byte),
            (true, Some(s)) => {
                out.push((content[..s].chars().count() + 1, &content[s..byte]));
                start = None;
            }
            _ => {}
        }
    }
    out
}

impl LensSystem {
    /// A lens system from the text of a pbrt-v4 lens file (a fifth column is read and dropped).
    pub fn parse(text: &str) -> Result<Self, LensFileError> {
        Self::parse_with_abbe(text).map(|(lens, _)| lens)
    }

    /// A lens system and each row's Abbe number (the optional fifth column; 0 where absent), for
    /// [`LensSystem::at_wavelength_nm`].
    pub(crate) fn parse_with_abbe(text: &str) -> Result<(Self, Vec<f64>), LensFileError> {
        let rows = parse_rows(text)?;
        let lines: Vec<usize> = rows.iter().map(|(l, _, _)| *l).collect();
        let abbe = rows.iter().map(|(_, _, v)| *v).collect();
        let interfaces = rows.into_iter().map(|(_, i, _)| i).collect();
        let lens = Self::with_row_names(interfaces, &lines).map_err(LensFileError::System)?;
        Ok((lens, abbe))
    }

    /// A lens system read from a pbrt-v4 lens file.
    pub fn from_file(path: &std::path::Path) -> Result<Self, LensFileError> {
        Self::from_file_with_abbe(path).map(|(lens, _)| lens)
    }

    /// [`LensSystem::from_file`] with each row's Abbe number ([`LensSystem::parse_with_abbe`]).
    pub(crate) fn from_file_with_abbe(
        path: &std::path::Path,
    ) -> Result<(Self, Vec<f64>), LensFileError> {
        let text = std::fs::read_to_string(path).map_err(|e| LensFileError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::parse_with_abbe(&text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_line_and_column() {
        let e = LensSystem::parse("# c\n10 2 1.5 8\n-10 x 1 8\n").unwrap_err();
        assert_eq!(
            e,
            LensFileError::NotANumber {
                line: 3,
                column: 5,
                token: "x".into()
            }
        );
        let e = LensSystem::parse("10 2 1.5\n").unwrap_err();
        assert_eq!(e, LensFileError::FieldCount { line: 1, found: 3 });
        let e = LensSystem::parse("10 2 inf 8\n").unwrap_err();
        assert!(
            matches!(e, LensFileError::NotANumber { column: 6, .. }),
            "{e}"
        );
    }

    #[test]
    fn a_fifth_column_is_the_rows_abbe_number() {
        let text = "10 2 1.5168 8 64.17\n0 1 0 6\n-10 0 1 8\n";
        let (lens, abbe) = LensSystem::parse_with_abbe(text).unwrap();
        assert_eq!(abbe, [64.17, 0.0, 0.0]);
        assert_eq!(LensSystem::parse(text).unwrap(), lens);
        let red = lens.at_wavelength_nm(&abbe, 656.27).unwrap();
        assert!(red.interfaces()[0].eta < 1.5168 && red.interfaces()[2].eta == 1.0);
        let e = LensSystem::parse("10 2 1.5 8 -3\n").unwrap_err();
        assert_eq!(e, LensFileError::AbbeNumber { line: 1, got: -3.0 });
        let e = LensSystem::parse("10 2 1.5 8 60 1\n").unwrap_err();
        assert_eq!(e, LensFileError::FieldCount { line: 1, found: 6 });
    }

    #[test]
    fn comments_tabs_and_blank_lines_are_skipped() {
        let lens = LensSystem::parse("# a\n\n10\t2 1.5 8 # front\n0 1 0 6\n-10 0 1 8\n").unwrap();
        assert_eq!(lens.interfaces().len(), 3);
        assert_eq!(lens.stop_index(), 1);
    }

    #[test]
    fn system_errors_name_the_line() {
        let e = LensSystem::parse("# a\n10 2 1.5 8\n-10 0 1 8\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "a lens system needs one aperture stop (a radius-0 row), got none"
        );
        let e = LensSystem::parse("10 2 1.5 8\n0 1 0 -6\n-10 0 1 8\n").unwrap_err();
        assert!(
            e.to_string().starts_with("line 2: aperture_diameter_mm"),
            "{e}"
        );
    }
}
