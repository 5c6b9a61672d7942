//! The result tables: how they are written and read.

pub mod parquet;
