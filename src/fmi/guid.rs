//! A deterministic GUID: SHA-256 of the model identifier, the variable table and the designed
//! data in resources/, so a model description and resources that do not belong together are
//! caught at fmi2Instantiate.

use sha2::{Digest, Sha256};

pub fn guid_for(model_identifier: &str, variables_json: &str, resources_json: &str) -> String {
    let mut h = Sha256::new();
    for part in [model_identifier, variables_json, resources_json] {
        h.update((part.len() as u64).to_le_bytes());
        h.update(part.as_bytes());
    }
    let d = h.finalize();
    let hex: String = d.iter().take(16).map(|b| format!("{b:02x}")).collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn guid_is_stable_and_shaped() {
        let g = super::guid_for("DwtRig", "[]", "{}");
        assert_eq!(g, super::guid_for("DwtRig", "[]", "{}"));
        assert_ne!(g, super::guid_for("DwtRig", "[]", "{ }"));
        assert_eq!(g.len(), 38);
        assert!(g.starts_with('{') && g.ends_with('}'));
    }
}
