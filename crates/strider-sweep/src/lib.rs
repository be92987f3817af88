//! # strider-sweep
//!
//! The engine under every Strider map: many independent cells (one walk each, say) run in
//! parallel with rayon, deterministic (a cell's result depends on its index alone, never on
//! the thread count or order), journalled to a CSV file so a run killed at any instant
//! resumes where it stopped ([`cells`]), split into shards `K/N` (cells with
//! `index mod N == K`) that run on different machines or Slurm array tasks into folders
//! of the same layout, and merged back into a result byte for byte equal to a single
//! machine's run ([`folder`]). Generic over the cell type ([`Cell`]); what a cell means is
//! the engine's (`strider_control::sweep` for the simple walker, `strider-robustness` for
//! the biped).
//!
//! The library never prints.
#![warn(missing_docs)]

pub mod cells;
mod error;
pub mod folder;
mod shard;

pub use cells::{
    cell_seed, fingerprint, no_progress, read_journal, write_atomically, write_journal, Cell,
    Progress, Sweep, MAX_CELLS,
};
pub use error::SweepError;
pub use folder::{merge, Manifest, Merged};
pub use shard::Shard;
