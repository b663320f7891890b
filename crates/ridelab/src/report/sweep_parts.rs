//! A sweep split into shards on a cluster: the directory's manifest (`sweep.json`: the exact
//! arguments, the ridelab version, the split), each shard's part file with a `.done` sidecar
//! (row count, byte count, checksum), and the checks that decide whether a part can be merged
//! or must be run again. Running shards and writing scheduler scripts is the CLI's business.

use crate::sweep::MAX_SWEEP_DESIGNS;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::atomic::{self, StreamFile};
use crate::error::{Error, Result};
use crate::sweep::shard_range;

/// The manifest's file name inside a sweep directory.
pub const MANIFEST: &str = "sweep.json";

/// What every shard of one sweep shares; `sweep_id` fingerprints the rest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The sweep's fingerprint (arguments, model, version).
    pub sweep_id: String,
    /// The ridelab that split it.
    pub ridelab_version: String,
    /// The sweep's arguments, as `ridelab sweep` takes them (no --shard, --out or cluster
    /// options), with the model file's path made absolute.
    pub args: Vec<String>,
    /// Fingerprint of the model as parsed (the file may be edited after the split).
    pub model_fingerprint: String,
    /// Designs in the whole sweep.
    pub designs: usize,
    /// Shards it is split into.
    pub tasks: usize,
    /// `csv` or `jsonl`.
    pub format: String,
}

impl Manifest {
    /// The manifest of a sweep; `sweep_id` is computed from the other fields.
    pub fn new(
        args: Vec<String>,
        model_fingerprint: String,
        designs: usize,
        tasks: usize,
        format: &str,
    ) -> Manifest {
        let version = env!("CARGO_PKG_VERSION").to_string();
        let mut text = format!("{version}\0{model_fingerprint}\0{designs}\0{format}");
        for a in &args {
            text.push('\0');
            text.push_str(a);
        }
        Manifest {
            sweep_id: format!("{:016x}", fnv1a64(text.as_bytes())),
            ridelab_version: version,
            args,
            model_fingerprint,
            designs,
            tasks,
            format: format.to_string(),
        }
    }

    /// The manifest in `dir`, if there is one.
    pub fn read(dir: &Path) -> Result<Option<Manifest>> {
        let path = dir.join(MANIFEST);
        match std::fs::read_to_string(&path) {
            Ok(text) => {
                let m: Manifest = serde_json::from_str(&text).map_err(|e| Error::Parse {
                    file: path.display().to_string(),
                    message: format!("not a ridelab sweep manifest: {e}"),
                })?;
                m.check_consistent(&path)?;
                Ok(Some(m))
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(Error::io(path, e)),
        }
    }

    /// A manifest read from disk is believed only if it is one ridelab could have written:
    /// its id is the fingerprint of its fields (an edited count or argument fails here, before
    /// anything is sized by it), 1 <= tasks <= designs <= [`MAX_SWEEP_DESIGNS`], and a known
    /// format.
    fn check_consistent(&self, path: &Path) -> Result<()> {
        let bad = |message: String| Error::Parse {
            file: path.display().to_string(),
            message,
        };
        if !(1..=MAX_SWEEP_DESIGNS).contains(&self.designs) {
            return Err(bad(format!(
                "designs = {}: a sweep holds 1 to {MAX_SWEEP_DESIGNS} designs",
                self.designs
            )));
        }
        if !(1..=self.designs).contains(&self.tasks) {
            return Err(bad(format!(
                "tasks = {}: must be 1 to the {} designs",
                self.tasks, self.designs
            )));
        }
        if !matches!(self.format.as_str(), "csv" | "jsonl") {
            return Err(bad(format!(
                "format = {:?}: must be csv or jsonl",
                self.format
            )));
        }
        let fresh = Manifest::new(
            self.args.clone(),
            self.model_fingerprint.clone(),
            self.designs,
            self.tasks,
            &self.format,
        );
        if fresh.sweep_id != self.sweep_id || fresh.ridelab_version != self.ridelab_version {
            return Err(bad(format!(
                "sweep_id = {}: does not match the manifest's own fields (it was edited, or written by another ridelab than {}); split the sweep again",
                self.sweep_id, fresh.ridelab_version
            )));
        }
        Ok(())
    }

    /// Writes it into `dir` (atomically).
    pub fn write(&self, dir: &Path) -> Result<()> {
        let text = serde_json::to_string_pretty(self).expect("a manifest serialises") + "\n";
        atomic::write(&dir.join(MANIFEST), text.as_bytes())
    }

    /// `part-K-of-N.csv`.
    pub fn part_name(&self, k: usize) -> String {
        format!("part-{k}-of-{}.{}", self.tasks, self.format)
    }
}

/// The sidecar written after a part is in place: a part without one, or whose bytes do not
/// match it, is not merged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PartRecord {
    /// The sweep it belongs to.
    pub sweep_id: String,
    /// The ridelab that wrote it.
    pub ridelab_version: String,
    /// Its shard, from 1.
    pub shard: usize,
    /// Of how many.
    pub of: usize,
    /// Design indices `[start, end)` this shard evaluated.
    pub designs: [usize; 2],
    /// Data rows written (designs skipped under --skip-invalid have none).
    pub rows: usize,
    /// The part file's length.
    pub bytes: u64,
    /// Its FNV-1a 64 hash, hex.
    pub fnv1a64: String,
}

/// The sidecar's path for a part.
pub fn sidecar_path(part: &Path) -> PathBuf {
    let mut name = part.file_name().unwrap_or_default().to_os_string();
    name.push(".done");
    part.with_file_name(name)
}

/// Writes shard `k`'s part and then its sidecar, each atomically: killed at any point, the
/// shard leaves either nothing merge accepts or a complete part.
pub fn write_part(
    dir: &Path,
    manifest: &Manifest,
    k: usize,
    bytes: &[u8],
    rows: usize,
) -> Result<PathBuf> {
    let mut part = PartWriter::create(dir, manifest, k)?;
    part.put(bytes)?;
    part.finish(rows)
}

/// Shard `k`'s part written as its rows are computed: the bytes stream to a temporary file
/// beside the part while their length and hash are kept, and [`PartWriter::finish`] puts the
/// part in place and then writes the sidecar that vouches for it. Dropped unfinished (an error
/// on the way), the temporary file goes and the directory is as it was.
pub struct PartWriter<'m> {
    file: StreamFile,
    part: PathBuf,
    manifest: &'m Manifest,
    k: usize,
    bytes: u64,
    hash: u64,
}

impl<'m> PartWriter<'m> {
    /// Starts shard `k`'s part in `dir`.
    pub fn create(dir: &Path, manifest: &'m Manifest, k: usize) -> Result<PartWriter<'m>> {
        shard_range(manifest.designs, k, manifest.tasks)?;
        let part = dir.join(manifest.part_name(k));
        Ok(PartWriter {
            file: StreamFile::create(&part)?,
            part,
            manifest,
            k,
            bytes: 0,
            hash: FNV1A64_START,
        })
    }

    /// Appends `bytes` to the part.
    pub fn put(&mut self, bytes: &[u8]) -> Result<()> {
        self.file
            .write_all(bytes)
            .map_err(|e| Error::io(&self.part, e))?;
        self.bytes += bytes.len() as u64;
        self.hash = fnv1a64_extend(self.hash, bytes);
        Ok(())
    }

    /// Puts the part in place, then its sidecar (`rows` data rows); returns the part's path.
    pub fn finish(self, rows: usize) -> Result<PathBuf> {
        let range = shard_range(self.manifest.designs, self.k, self.manifest.tasks)?;
        // the old sidecar never vouches for new bytes
        let _ = std::fs::remove_file(sidecar_path(&self.part));
        self.file.commit()?;
        if crate::settings::get().test_kill_after_part == Some(self.k) {
            // test hook: die between the part and its sidecar, as a preempted task would
            std::process::abort();
        }
        let record = PartRecord {
            sweep_id: self.manifest.sweep_id.clone(),
            ridelab_version: self.manifest.ridelab_version.clone(),
            shard: self.k,
            of: self.manifest.tasks,
            designs: [range.start, range.end],
            rows,
            bytes: self.bytes,
            fnv1a64: format!("{:016x}", self.hash),
        };
        let text = serde_json::to_string_pretty(&record).expect("a record serialises") + "\n";
        atomic::write(&sidecar_path(&self.part), text.as_bytes())?;
        Ok(self.part)
    }
}

/// Why a part cannot be merged.
#[derive(Debug, Clone, PartialEq)]
pub enum PartProblem {
    /// No part file.
    Missing,
    /// The part is there but its sidecar is not: the shard died before it finished.
    Incomplete,
    /// The sidecar belongs to another sweep (other arguments, model or version).
    Foreign {
        /// The sidecar's sweep.
        sweep_id: String,
        /// Its ridelab version.
        version: String,
    },
    /// The sidecar names another shard or split, or another design range.
    Mismatched(String),
    /// The bytes are not the ones the sidecar vouches for (truncated, edited).
    Damaged(String),
}

impl std::fmt::Display for PartProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PartProblem::Missing => write!(f, "missing"),
            PartProblem::Incomplete => write!(f, "incomplete (no .done sidecar: the shard did not finish)"),
            PartProblem::Foreign { sweep_id, version } => write!(
                f,
                "from another sweep (id {sweep_id}, ridelab {version}): other arguments, model or version"
            ),
            PartProblem::Mismatched(why) => write!(f, "mismatched: {why}"),
            PartProblem::Damaged(why) => write!(f, "damaged: {why}"),
        }
    }
}

/// Checks shard `k`'s part in `dir` against the manifest; `Ok(rows)` if it can be merged.
pub fn check_part(
    dir: &Path,
    manifest: &Manifest,
    k: usize,
) -> std::result::Result<usize, PartProblem> {
    let part = dir.join(manifest.part_name(k));
    let bytes = match std::fs::read(&part) {
        Ok(b) => b,
        Err(_) => return Err(PartProblem::Missing),
    };
    let Ok(text) = std::fs::read_to_string(sidecar_path(&part)) else {
        return Err(PartProblem::Incomplete);
    };
    let record: PartRecord = serde_json::from_str(&text)
        .map_err(|e| PartProblem::Damaged(format!("unreadable sidecar ({e})")))?;
    if record.sweep_id != manifest.sweep_id {
        return Err(PartProblem::Foreign {
            sweep_id: record.sweep_id,
            version: record.ridelab_version,
        });
    }
    let range = shard_range(manifest.designs, k, manifest.tasks)
        .map_err(|e| PartProblem::Mismatched(e.to_string()))?;
    if record.shard != k
        || record.of != manifest.tasks
        || record.designs != [range.start, range.end]
    {
        return Err(PartProblem::Mismatched(format!(
            "the sidecar says shard {}/{} over designs {}..{}, this is shard {k}/{} over {}..{}",
            record.shard,
            record.of,
            record.designs[0],
            record.designs[1],
            manifest.tasks,
            range.start,
            range.end
        )));
    }
    if record.bytes != bytes.len() as u64 {
        return Err(PartProblem::Damaged(format!(
            "{} bytes, the shard wrote {}",
            bytes.len(),
            record.bytes
        )));
    }
    let sum = format!("{:016x}", fnv1a64(&bytes));
    if sum != record.fnv1a64 {
        return Err(PartProblem::Damaged(format!(
            "checksum {sum}, the shard wrote {}",
            record.fnv1a64
        )));
    }
    Ok(record.rows)
}

/// Part files in `dir` that belong to no shard of this split (another N, or K > N): merging
/// beside them would double-count designs.
pub fn stray_parts(dir: &Path, manifest: &Manifest) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut stray: Vec<String> = entries
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("part-") && !n.ends_with(".done"))
        .filter(|n| !(1..=manifest.tasks).any(|k| *n == manifest.part_name(k)))
        .collect();
    stray.sort();
    stray
}

/// The merged output (the parts in shard order, which is the unsharded sweep's output byte
/// for byte), or every problem found, by shard.
pub fn merge(
    dir: &Path,
    manifest: &Manifest,
) -> std::result::Result<Vec<u8>, Vec<(usize, PartProblem)>> {
    let mut problems = Vec::new();
    for k in 1..=manifest.tasks {
        if let Err(p) = check_part(dir, manifest, k) {
            problems.push((k, p));
        }
    }
    for name in stray_parts(dir, manifest) {
        problems.push((
            0,
            PartProblem::Mismatched(format!(
                "{name} is not a part of this {}-way split (remove it)",
                manifest.tasks
            )),
        ));
    }
    if !problems.is_empty() {
        return Err(problems);
    }
    let mut out = Vec::new();
    for k in 1..=manifest.tasks {
        match std::fs::read(dir.join(manifest.part_name(k))) {
            Ok(b) => out.extend_from_slice(&b),
            Err(_) => return Err(vec![(k, PartProblem::Missing)]),
        }
    }
    Ok(out)
}

/// FNV-1a, 64 bit: a checksum against truncation and edits (not against an adversary).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    fnv1a64_extend(FNV1A64_START, bytes)
}

/// FNV-1a 64's offset basis: the hash of no bytes.
const FNV1A64_START: u64 = 0xcbf2_9ce4_8422_2325;

/// The FNV-1a 64 hash of the bytes hashed to `h` followed by `bytes`.
fn fnv1a64_extend(h: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(h, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a64_matches_the_reference_vectors() {
        assert_eq!(fnv1a64(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a64(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x85944171f73967e8);
    }

    #[test]
    fn the_sweep_id_changes_with_every_field() {
        let base = Manifest::new(
            vec!["--vary".into(), "k=1:2:3".into()],
            "m".into(),
            3,
            2,
            "csv",
        );
        let other = [
            Manifest::new(
                vec!["--vary".into(), "k=1:2:4".into()],
                "m".into(),
                3,
                2,
                "csv",
            ),
            Manifest::new(
                vec!["--vary".into(), "k=1:2:3".into()],
                "n".into(),
                3,
                2,
                "csv",
            ),
            Manifest::new(
                vec!["--vary".into(), "k=1:2:3".into()],
                "m".into(),
                4,
                2,
                "csv",
            ),
            Manifest::new(
                vec!["--vary".into(), "k=1:2:3".into()],
                "m".into(),
                3,
                2,
                "jsonl",
            ),
        ];
        for o in &other {
            assert_ne!(o.sweep_id, base.sweep_id, "{o:?}");
        }
        // the split itself is not part of the identity: a re-split is the same sweep
        let resplit = Manifest::new(
            vec!["--vary".into(), "k=1:2:3".into()],
            "m".into(),
            3,
            5,
            "csv",
        );
        assert_eq!(resplit.sweep_id, base.sweep_id);
    }
}
