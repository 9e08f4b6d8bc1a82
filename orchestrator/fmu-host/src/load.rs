//! Loading an FMU: the archive checked before anything is extracted, the FMI version
//! read first (1.0 is refused by name), the model description's variables, the binary
//! for this platform and the functions the host calls, then the instance. FMI 2.0 goes
//! through the `fmi` crate's instance; FMI 3.0 through [`crate::fmi3`].

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::var::Causality;
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::Common as _;
use fmi::schema::fmi2::ScalarVariableElement;
use fmi::traits::FmiImport;

use crate::fmi3::{self, Instance3};
use crate::fmu::{Backend, FmiVersion, Fmu, Unpacked3, V2, V3};
use crate::logcap;
use crate::var::{VarInfo, VarType};
use ssp::Value;

/// Errors loading an FMU.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("FMU not found: {0} (build the project's FMUs with `cargo fmu`, or pass --plant/--learner)")]
    Missing(PathBuf),
    #[error("{path}: {msg}")]
    Bad { path: PathBuf, msg: String },
}

pub(crate) fn bad(path: &Path, msg: impl Into<String>) -> LoadError {
    LoadError::Bad { path: path.to_owned(), msg: msg.into() }
}

/// The FMI 2.0 functions the master calls; an FMU lacking one is refused at load
/// (the `fmi` crate would panic at the call).
const REQUIRED_SYMBOLS: &[&str] = &[
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2DoStep",
    "fmi2GetBooleanStatus",
    "fmi2GetRealStatus",
    "fmi2FreeFMUstate",
];

/// Needed for FMU states (evaluation save/restore, checkpoints).
pub const STATE_SYMBOLS: &[&str] = &[
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
];

impl Fmu {
    /// Import `path` (FMI 2.0 or 3.0 co-simulation) and instantiate it as instance `name`.
    pub fn load(path: &Path, name: &str, logging_on: bool) -> Result<Fmu, LoadError> {
        if !path.is_file() {
            return Err(LoadError::Missing(path.to_owned()));
        }
        crate::archive::check_fmu_archive(path).map_err(|e| bad(path, e))?;
        // Version first, for a clear message on FMI 1.0 files.
        let min =
            fmi::import::peek_descr_path(path).map_err(|e| bad(path, format!("not a readable FMU: {}", flat(&e))))?;
        let mut fmu = if min.fmi_version.starts_with("2.") {
            load2(path, name, logging_on)?
        } else if min.fmi_version.starts_with("3.") {
            load3(path, name, logging_on)?
        } else {
            return Err(bad(
                path,
                format!("FMI version {} is not supported (FMI 2.0 and 3.0 co-simulation FMUs only)", min.fmi_version),
            ));
        };
        if let Ok(xml) = std::fs::read_to_string(fmu.unpacked_dir().join("modelDescription.xml")) {
            let ranges = crate::var::declared_ranges(&xml);
            for v in &mut fmu.vars {
                if let Some(&(min, max)) = ranges.get(&v.name) {
                    (v.min, v.max) = (min, max);
                }
            }
        }
        Ok(fmu)
    }
}

fn index(path: &Path, vars: &[VarInfo]) -> Result<HashMap<String, usize>, LoadError> {
    let mut by_name = HashMap::new();
    for (i, v) in vars.iter().enumerate() {
        if by_name.insert(v.name.clone(), i).is_some() {
            return Err(bad(path, format!("two variables are named '{}'", v.name)));
        }
    }
    // Aliases (same type and value reference) are legal FMI, but not between interface
    // variables: an input aliased to an output, or two outputs that are one, would
    // silently break the wiring.
    let mut seen: HashMap<(String, u32), &str> = HashMap::new();
    for v in vars.iter().filter(|v| !matches!(v.causality, Causality::Local)) {
        if let Some(other) = seen.insert((format!("{:?}", v.ty), v.vr), &v.name) {
            return Err(bad(
                path,
                format!(
                    "variables '{other}' and '{}' share value reference {} ({:?}): aliased interface variables are not supported",
                    v.name, v.vr, v.ty
                ),
            ));
        }
    }
    Ok(by_name)
}

fn not_cs(path: &Path) -> LoadError {
    bad(path, "not a co-simulation FMU (no <CoSimulation> element; model exchange is not supported)")
}

fn instantiation_failed(path: &Path, name: &str, what: &str, guid: &str, why: String) -> LoadError {
    let log = logcap::last_line(name).map(|l| format!("; the FMU logged: {l}")).unwrap_or_default();
    bad(path, format!("{what} failed ({why}) for instance '{name}' with {guid} from its modelDescription.xml{log}"))
}

/// An FMI 2.0 FMU through the `fmi` crate.
/// FMI 2.0 imports (unpacked folder and model description) shared by path.
pub(crate) static IMPORTS2: crate::cache::Cache<Fmi2Import> = crate::cache::Cache::new();
/// FMI 3.0 unpacked folders and model descriptions shared by path.
pub(crate) static IMPORTS3: crate::cache::Cache<Unpacked3> = crate::cache::Cache::new();

fn load2(path: &Path, name: &str, logging_on: bool) -> Result<Fmu, LoadError> {
    let import = IMPORTS2.get_or(
        path,
        || fmi::import::from_path::<Fmi2Import>(path).map_err(|e| bad(path, format!("cannot import: {}", flat(&e)))),
        |i| {
            !i.model_description()
                .co_simulation
                .as_ref()
                .and_then(|c| c.can_be_instantiated_only_once_per_process)
                .unwrap_or(false)
        },
    )?;
    let md = import.model_description();
    let cs = md.co_simulation.as_ref().ok_or_else(|| not_cs(path))?;
    let model_identifier = cs.model_identifier.clone();
    let guid = md.guid.clone();
    let (can_get_set_state, can_serialize_state) =
        (cs.can_get_and_set_fmu_state.unwrap_or(false), cs.can_serialize_fmu_state.unwrap_or(false));
    let can_handle_variable_step = cs.can_handle_variable_communication_step_size.unwrap_or(false);
    let (default_tolerance, default_start_time) = match &md.default_experiment {
        Some(d) => (d.tolerance, d.start_time),
        None => (None, None),
    };
    let vars = read_variables(md);
    let by_name = index(path, &vars)?;
    let missing_state_symbols = check_binary(path, &import, &model_identifier)?;
    logcap::clear(name);
    let inst = import
        .instantiate_cs(name, false, logging_on)
        .map_err(|e| instantiation_failed(path, name, "fmi2Instantiate", &format!("GUID {guid}"), flat(&e)))?;
    let tp = inst.get_types_platform();
    if tp != "default" {
        return Err(bad(path, format!("fmi2GetTypesPlatform returned '{tp}', expected 'default'")));
    }
    Ok(Fmu {
        backend: Backend::V2(V2 { inst, import, slots: Vec::new() }),
        name: name.to_owned(),
        path: path.to_owned(),
        file: path.display().to_string(),
        version: FmiVersion::V2,
        guid,
        model_identifier,
        can_get_set_state,
        can_serialize_state,
        can_handle_variable_step,
        default_tolerance,
        default_start_time,
        vars,
        by_name,
        missing_state_symbols,
    })
}

/// An FMI 2.0 model description's variables.
fn read_variables(md: &fmi::schema::fmi2::Fmi2ModelDescription) -> Vec<VarInfo> {
    let mut vars = Vec::new();
    for v in md.model_variables.variables.iter() {
        let (ty, start) = match &v.elem {
            ScalarVariableElement::Real(r) => (VarType::Real, r.start.map(Value::Real)),
            ScalarVariableElement::Integer(i) => (VarType::Integer, i.start.map(|x| Value::Integer(x as i64))),
            ScalarVariableElement::Boolean(b) => (VarType::Boolean, b.start.map(Value::Boolean)),
            ScalarVariableElement::String => (VarType::String, None),
            ScalarVariableElement::Enumeration => (VarType::Enumeration, None),
        };
        vars.push(VarInfo {
            name: v.name.clone(),
            vr: v.value_reference,
            causality: v.causality.clone().into(),
            variability: v.variability.unwrap_or_default().into(),
            initial: v.initial.clone().map(Into::into),
            ty,
            start,
            min: None,
            max: None,
        });
    }

    vars
}

/// The FMU's binary for this platform: present, loadable (pythonfmu FMUs get libpython
/// first), exporting every function the master calls. Returns the FMU-state functions it
/// lacks (needed only by masters that save states).
fn check_binary(path: &Path, import: &Fmi2Import, model_identifier: &str) -> Result<Vec<&'static str>, LoadError> {
    // The shared library and its symbols.
    let lib_rel = import.shared_lib_path(model_identifier).map_err(|e| bad(path, flat(&e)))?;
    let lib_path = import.archive_path().join(&lib_rel);
    if !lib_path.is_file() {
        return Err(bad(
            path,
            format!("no binary for this platform: {} is missing from the archive", lib_rel.display()),
        ));
    }
    // pythonfmu FMUs need libpython loaded globally first (see pyfmu.rs).
    crate::pyfmu::prepare(import.archive_path()).map_err(|e| bad(path, e))?;
    let mut missing_state_symbols = Vec::new();
    {
        // SAFETY: loading the FMU's own library, as the fmi crate does next.
        let lib = unsafe { libloading::Library::new(&lib_path) }
            .map_err(|e| bad(path, format!("cannot load {}: {e}", lib_rel.display())))?;
        let mut missing = Vec::new();
        for s in REQUIRED_SYMBOLS {
            // SAFETY: only the symbol's presence is checked; it is never called.
            let found = unsafe { lib.get::<*const ()>(s.as_bytes()) }.is_ok();
            if !found {
                missing.push(*s);
            }
        }
        for s in STATE_SYMBOLS {
            let found = unsafe { lib.get::<*const ()>(s.as_bytes()) }.is_ok();
            if !found {
                missing_state_symbols.push(*s);
            }
        }
        if !missing.is_empty() {
            return Err(bad(
                path,
                format!("{} does not export the FMI 2.0 function(s) {}", lib_rel.display(), missing.join(", ")),
            ));
        }
    }

    Ok(missing_state_symbols)
}

/// An error and its sources on one line.
pub fn flat(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut src = e.source();
    while let Some(x) = src {
        let m = x.to_string();
        if !s.contains(&m) {
            s.push_str(": ");
            s.push_str(&m);
        }
        src = x.source();
    }
    s
}

/// The platform folder of FMI 3.0 binaries on this host (`binaries/<tuple>/`).
fn platform3() -> Option<&'static str> {
    match (std::env::consts::ARCH, std::env::consts::OS) {
        ("x86_64", "linux") => Some("x86_64-linux"),
        ("aarch64", "linux") => Some("aarch64-linux"),
        ("x86_64", "macos") => Some("x86_64-darwin"),
        ("aarch64", "macos") => Some("aarch64-darwin"),
        ("x86_64", "windows") => Some("x86_64-windows"),
        _ => None,
    }
}

/// An FMI 3.0 FMU: unpacked here (the archive was checked), its model description read
/// by [`crate::md3`], its library loaded with `fmi-sys`'s FMI 3.0 bindings, instantiated by
/// [`Instance3`].
fn unpack3(path: &Path) -> Result<Unpacked3, LoadError> {
    let dir = tempfile::Builder::new()
        .prefix("reach-fmu3")
        .tempdir()
        .map_err(|e| bad(path, format!("cannot create a temporary folder: {e}")))?;
    let f = std::fs::File::open(path).map_err(|e| bad(path, format!("cannot open: {e}")))?;
    zip::ZipArchive::new(f)
        .and_then(|mut z| z.extract(dir.path()))
        .map_err(|e| bad(path, format!("cannot unpack: {e}")))?;
    let xml = std::fs::read_to_string(dir.path().join("modelDescription.xml"))
        .map_err(|e| bad(path, format!("cannot read modelDescription.xml: {e}")))?;
    let md = crate::md3::parse(&xml).map_err(|e| bad(path, format!("modelDescription.xml: {e}")))?;
    Ok(Unpacked3 { dir, md })
}

fn load3(path: &Path, name: &str, logging_on: bool) -> Result<Fmu, LoadError> {
    let unpacked = IMPORTS3.get_or(path, || unpack3(path), |u| !u.md.can_be_instantiated_only_once_per_process())?;
    let (dir, md) = (unpacked.dir.path().to_owned(), unpacked.md.clone());
    let cs = md.co_simulation.clone().ok_or_else(|| not_cs(path))?;
    let by_name = index(path, &md.variables)?;
    let plat = platform3().ok_or_else(|| bad(path, "FMI 3.0 binaries are not supported on this platform"))?;
    let lib_rel =
        PathBuf::from("binaries").join(plat).join(format!("{}{}", cs.model_identifier, std::env::consts::DLL_SUFFIX));
    let lib = dir.join(&lib_rel);
    if !lib.is_file() {
        return Err(bad(
            path,
            format!("no binary for this platform: {} is missing from the archive", lib_rel.display()),
        ));
    }
    crate::pyfmu::prepare(&dir).map_err(|e| bad(path, e))?;
    // SAFETY: loading the FMU's own library, as every importer does.
    let binding = unsafe { fmi::fmi3::binding::Fmi3Binding::new(&lib) }
        .map_err(|e| bad(path, format!("cannot load {}: {e}", lib_rel.display())))?;
    let missing = fmi3::missing(&binding, fmi3::REQUIRED);
    if !missing.is_empty() {
        return Err(bad(
            path,
            format!("{} does not export the FMI 3.0 function(s) {}", lib_rel.display(), missing.join(", ")),
        ));
    }
    let missing_state_symbols = fmi3::missing(&binding, fmi3::STATE);
    logcap::clear(name);
    let resources = format!("{}{}", dir.join("resources").display(), std::path::MAIN_SEPARATOR);
    let token = md.instantiation_token.clone();
    let inst = Instance3::instantiate(binding, name, &token, &resources, logging_on).ok_or_else(|| {
        instantiation_failed(
            path,
            name,
            "fmi3InstantiateCoSimulation",
            &format!("instantiationToken {token}"),
            "it returned NULL".into(),
        )
    })?;
    Ok(Fmu {
        backend: Backend::V3(V3 { inst, unpacked }),
        name: name.to_owned(),
        path: path.to_owned(),
        file: path.display().to_string(),
        version: FmiVersion::V3,
        guid: token,
        model_identifier: cs.model_identifier,
        can_get_set_state: cs.can_get_and_set_fmu_state,
        can_serialize_state: cs.can_serialize_fmu_state,
        can_handle_variable_step: cs.can_handle_variable_communication_step_size,
        default_tolerance: md.default_tolerance,
        default_start_time: md.default_start_time,
        vars: md.variables,
        by_name,
        missing_state_symbols,
    })
}
