//! The paper's published Tables II and III (Ahmad & Mohamed, Section IV), read from the data
//! file `validate/data/paper_tables.toml` (embedded at build time) and checked for shape, so
//! that a reproduction can show them beside its own numbers.

use serde::{Deserialize, Serialize};

/// The embedded `validate/data/paper_tables.toml`.
pub const PAPER_TABLES_TOML: &str = include_str!("../../data/paper_tables.toml");

/// Payload masses of two table rows closer than this (g) are the same row.
const PAYLOAD_MATCH_TOLERANCE_G: f64 = 1e-6;

/// Why the paper tables could not be read.
#[derive(Debug, thiserror::Error)]
pub enum PaperTablesError {
    /// The text is not valid TOML or does not fit the schema.
    #[error("paper tables: {0}")]
    Parse(#[from] toml::de::Error),
    /// A table does not list exactly two links.
    #[error("paper tables: `{table}.link` must list 2 links (link 1, link 2), found {found}")]
    LinkCount {
        /// `table2` or `table3`.
        table: &'static str,
        /// Number of `[[…link]]` entries.
        found: usize,
    },
    /// A column has another length than `payloads_g`.
    #[error("paper tables: `{table}.link[{link}].{column}` has {found} entries but payloads_g has {expected}")]
    ColumnLength {
        /// `table2` or `table3`.
        table: &'static str,
        /// 1-based link number.
        link: usize,
        /// Column name.
        column: &'static str,
        /// Its length.
        found: usize,
        /// `payloads_g.len()`.
        expected: usize,
    },
}

/// Table II of one link: the step-response specifications of `θ_i(t)`, one entry per payload.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PaperLinkSteps {
    /// `link 1` or `link 2`.
    pub name: String,
    /// Rise time, s.
    pub rise_time_s: Vec<f64>,
    /// Settling time, s.
    pub settling_time_s: Vec<f64>,
    /// Overshoot, %.
    pub overshoot_percent: Vec<f64>,
}

/// Table III of one link: the two resonance frequencies, Hz, one entry per payload.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PaperLinkResonances {
    /// `link 1` or `link 2`.
    pub name: String,
    /// "Mode 1", Hz.
    pub mode1_hz: Vec<f64>,
    /// "Mode 2", Hz.
    pub mode2_hz: Vec<f64>,
}

/// Table II: `[[table2.link]]`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PaperTable2 {
    /// Link 1, link 2.
    pub link: Vec<PaperLinkSteps>,
}

/// Table III: `[[table3.link]]`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PaperTable3 {
    /// Link 1, link 2.
    pub link: Vec<PaperLinkResonances>,
}

/// The paper's Tables II and III.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PaperTables {
    /// Payload masses of the rows, g.
    pub payloads_g: Vec<f64>,
    /// Table II.
    pub table2: PaperTable2,
    /// Table III.
    pub table3: PaperTable3,
}

/// The paper's step-response specifications of one link at one payload.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PaperStepRow {
    /// Rise time, s.
    pub rise_time_s: f64,
    /// Settling time, s.
    pub settling_time_s: f64,
    /// Overshoot, %.
    pub overshoot_percent: f64,
}

impl PaperTables {
    /// The embedded tables ([`PAPER_TABLES_TOML`]).
    pub fn embedded() -> Result<PaperTables, PaperTablesError> {
        PaperTables::from_toml_str(PAPER_TABLES_TOML)
    }

    /// Parses and checks the tables: two links each, every column as long as `payloads_g`.
    pub fn from_toml_str(text: &str) -> Result<PaperTables, PaperTablesError> {
        let tables: PaperTables = toml::from_str(text)?;
        tables.check()?;
        Ok(tables)
    }

    fn check(&self) -> Result<(), PaperTablesError> {
        let expected = self.payloads_g.len();
        let column = |table, link, column, found| {
            if found == expected {
                Ok(())
            } else {
                Err(PaperTablesError::ColumnLength {
                    table,
                    link,
                    column,
                    found,
                    expected,
                })
            }
        };
        if self.table2.link.len() != 2 {
            return Err(PaperTablesError::LinkCount {
                table: "table2",
                found: self.table2.link.len(),
            });
        }
        if self.table3.link.len() != 2 {
            return Err(PaperTablesError::LinkCount {
                table: "table3",
                found: self.table3.link.len(),
            });
        }
        for (index, link) in self.table2.link.iter().enumerate() {
            column("table2", index + 1, "rise_time_s", link.rise_time_s.len())?;
            column(
                "table2",
                index + 1,
                "settling_time_s",
                link.settling_time_s.len(),
            )?;
            column(
                "table2",
                index + 1,
                "overshoot_percent",
                link.overshoot_percent.len(),
            )?;
        }
        for (index, link) in self.table3.link.iter().enumerate() {
            column("table3", index + 1, "mode1_hz", link.mode1_hz.len())?;
            column("table3", index + 1, "mode2_hz", link.mode2_hz.len())?;
        }
        Ok(())
    }

    /// The row of payload `payload_kg`, if the paper has one.
    pub fn row_of(&self, payload_kg: f64) -> Option<usize> {
        let grams = payload_kg * 1e3;
        self.payloads_g
            .iter()
            .position(|&g| (g - grams).abs() <= PAYLOAD_MATCH_TOLERANCE_G)
    }

    /// Table II of link `link` (0 or 1) at payload `payload_kg`, if the paper has that row.
    pub fn step_row(&self, link: usize, payload_kg: f64) -> Option<PaperStepRow> {
        let row = self.row_of(payload_kg)?;
        let steps = self.table2.link.get(link)?;
        Some(PaperStepRow {
            rise_time_s: steps.rise_time_s[row],
            settling_time_s: steps.settling_time_s[row],
            overshoot_percent: steps.overshoot_percent[row],
        })
    }

    /// Table III "mode `mode`" (0-based: 0 or 1) of link `link` at payload `payload_kg`, Hz,
    /// if the paper has it.
    pub fn resonance_hz(&self, link: usize, mode: usize, payload_kg: f64) -> Option<f64> {
        let row = self.row_of(payload_kg)?;
        let resonances = self.table3.link.get(link)?;
        match mode {
            0 => Some(resonances.mode1_hz[row]),
            1 => Some(resonances.mode2_hz[row]),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_tables_hold_the_printed_values() {
        let tables = PaperTables::embedded().expect("the data file is valid");
        assert_eq!(tables.payloads_g, [0.0, 20.0, 40.0, 60.0, 80.0, 100.0]);
        let first = tables.step_row(0, 0.0).expect("row 0 g");
        assert_eq!(
            (
                first.rise_time_s,
                first.settling_time_s,
                first.overshoot_percent
            ),
            (0.652, 1.769, 26.20)
        );
        let last = tables.step_row(1, 0.1).expect("row 100 g");
        assert_eq!(
            (
                last.rise_time_s,
                last.settling_time_s,
                last.overshoot_percent
            ),
            (1.121, 1.798, 0.61)
        );
        assert_eq!(tables.resonance_hz(0, 1, 0.0), Some(35.0));
        assert_eq!(tables.resonance_hz(1, 0, 0.06), Some(3.0));
    }

    #[test]
    fn a_payload_the_paper_did_not_run_has_no_row() {
        let tables = PaperTables::embedded().expect("the data file is valid");
        assert_eq!(tables.row_of(0.05), None);
        assert_eq!(tables.step_row(0, 0.05), None);
        assert_eq!(tables.resonance_hz(0, 2, 0.0), None);
    }

    #[test]
    fn a_short_column_is_rejected_with_its_name() {
        let text =
            PAPER_TABLES_TOML.replace("mode2_hz = [35, 27, 23, 22, 20, 19]", "mode2_hz = [35, 27]");
        let error = PaperTables::from_toml_str(&text).expect_err("short column");
        assert!(
            error.to_string().contains("table3.link[1].mode2_hz"),
            "{error}"
        );
    }
}
