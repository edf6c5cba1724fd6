//! `tcvt collect OUT DIR...`: unite the finished shards of one sweep into one dataset.

use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

#[derive(Debug, Args)]
#[command(
    after_help = "Each DIR is a shard's -o folder (or one folder all shards wrote). Every shard must \
have finished (its _SUCCESS-shard-K-of-N manifest) and belong to the same sweep (same layout hash \
in sweep.json: the same sweep and input files, backend, --limit and --chunk); a missing or foreign \
shard is refused, naming it. OUT gets what a one-machine run writes: sweep.json, designs.parquet, \
the hive-partitioned maps/chunk=N/, launches/chunk=N/ and designs/chunk=N/ files (hard links when \
on the same file system, else copies), _chunks/ and _SUCCESS. A second collect of the same shards \
into OUT is a no-op. See docs/cluster.md."
)]
pub struct CollectArgs {
    /// Output folder (new or empty).
    pub out: PathBuf,
    /// The shards' folders.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// No summary on stderr.
    #[arg(short, long)]
    pub quiet: bool,
}

pub fn run(args: CollectArgs) -> Result<()> {
    let s = tcvt::sweep::collect::collect(&args.out, &args.dirs, &mut |m| note!("tcvt collect: {m}"))?;
    if args.quiet {
        return Ok(());
    }
    if s.already_complete {
        note!(
            "tcvt collect: {} already holds this sweep ({} designs): nothing to do",
            args.out.display(),
            s.designs
        );
        return Ok(());
    }
    note!(
        "tcvt collect: {} shard(s), {} chunks: {} designs, {} map rows, {} launch rows into {} \
         ({} files linked, {} copied)",
        s.shards,
        s.chunks,
        s.designs,
        s.map_rows,
        s.launch_rows,
        args.out.display(),
        s.linked,
        s.copied
    );
    Ok(())
}
