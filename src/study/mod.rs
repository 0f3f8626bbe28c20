//! The study: sweeps' results read typed ([`results`]), what the study says each swept field
//! does and the verdict on ours ([`trend`]), its tables ([`tables`]), fitted surface
//! ([`fit`]) and the forms beside it ([`forms`]), the heat analysis ([`heat`]), the charts ([`charts`]) and the report
//! (`repose report`, [`report`]).

pub mod charts;
pub mod fit;
pub mod forms;
pub mod heat;
pub mod report;
pub mod results;
pub mod tables;
pub mod trend;
