//! Which designs a figure shows: named by `design_id`, or the best N by a column of
//! `designs.parquet`.

use super::table::{Table, Values};
use super::PlotError;
use std::path::Path;

#[derive(Debug, Clone, PartialEq)]
pub enum Selection {
    /// These design ids, in this order.
    Ids(Vec<String>),
    /// The `n` designs with the largest (`ascending`: smallest) value of column `by`;
    /// designs without a value there are never chosen; ties go to the lower design_index.
    Best { n: usize, by: String, ascending: bool },
}

/// A chosen design.
#[derive(Debug, Clone, PartialEq)]
pub struct Chosen {
    pub id: String,
    /// design_index (chooses the chunk file to read).
    pub index: Option<u64>,
    /// 1-based rank in the selection.
    pub rank: usize,
    /// Row in the designs table.
    pub row: usize,
    /// The ranking column and this design's value there (Best only).
    pub by: Option<(String, f64)>,
    pub placement: Option<String>,
}

impl Chosen {
    /// "#1 3f2a9c01 p4_wheels (efficiency_best 0.9531)": legends and titles.
    pub fn label(&self) -> String {
        let mut s = format!("#{} {}", self.rank, short_id(&self.id));
        if let Some(p) = &self.placement {
            s.push(' ');
            s.push_str(p);
        }
        if let Some((c, v)) = &self.by {
            s.push_str(&format!(" ({c} {})", super::common::fmt_tick(round_sig(*v, 4))));
        }
        s
    }
}

/// The first 8 hex digits of a design id (enough to tell designs of one sweep apart).
pub fn short_id(id: &str) -> &str {
    &id[..id.len().min(8)]
}

/// `v` rounded to `n` significant digits.
pub fn round_sig(v: f64, n: i32) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let p = 10f64.powi(n - 1 - v.abs().log10().floor() as i32);
    (v * p).round() / p
}

/// Resolve a selection against the designs table of `dir`.
pub fn choose(designs: &Table, dir: &Path, sel: &Selection) -> Result<Vec<Chosen>, PlotError> {
    let Values::Text(ids) = &designs.require("design_id")?.values else {
        return Err(PlotError::NoData {
            dir: dir.to_path_buf(),
            message: "designs table: design_id is not a text column".into(),
        });
    };
    let index = designs.num("design_index");
    let placement = designs.text("placement");
    let make = |row: usize, rank: usize, by: Option<(String, f64)>| Chosen {
        id: ids[row].clone().unwrap_or_default(),
        index: index.and_then(|v| v[row]).map(|x| x as u64),
        rank,
        row,
        by,
        placement: placement.and_then(|p| p[row].clone()),
    };
    match sel {
        Selection::Ids(want) => want
            .iter()
            .enumerate()
            .map(|(k, id)| {
                let row = ids
                    .iter()
                    .position(|x| x.as_deref() == Some(id.as_str()))
                    .ok_or_else(|| PlotError::NoDesign {
                        dir: dir.to_path_buf(),
                        id: id.clone(),
                    })?;
                Ok(make(row, k + 1, None))
            })
            .collect(),
        Selection::Best { n, by, ascending } => {
            let v = designs.require_num(by, "--by")?;
            let mut rows: Vec<(usize, f64)> = v
                .iter()
                .enumerate()
                .filter_map(|(i, x)| x.map(|x| (i, x)))
                .collect();
            let idx = |i: usize| index.and_then(|v| v[i]).unwrap_or(i as f64);
            rows.sort_by(|a, b| {
                let o = if *ascending {
                    a.1.total_cmp(&b.1)
                } else {
                    b.1.total_cmp(&a.1)
                };
                o.then(idx(a.0).total_cmp(&idx(b.0)))
            });
            if rows.is_empty() {
                return Err(PlotError::NoData {
                    dir: dir.to_path_buf(),
                    message: format!("no design has a value in column `{by}` (all null or NaN)"),
                });
            }
            Ok(rows
                .into_iter()
                .take(*n)
                .enumerate()
                .map(|(k, (row, x))| make(row, k + 1, Some((by.clone(), x))))
                .collect())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::table::Column;

    fn designs() -> Table {
        let col = |n: &str, v: Values| Column {
            name: n.into(),
            unit: "-".into(),
            description: String::new(),
            values: v,
        };
        Table {
            columns: vec![
                col(
                    "design_id",
                    Values::Text(
                        ["aa", "bb", "cc", "dd"]
                            .iter()
                            .map(|s| Some(s.to_string()))
                            .collect(),
                    ),
                ),
                col(
                    "design_index",
                    Values::Num(vec![Some(0.0), Some(1.0), Some(2.0), Some(3.0)]),
                ),
                col("eff", Values::Num(vec![Some(0.9), None, Some(0.95), Some(0.9)])),
            ],
            rows: 4,
            ..Table::default()
        }
    }

    #[test]
    fn best_skips_missing_values_and_breaks_ties_by_index() {
        let t = designs();
        let d = Path::new("x");
        let best = |n, asc| {
            choose(
                &t,
                d,
                &Selection::Best {
                    n,
                    by: "eff".into(),
                    ascending: asc,
                },
            )
            .unwrap()
            .into_iter()
            .map(|c| c.id)
            .collect::<Vec<_>>()
        };
        assert_eq!(best(10, false), ["cc", "aa", "dd"]);
        assert_eq!(best(2, true), ["aa", "dd"]);
        let ids = choose(&t, d, &Selection::Ids(vec!["dd".into(), "aa".into()])).unwrap();
        assert_eq!((ids[0].row, ids[0].rank, ids[1].row), (3, 1, 0));
        let e = choose(&t, d, &Selection::Ids(vec!["zz".into()])).unwrap_err();
        assert!(e.to_string().contains("`zz`"), "{e}");
    }

    #[test]
    fn significant_digits() {
        assert_eq!(round_sig(0.953_149, 4), 0.9531);
        assert_eq!(round_sig(12_345.0, 2), 12_000.0);
    }
}
