//! Zip an FMU: modelDescription.xml from the variable table, the cdylib as
//! binaries/linux64/<modelIdentifier>.so, and the designed data in resources/.

pub mod ssp;

use crate::fmi::{to_xml, FmuResources};
use crate::pipeline::fmu_family::FmuFamily;
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum PackageError {
    #[error("{0}")]
    Design(String),
    #[error("cannot {what} {path}: {source}")]
    Io {
        what: &'static str,
        path: String,
        source: std::io::Error,
    },
    #[error("zip {path}: {source}")]
    Zip {
        path: String,
        source: zip::result::ZipError,
    },
}

fn io<'a>(what: &'static str, path: &'a Path) -> impl FnOnce(std::io::Error) -> PackageError + 'a {
    move |source| PackageError::Io {
        what,
        path: path.display().to_string(),
        source,
    }
}

/// The shared library next to the running executable (cargo puts `libdwt.so` beside `dwt` and
/// `fmu-build` in target/<profile>/).
pub fn find_cdylib() -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    let dir = exe.parent()?;
    [dir.join("libdwt.so"), dir.join("../libdwt.so")]
        .into_iter()
        .find(|p| p.is_file())
}

/// What a packaged FMU holds, for the caller to report.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Packaged {
    pub fmu_path: String,
    pub model_identifier: String,
    pub guid: String,
    pub n_variables: usize,
}

/// Write `<out_dir>/<modelIdentifier>.fmu`.
pub fn package(resources: &FmuResources, cdylib: &Path, out_dir: &Path) -> Result<Packaged, PackageError> {
    let interface = resources.interface().map_err(PackageError::Design)?;
    let id = &interface.model_identifier;
    let xml = to_xml(&interface);
    let so = std::fs::read(cdylib).map_err(io("read the shared library", cdylib))?;
    std::fs::create_dir_all(out_dir).map_err(io("create", out_dir))?;
    let fmu_path = out_dir.join(format!("{id}.fmu"));
    let resources_json = resources.to_json();
    let deflated = zip::CompressionMethod::Deflated;
    write_zip(
        &fmu_path,
        &[
            ("modelDescription.xml".into(), xml.as_bytes(), deflated),
            (format!("binaries/linux64/{id}.so"), &so, deflated),
            (
                format!("resources/{}", crate::fmi::resources::RESOURCE_FILE),
                resources_json.as_bytes(),
                deflated,
            ),
        ],
    )?;
    Ok(Packaged {
        fmu_path: fmu_path.display().to_string(),
        model_identifier: id.clone(),
        guid: interface.guid,
        n_variables: interface.variables.len(),
    })
}

/// Write a zip of (name, bytes, compression) entries.
fn write_zip(path: &Path, entries: &[(String, &[u8], zip::CompressionMethod)]) -> Result<(), PackageError> {
    let file = std::fs::File::create(path).map_err(io("create", path))?;
    let zerr = |source| PackageError::Zip {
        path: path.display().to_string(),
        source,
    };
    let mut zip = zip::ZipWriter::new(file);
    for (name, bytes, method) in entries {
        let opts = zip::write::SimpleFileOptions::default().compression_method(*method);
        zip.start_file(name.as_str(), opts).map_err(zerr)?;
        zip.write_all(bytes).map_err(io("write into", path))?;
    }
    zip.finish().map_err(zerr)?;
    Ok(())
}

/// The model description text of a resources set (what `modelDescription/<id>.xml` holds).
pub fn model_description_xml(resources: &FmuResources) -> Result<String, PackageError> {
    Ok(to_xml(&resources.interface().map_err(PackageError::Design)?))
}

/// What `package_family` wrote.
#[derive(Debug, Clone, serde::Serialize)]
pub struct PackagedFamily {
    pub fmus: Vec<Packaged>,
    pub ssp_path: String,
    pub family_json: String,
    pub modal_points_json: String,
}

/// Write the four FMUs, DwtSystem.ssp, family.json and modal_points.json into `out_dir`.
pub fn package_family(family: &FmuFamily, cdylib: &Path, out_dir: &Path) -> Result<PackagedFamily, PackageError> {
    let mut fmus = Vec::new();
    for r in family.resources() {
        fmus.push(package(r, cdylib, out_dir)?);
    }
    // the SSP: the system structure and the three FMUs it wires
    let parts = ["DwtRig", "DwtAero", "DwtController"];
    let ssd = ssp::system_structure("DwtSystem", &parts, &family.info.connections);
    let ssp_path = out_dir.join("DwtSystem.ssp");
    let mut fmu_bytes = Vec::new();
    for id in parts {
        let fmu = out_dir.join(format!("{id}.fmu"));
        fmu_bytes.push((id, std::fs::read(&fmu).map_err(io("read", &fmu))?));
    }
    let mut entries = vec![(
        "SystemStructure.ssd".to_string(),
        ssd.as_bytes(),
        zip::CompressionMethod::Deflated,
    )];
    // the FMUs are zips already: stored as they are
    for (id, bytes) in &fmu_bytes {
        entries.push((format!("resources/{id}.fmu"), bytes, zip::CompressionMethod::Stored));
    }
    write_zip(&ssp_path, &entries)?;
    let write_json = |name: &str, text: String| -> Result<String, PackageError> {
        let p = out_dir.join(name);
        std::fs::write(&p, text).map_err(io("write", &p))?;
        Ok(p.display().to_string())
    };
    let family_json = write_json(
        "family.json",
        serde_json::to_string_pretty(&family.info).map_err(|e| PackageError::Design(e.to_string()))?,
    )?;
    let modal_points_json = write_json(
        "modal_points.json",
        serde_json::to_string_pretty(&family.modal_points).map_err(|e| PackageError::Design(e.to_string()))?,
    )?;
    Ok(PackagedFamily {
        fmus,
        ssp_path: ssp_path.display().to_string(),
        family_json,
        modal_points_json,
    })
}
