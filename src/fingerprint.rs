//! Fingerprints: what a result depends on, in 16 hex digits.
//!
//! A result's fingerprint is the SHA-256 of the workflow's name, helisim's version, the case as
//! it was run (its canonical TOML after every command-line override, without the free-text
//! `case.notes` and without the fields at their schema defaults and the sections left empty, so that
//! a field or section added to the schema leaves earlier results valid) and the content of any mesh file it read. Two results with the same fingerprint
//! come from the same computation; resume (`sweep`, `benchmark`) and `ale --restart` trust a
//! result or a checkpoint only when its fingerprint is the one they would compute now.

use sha2::{Digest, Sha256};

use crate::case::Case;
use crate::output::IoError;

/// The fingerprint of `case` run by `workflow` (`run`, `ale`).
pub fn of_case(case: &Case, workflow: &str) -> Result<String, IoError> {
    let table = canonical(case);
    let mut h = Sha256::new();
    h.update(workflow.as_bytes());
    h.update([0]);
    h.update(crate::record::HELISIM_VERSION.as_bytes());
    h.update([0]);
    h.update(toml::to_string(&table).expect("a case serialises").as_bytes());
    if let Some(file) = &case.mesh.file {
        let p = std::path::Path::new(file);
        let bytes = std::fs::read(p).map_err(|e| IoError::new(p, e))?;
        h.update([0]);
        h.update(&bytes);
    }
    Ok(hex(&h.finalize()[..8]))
}

/// The case as a fingerprint hashes it: its table without the notes, the fields at their
/// defaults and the sections left empty.
fn canonical(case: &Case) -> toml::Table {
    let mut table = case.to_table();
    for f in crate::case::schema::FIELDS {
        let (section, name) = f.split();
        let at_default =
            f.default_value().is_some() && crate::case::schema::lookup(&table, f.key) == f.default_value().as_ref();
        if at_default || f.key == "case.notes" {
            let mut t = Some(&mut table);
            for part in section.split('.') {
                t = t.and_then(|t| t.get_mut(part)).and_then(|v| v.as_table_mut());
            }
            if let Some(t) = t {
                t.remove(name);
            }
        }
    }
    // A section whose fields are all at their defaults goes with them, so that a section added to
    // the schema leaves earlier results valid too.
    table.retain(|_, v| v.as_table().is_none_or(|t| !t.is_empty()));
    table
}

/// The fingerprint of some bytes (a checkpoint's state).
pub fn of_bytes(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes)[..8])
}

fn hex(b: &[u8]) -> String {
    b.iter().map(|x| format!("{x:02x}")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fingerprint_follows_every_setting_but_the_notes() {
        let text = "[case]\nname = \"T\"\n[fluid]\nfrequency = 2.0\n[channel]\nradius = 1.8\n[tail]\namplitude = 0.2\nwavelength = 1.6\n";
        let a = Case::from_toml_str(text, "t").unwrap();
        let fa = of_case(&a, "run").unwrap();
        assert_eq!(fa.len(), 16);
        assert_eq!(fa, of_case(&a.clone(), "run").unwrap(), "deterministic");
        let mut b = a.clone();
        b.case.notes = "other words".into();
        assert_eq!(fa, of_case(&b, "run").unwrap());
        let mut c = a.clone();
        c.mesh.preset = crate::case::MeshPreset::Coarse;
        assert_ne!(fa, of_case(&c, "run").unwrap());
        assert_ne!(fa, of_case(&a, "ale").unwrap());
        // A field set to its default is the same computation as the field left out.
        let explicit = text.replace("[channel]", "[channel]\nlength = 50.0\nends = \"open\"");
        assert_eq!(fa, of_case(&Case::from_toml_str(&explicit, "t").unwrap(), "run").unwrap());
        // A section of defaults only is left out like its fields (`[dynamics]`, when added, changed
        // every earlier fingerprint by its empty table); set, it counts.
        let mut d = a.clone();
        d.dynamics.gravity = 1.0;
        assert_ne!(fa, of_case(&d, "run").unwrap());
        let t = canonical(&a);
        assert!(!t.contains_key("dynamics") && !t.contains_key("output"), "{t:?}");
    }
}
