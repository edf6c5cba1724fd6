//! `tcvt report`: one self-contained HTML page about a sweep output folder.

use anyhow::{bail, Context, Result};
use clap::Args;
use std::path::PathBuf;
use tcvt::report::{build, ReportOptions};

#[derive(Debug, Args)]
#[command(
    long_about = "One self-contained static HTML file about a sweep output folder: \
    provenance (sweep file text, tcvt version, backend, adapter), counts by status, the top \
    designs (a sortable table), their maps, the design-space figures (Pareto fronts, scatter \
    matrix) and their launches. Inline SVG and a few lines of vanilla JS: no network, opens \
    from the disk in any browser. See docs/plots.md."
)]
pub struct ReportArgs {
    /// Sweep output folder (tcvt sweep -o DIR).
    pub dir: PathBuf,
    /// Output HTML file [default: DIR/report.html].
    #[arg(short = 'o', long)]
    pub out: Option<PathBuf>,
    /// Rows of the top-designs table.
    #[arg(long, default_value_t = 10)]
    pub top: usize,
    /// Numeric column of designs.parquet that ranks the designs (largest first).
    #[arg(long, default_value = "efficiency_best")]
    pub by: String,
    /// Rank smallest first (e.g. --by paper_25s_fuel_g).
    #[arg(long)]
    pub ascending: bool,
    /// How many of the top designs get their map figures (two per input speed).
    #[arg(long, default_value_t = 2)]
    pub maps: usize,
    /// How many of the top designs have their launches drawn.
    #[arg(long, default_value_t = 3)]
    pub launches: usize,
}

pub fn run(a: ReportArgs) -> Result<()> {
    if a.top == 0 {
        bail!("--top 0: allowed range 1 and up");
    }
    let opts = ReportOptions {
        top: a.top,
        by: a.by,
        ascending: a.ascending,
        map_designs: a.maps,
        launch_designs: a.launches,
    };
    let r = build(&a.dir, &opts)?;
    let out = a.out.unwrap_or_else(|| a.dir.join("report.html"));
    std::fs::write(&out, &r.html).with_context(|| format!("writing {}", out.display()))?;
    println!(
        "wrote {} ({} figures, {} table rows, {:.1} MB)",
        out.display(),
        r.figures,
        r.table_rows,
        r.html.len() as f64 / 1e6
    );
    Ok(())
}
