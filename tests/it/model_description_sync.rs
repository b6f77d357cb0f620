//! The checked-in model descriptions are what the built-in cases generate today: modelDescription/DwtRig.xml
//! (the default case's rig) and modelDescription/<case>/<id>.xml (the FMU family of each shipped case).
//! Refresh them with `cargo fmu --rig-only --write-model-description` and `cargo fmu CASE --write-model-description`.

#[test]
fn checked_in_model_description_is_current() {
    let lc = dwt::case::load(dwt::case::builtin::DEFAULT_CASE, &[]).unwrap();
    let design = dwt::pipeline::rig_design(&lc).unwrap();
    let xml = dwt::fmu_package::model_description_xml(&dwt::fmi::FmuResources::rig(design)).unwrap();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/modelDescription/DwtRig.xml");
    let on_disk = std::fs::read_to_string(path).unwrap();
    assert!(
        on_disk == xml,
        "modelDescription/DwtRig.xml is stale: run `cargo fmu --write-model-description`"
    );
}

#[test]
fn value_references_are_positions_and_names_unique() {
    let lc = dwt::case::load(dwt::case::builtin::DEFAULT_CASE, &[]).unwrap();
    let design = dwt::pipeline::rig_design(&lc).unwrap();
    let fi = dwt::fmi::FmuResources::rig(design).interface().unwrap();
    let vars = &fi.variables.variables;
    // 1 internal step + 1 pluck + 4 inputs + 5 x 4 outputs + 7 x 4 exciter parameters.
    assert_eq!(vars.len(), 1 + 1 + 4 + 20 + 28);
    for (k, v) in vars.iter().enumerate() {
        assert_eq!(v.value_reference as usize, k + 1);
        assert!(vars[..k].iter().all(|w| w.name != v.name), "duplicate {}", v.name);
    }
}

#[test]
fn checked_in_family_model_descriptions_are_current() {
    for case in ["paper-plate", "experimental-plate"] {
        let lc = dwt::case::load(case, &[]).unwrap();
        let family = dwt::pipeline::fmu_family::fmu_family(&lc).unwrap();
        for r in family.resources() {
            let id = r.model_identifier();
            let xml = dwt::fmu_package::model_description_xml(r).unwrap();
            let path = format!("{}/modelDescription/{case}/{id}.xml", env!("CARGO_MANIFEST_DIR"));
            let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
            assert!(
                on_disk == xml,
                "{path} is stale: run `cargo fmu {case} --write-model-description`"
            );
        }
    }
}
