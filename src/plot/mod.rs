//! Figures of a sweep, as PNG and SVG: efficiency / slip / loss maps of chosen designs
//! ([`maps`]), scatter plots, Pareto fronts and scatter matrices over `designs.parquet`
//! ([`designs`]), and the launch time series of chosen designs ([`launches`]).
//!
//! Every figure is a [`Figure`] drawn by one generic function on any plotters backend, so
//! the PNG file, the SVG file and the SVG inlined in `tcvt report` are the same drawing.
//! The axes, ticks, colour bars and legends of every figure (the launch figures of
//! [`crate::vehicle::plot`] included) come from [`common`]. Units come from the Parquet
//! column metadata (`unit`), never from a table kept here. docs/plots.md describes each
//! figure.

pub mod common;
pub mod designs;
pub mod launches;
pub mod maps;
pub mod select;
pub mod table;

use crate::output::OutputError;
use std::path::PathBuf;

pub use common::{Figure, Named};
pub use select::{choose, Chosen, Selection};
pub use table::{Column, Table};

use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingBackend};

/// Any figure of this module (the report holds a list of them).
pub enum AnyFigure {
    Map(maps::MapFigure),
    Scatter(designs::ScatterFigure),
    Matrix(designs::MatrixFigure),
    Lines(common::LinePanels),
}

impl Figure for AnyFigure {
    fn size(&self) -> (u32, u32) {
        match self {
            AnyFigure::Map(f) => f.size(),
            AnyFigure::Scatter(f) => f.size(),
            AnyFigure::Matrix(f) => f.size(),
            AnyFigure::Lines(f) => f.size(),
        }
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> common::DrawResult {
        match self {
            AnyFigure::Map(f) => f.draw(root),
            AnyFigure::Scatter(f) => f.draw(root),
            AnyFigure::Matrix(f) => f.draw(root),
            AnyFigure::Lines(f) => f.draw(root),
        }
    }
}

impl<F> Named<F> {
    /// The same figure wrapped as another type (e.g. into [`AnyFigure`]).
    pub fn map<G>(self, f: impl FnOnce(F) -> G) -> Named<G> {
        Named {
            stem: self.stem,
            caption: self.caption,
            figure: f(self.figure),
        }
    }
}

/// Write every figure as `DIR/STEM.png` and `DIR/STEM.svg` (creating DIR); returns the
/// files written.
pub fn write_all<F: Figure>(dir: &std::path::Path, figures: &[Named<F>]) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|source| PlotError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut files = Vec::new();
    for f in figures {
        files.extend(common::write_both(&f.figure, dir, &f.stem)?);
    }
    Ok(files)
}

#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("{file}: drawing failed: {msg}")]
    Draw { file: PathBuf, msg: String },
    #[error("the embedded font could not be loaded")]
    Font,
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: no column `{column}`; columns: {available}")]
    NoColumn {
        file: PathBuf,
        column: String,
        available: String,
    },
    #[error("{file}: column `{column}` holds text; {wanted} needs numbers (numeric columns: {available})")]
    NotNumeric {
        file: PathBuf,
        column: String,
        wanted: &'static str,
        available: String,
    },
    #[error("{dir}: no design with design_id `{id}` in designs.parquet")]
    NoDesign { dir: PathBuf, id: String },
    #[error("{dir}: {message}")]
    NoData { dir: PathBuf, message: String },
    #[error("{what}: {message}")]
    BadArgument { what: &'static str, message: String },
}
