//! Unit tests of the stability measures on constructed spike data.
