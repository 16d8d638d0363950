//! `strahl completions SHELL` and `strahl man [--dir DIR]`: shell completion scripts
//! (clap_complete) and manual pages (clap_mangen), made from the same clap definitions
//! that parse the command line, so they list every subcommand, flag and name.

use crate::output::AtomicFile;
use anyhow::Context as _;
use clap::CommandFactory as _;
use std::path::{Path, PathBuf};

/// `strahl man`'s flags.
#[derive(clap::Args)]
pub(crate) struct ManArgs {
    /// Write one page per command into this folder (strahl.1, strahl-render.1, ...;
    /// created if missing) instead of the main page to stdout.
    #[arg(long, value_name = "DIR")]
    dir: Option<PathBuf>,
}

/// The command line's definition as the pages show it (no `help` subcommand, which has
/// no page of its own).
fn command() -> clap::Command {
    let mut cmd = super::Cli::command().disable_help_subcommand(true);
    cmd.build();
    cmd
}

/// Run `strahl completions SHELL`: the script on stdout.
pub(crate) fn completions(shell: clap_complete::Shell) -> anyhow::Result<()> {
    let mut script = Vec::new();
    clap_complete::generate(shell, &mut super::Cli::command(), "strahl", &mut script);
    std::io::Write::write_all(&mut std::io::stdout(), &script)
        .context("writing the script to stdout")
}

/// The page of one command (its footer names strahl's version, as the main page's does).
fn man_page(cmd: clap::Command) -> clap_mangen::Man {
    clap_mangen::Man::new(cmd).source(format!("strahl {}", env!("CARGO_PKG_VERSION")))
}

/// A page in roff.
fn render(man: &clap_mangen::Man) -> anyhow::Result<Vec<u8>> {
    let mut roff = Vec::new();
    man.render(&mut roff)?;
    Ok(roff)
}

/// Write the page of `cmd` and of each of its subcommands into `dir`, each to a
/// temporary file renamed into place; one line per page.
fn write_pages(cmd: &clap::Command, dir: &Path) -> anyhow::Result<()> {
    for sub in cmd.get_subcommands().filter(|s| !s.is_hide_set()) {
        write_pages(sub, dir)?;
    }
    let man = man_page(cmd.clone());
    let path = dir.join(man.get_filename());
    let roff = render(&man)?;
    let mut file = AtomicFile::create(&path)?;
    std::io::Write::write_all(file.writer(), &roff)
        .with_context(|| format!("writing {}", path.display()))?;
    file.commit()?;
    println!("{}", path.display());
    Ok(())
}

/// Run `strahl man`.
pub(crate) fn man(args: ManArgs) -> anyhow::Result<()> {
    let cmd = command();
    match &args.dir {
        None => {
            std::io::Write::write_all(&mut std::io::stdout(), &render(&man_page(cmd))?)
                .context("writing the page to stdout")?;
        }
        Some(dir) => {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
            write_pages(&cmd, dir)?;
        }
    }
    Ok(())
}
