//! Verification harness for sphmls: runs the paper's cases, measures orders of
//! convergence, checks them against gates and writes Markdown reports with
//! PNG figures and the CSV data behind them.

pub mod cases;
pub mod config;
pub mod convergence;
pub mod drive;
pub mod harness;
pub mod outdir;
pub mod plot;
pub mod problem;
pub mod report;
pub mod runner;
pub mod tables;
