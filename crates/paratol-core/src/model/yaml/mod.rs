//! The YAML of tolerance files as a tree that remembers positions: parsing, writing it
//! back with a table of positions, finding a node's position, and better error positions
//! (for `extends:`, variant tables and the loader's messages).

pub(super) mod emit;
pub(super) mod errors;
pub(super) mod seek;
pub(super) mod tree;
