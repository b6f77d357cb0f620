//! The checked-in modelDescription/DwtRig.xml is what the default case generates today.
//! Refresh it with `cargo fmu --write-model-description`.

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
    // 1 internal step + 4 inputs + 5 x 4 outputs + 7 x 4 exciter parameters.
    assert_eq!(vars.len(), 1 + 4 + 20 + 28);
    for (k, v) in vars.iter().enumerate() {
        assert_eq!(v.value_reference as usize, k + 1);
        assert!(vars[..k].iter().all(|w| w.name != v.name), "duplicate {}", v.name);
    }
}
