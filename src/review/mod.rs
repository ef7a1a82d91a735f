//! Reviewing a change by its numbers: the committed numbers file and what differs between two of
//! them (`aniso diff`, docs/reviewing.md).
//!
//! * [`numbers_file`] — `NUMBERS.csv`: every reported number on its own line, full precision
//! * [`diff`] — the lines two numbers files disagree on, and how they are printed
//! * [`drive_table`] — docs/model.md's table of the drive against size, quoted from the file

pub mod diff;
pub mod drive_table;
pub mod numbers_file;
