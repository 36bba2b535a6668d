//! The names of the files a batch writes that are not an analysis' own: the output layer
//! ([`super::atomic`]) replaces a folder holding them as paratol's, so it must know them.
//! The batch (above this layer) uses them from here.

/// A draws shard's own file in its folder.
pub const SHARD_FILE: &str = "draws_shard.json";

/// The files a design folder of a batch holds besides the study's tables.
pub const ROW_FILE: &str = "row.json";
pub const HASH_FILE: &str = "input_hash";
/// The SHA-256 of every other file of the folder (see `batch::verify`).
pub const DIGESTS_FILE: &str = "files.sha256";
/// Every file a design folder of a batch holds besides what `analyze` writes (so the
/// folder can be replaced as paratol's own): the row, the input hash, the digests, the
/// contributors.
pub const DESIGN_FILES: [&str; 6] = [
    ROW_FILE,
    HASH_FILE,
    DIGESTS_FILE,
    "contributors.csv",
    "contributors.svg",
    "contributors.png",
];
