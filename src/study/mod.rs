//! The study: sweeps' results, fits, charts and the report.

pub mod charts;
pub mod fit;
pub mod heat;
pub mod report;
pub mod results;
