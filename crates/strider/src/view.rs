//! `strider view DIR [--serve]`: where a run's viewer page is, or a server for it.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;

use crate::output::usage;

/// `strider view`.
#[derive(Args, Debug)]
pub struct ViewArgs {
    /// A run's output folder (written with --out, e.g. out/demo/biped_3d_lqr).
    pub dir: PathBuf,
    /// Serve the folder on 127.0.0.1 (a free port, printed) for browsers that restrict
    /// file:// pages; runs until interrupted.
    #[arg(long)]
    pub serve: bool,
}

/// Prints the page's path (and URL), and with `--serve` serves the folder.
pub fn run(a: &ViewArgs) -> anyhow::Result<()> {
    let page = a.dir.join("viewer.html");
    if !page.is_file() {
        return Err(usage(format!(
            "{} has no viewer.html; accepted: the --out folder of a walk or simulation (e.g. out/demo/biped_3d_lqr)",
            a.dir.display()
        )));
    }
    let page = page
        .canonicalize()
        .with_context(|| format!("resolving {}", page.display()))?;
    println!("{}", page.display());
    if a.serve {
        let server = strider_view::Server::bind(&a.dir)?;
        println!(
            "serving {} at {} (127.0.0.1 only; Ctrl-C stops)",
            a.dir.display(),
            server.url()?
        );
        server.serve(None);
    } else {
        println!("open file://{} in a browser", page.display());
    }
    Ok(())
}
