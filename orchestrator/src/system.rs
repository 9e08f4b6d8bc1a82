//! A system of FMUs wired from an SSP system structure.
//!
//! Connections are resolved once into value references and slots of a typed value
//! store; one master step of a component is then: gather its inputs from the store,
//! fmi2Set*, fmi2DoStep, fmi2Get* of its outputs into the store. No allocation, no
//! string lookup.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use fmi::schema::fmi2::Causality;

use crate::fmu::{causality_str, Fmu, FmuCallError, VarType};
use crate::ssp::{ConnectorType, Kind, Parameter, SystemStructure, Value};

/// A slot in the value store.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    Real(usize),
    Integer(usize),
    Boolean(usize),
}

#[derive(Debug, Default)]
struct Plan {
    out_r_vrs: Vec<u32>,
    out_r_off: usize,
    out_i_vrs: Vec<u32>,
    out_i_off: usize,
    out_b_vrs: Vec<u32>,
    out_b_off: usize,
    in_r_vrs: Vec<u32>,
    in_r_src: Vec<usize>,
    in_r_buf: Vec<f64>,
    in_i_vrs: Vec<u32>,
    in_i_src: Vec<usize>,
    in_i_buf: Vec<i32>,
    in_b_vrs: Vec<u32>,
    in_b_src: Vec<usize>,
    in_b_buf: Vec<i32>,
    /// (variable name, slot) of everything read into the store.
    read: Vec<(String, Slot)>,
    /// (connected input, slot of its source).
    sources: Vec<(String, Slot)>,
}

/// Resolved parameters of one component: (variable, value) after checks.
pub type Params = Vec<(String, Value)>;

pub struct System {
    pub structure: SystemStructure,
    pub comps: Vec<Fmu>,
    pub params: Vec<Params>,
    pub real: Vec<f64>,
    pub int: Vec<i32>,
    pub boolean: Vec<i32>,
    plans: Vec<Plan>,
}

/// Map an SSP connector type to the FMI storage type it must match.
fn connector_matches(ct: ConnectorType, vt: VarType) -> bool {
    matches!(
        (ct, vt),
        (ConnectorType::Real, VarType::Real)
            | (ConnectorType::Integer, VarType::Integer)
            | (ConnectorType::Enumeration, VarType::Enumeration)
            | (ConnectorType::Enumeration, VarType::Integer)
            | (ConnectorType::Integer, VarType::Enumeration)
            | (ConnectorType::Boolean, VarType::Boolean)
            | (ConnectorType::String, VarType::String)
    )
}

fn kind_matches(k: Kind, c: &Causality) -> bool {
    match k {
        Kind::Input => *c == Causality::Input,
        Kind::Output => *c == Causality::Output,
        Kind::Parameter => *c == Causality::Parameter,
        Kind::CalculatedParameter => *c == Causality::CalculatedParameter,
        Kind::InOut | Kind::Unspecified => true,
    }
}

/// How to find the FMU files: overrides per component name, and a fallback folder
/// searched by file name when a source does not exist.
#[derive(Debug, Clone, Default)]
pub struct Sources {
    pub overrides: BTreeMap<String, PathBuf>,
    pub fallback_dirs: Vec<PathBuf>,
}

impl Sources {
    pub fn resolve(&self, ss: &SystemStructure, comp: &str) -> Result<PathBuf> {
        if let Some(p) = self.overrides.get(comp) {
            return Ok(p.clone());
        }
        let c = ss
            .component(comp)
            .ok_or_else(|| anyhow!("{}: no component '{comp}'", ss.path.display()))?;
        let p = ss.source_path(c);
        if p.is_file() {
            return Ok(p);
        }
        if let Some(fname) = Path::new(&c.source).file_name() {
            for d in &self.fallback_dirs {
                let q = d.join(fname);
                if q.is_file() {
                    return Ok(q);
                }
            }
        }
        Ok(p)
    }
}

impl System {
    /// Load every component's FMU, check the connections against the FMUs and resolve
    /// them. `monitor` lists extra (component, variable) pairs to read after each step.
    pub fn build(
        structure: SystemStructure,
        sources: &Sources,
        monitor: &[(&str, &str)],
        logging_on: bool,
    ) -> Result<System> {
        Self::build_checked(structure, sources, monitor, logging_on, &|_, _| Ok(()))
    }

    /// [`Self::build`] with a check of each FMU right after it is loaded (before any
    /// wiring), e.g. a contract check.
    pub fn build_checked(
        structure: SystemStructure,
        sources: &Sources,
        monitor: &[(&str, &str)],
        logging_on: bool,
        precheck: &dyn Fn(&str, &Fmu) -> Result<()>,
    ) -> Result<System> {
        for name in sources.overrides.keys() {
            if structure.component(name).is_none() {
                bail!(
                    "{}: the system has no component '{name}' to replace (components: {})",
                    structure.path.display(),
                    structure
                        .components
                        .iter()
                        .map(|c| c.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
        }
        let dangling = structure.dangling_parameters();
        if !dangling.is_empty() {
            bail!(
                "{}: parameter(s) {} name no component of the system",
                structure.path.display(),
                dangling.join(", ")
            );
        }
        let mut comps = Vec::new();
        for c in &structure.components {
            let path = sources.resolve(&structure, &c.name)?;
            let fmu = Fmu::load(&path, &c.name, logging_on).with_context(|| {
                format!("component '{}' of {}", c.name, structure.path.display())
            })?;
            precheck(&c.name, &fmu)?;
            comps.push(fmu);
        }
        let idx = |name: &str| structure.components.iter().position(|c| c.name == name);

        // Declared connectors must exist in the FMU with a matching kind and type.
        for (ci, c) in structure.components.iter().enumerate() {
            let f = &comps[ci];
            for k in &c.connectors {
                let Some(v) = f.var(&k.name) else {
                    bail!(
                        "{}: component '{}' declares connector '{}', but {} has no such variable",
                        structure.path.display(),
                        c.name,
                        k.name,
                        f.file
                    );
                };
                if !kind_matches(k.kind, &v.causality) {
                    bail!(
                        "{}: connector {}.{} is declared {} but {} has it as {}",
                        structure.path.display(),
                        c.name,
                        k.name,
                        k.kind.as_str(),
                        f.file,
                        v.describe()
                    );
                }
                if let Some(t) = k.ty {
                    if !connector_matches(t, v.ty) {
                        bail!(
                            "{}: connector {}.{} is declared {} but {} has it as {}",
                            structure.path.display(),
                            c.name,
                            k.name,
                            t.as_str(),
                            f.file,
                            v.describe()
                        );
                    }
                }
            }
        }

        // Parameters.
        let mut params = Vec::new();
        for (ci, c) in structure.components.iter().enumerate() {
            let f = &comps[ci];
            let mut ps = Vec::new();
            for Parameter { name, value } in structure.parameters_for(&c.name) {
                let Some(v) = f.var(&name) else {
                    bail!(
                        "{}: parameter {}.{name} = {value}: {} has no variable '{name}'",
                        structure.path.display(),
                        c.name,
                        f.file
                    );
                };
                if !v.settable_in_instantiated() {
                    bail!(
                        "{}: parameter {}.{name}: {} has it as {} (variability {:?}), which cannot be set before initialization",
                        structure.path.display(),
                        c.name,
                        f.file,
                        v.describe(),
                        v.variability
                    );
                }
                ps.push((name, value));
            }
            params.push(ps);
        }

        // Connections.
        struct Conn {
            from: (usize, usize),
            to: (usize, usize),
        }
        let mut conns = Vec::new();
        for conn in &structure.connections {
            let (Some(se), Some(ee)) = (&conn.start.element, &conn.end.element) else {
                // Connections to/from the system's own connectors carry no data here.
                continue;
            };
            let ends = |el: &String, conn_name: &str| -> Result<(usize, usize)> {
                let ci = idx(el).ok_or_else(|| anyhow!("no component '{el}'"))?;
                let f = &comps[ci];
                let vi = f
                    .vars
                    .iter()
                    .position(|v| v.name == conn_name)
                    .ok_or_else(|| {
                        anyhow!(
                            "{}: connection {} -> {}: {el} ({}) has no variable '{conn_name}'",
                            structure.path.display(),
                            conn.start,
                            conn.end,
                            f.file
                        )
                    })?;
                Ok((ci, vi))
            };
            let from = ends(se, &conn.start.connector)?;
            let to = ends(ee, &conn.end.connector)?;
            let fv = &comps[from.0].vars[from.1];
            let tv = &comps[to.0].vars[to.1];
            if fv.causality != Causality::Output {
                bail!(
                    "{}: connection {} -> {}: the start {} is {} in {}, expected an output",
                    structure.path.display(),
                    conn.start,
                    conn.end,
                    conn.start,
                    fv.describe(),
                    comps[from.0].file
                );
            }
            if tv.causality != Causality::Input {
                bail!(
                    "{}: connection {} -> {}: the end {} is {} in {}, expected an input",
                    structure.path.display(),
                    conn.start,
                    conn.end,
                    conn.end,
                    tv.describe(),
                    comps[to.0].file
                );
            }
            if fv.ty.storage() != tv.ty.storage() || fv.ty == VarType::String {
                bail!(
                    "{}: connection {} -> {}: type mismatch ({} {} to {} {})",
                    structure.path.display(),
                    conn.start,
                    conn.end,
                    conn.start,
                    fv.ty.as_str(),
                    conn.end,
                    tv.ty.as_str()
                );
            }
            conns.push(Conn { from, to });
        }

        // Which variables each component reads into the store.
        let n = comps.len();
        let mut reads: Vec<Vec<usize>> = vec![Vec::new(); n];
        for c in &conns {
            if !reads[c.from.0].contains(&c.from.1) {
                reads[c.from.0].push(c.from.1);
            }
        }
        for (cname, vname) in monitor {
            let ci = idx(cname)
                .ok_or_else(|| anyhow!("{}: no component '{cname}'", structure.path.display()))?;
            let vi = comps[ci]
                .vars
                .iter()
                .position(|v| v.name == *vname)
                .ok_or_else(|| {
                    anyhow!("{} ({}) has no variable '{vname}'", cname, comps[ci].file)
                })?;
            if comps[ci].vars[vi].ty == VarType::String {
                bail!("{cname}.{vname} is a String variable and cannot be recorded");
            }
            if !reads[ci].contains(&vi) {
                reads[ci].push(vi);
            }
        }

        let mut plans: Vec<Plan> = (0..n).map(|_| Plan::default()).collect();
        let (mut nr, mut ni, mut nb) = (0usize, 0usize, 0usize);
        let mut slot_of: BTreeMap<(usize, usize), Slot> = BTreeMap::new();
        for ci in 0..n {
            let p = &mut plans[ci];
            p.out_r_off = nr;
            p.out_i_off = ni;
            p.out_b_off = nb;
            for &vi in &reads[ci] {
                let v = &comps[ci].vars[vi];
                let slot = match v.ty.storage() {
                    VarType::Real => {
                        p.out_r_vrs.push(v.vr);
                        nr += 1;
                        Slot::Real(nr - 1)
                    }
                    VarType::Integer => {
                        p.out_i_vrs.push(v.vr);
                        ni += 1;
                        Slot::Integer(ni - 1)
                    }
                    VarType::Boolean => {
                        p.out_b_vrs.push(v.vr);
                        nb += 1;
                        Slot::Boolean(nb - 1)
                    }
                    _ => unreachable!(),
                };
                slot_of.insert((ci, vi), slot);
                p.read.push((v.name.clone(), slot));
            }
        }
        for c in &conns {
            let src = slot_of[&c.from];
            let v = &comps[c.to.0].vars[c.to.1];
            let p = &mut plans[c.to.0];
            p.sources.push((v.name.clone(), src));
            match src {
                Slot::Real(s) => {
                    p.in_r_vrs.push(v.vr);
                    p.in_r_src.push(s);
                    p.in_r_buf.push(0.0);
                }
                Slot::Integer(s) => {
                    p.in_i_vrs.push(v.vr);
                    p.in_i_src.push(s);
                    p.in_i_buf.push(0);
                }
                Slot::Boolean(s) => {
                    p.in_b_vrs.push(v.vr);
                    p.in_b_src.push(s);
                    p.in_b_buf.push(0);
                }
            }
        }
        Ok(System {
            structure,
            comps,
            params,
            real: vec![0.0; nr],
            int: vec![0; ni],
            boolean: vec![0; nb],
            plans,
        })
    }

    pub fn index(&self, comp: &str) -> Option<usize> {
        self.structure
            .components
            .iter()
            .position(|c| c.name == comp)
    }

    /// The store slot of a variable that is read (connected output or monitored).
    pub fn slot(&self, comp: usize, var: &str) -> Option<Slot> {
        self.plans[comp]
            .read
            .iter()
            .find(|(n, _)| n == var)
            .map(|(_, s)| *s)
    }

    /// The store slot feeding a connected input.
    pub fn source_slot(&self, comp: usize, input: &str) -> Option<Slot> {
        self.plans[comp]
            .sources
            .iter()
            .find(|(n, _)| n == input)
            .map(|(_, s)| *s)
    }

    /// Set every store value to zero.
    pub fn zero_store(&mut self) {
        self.real.iter_mut().for_each(|x| *x = 0.0);
        self.int.iter_mut().for_each(|x| *x = 0);
        self.boolean.iter_mut().for_each(|x| *x = 0);
    }

    /// Every (component, variable, slot) read into the store, in store order.
    pub fn read_slots(&self) -> Vec<(String, String, Slot)> {
        let mut out = Vec::new();
        for (ci, p) in self.plans.iter().enumerate() {
            for (n, s) in &p.read {
                out.push((self.structure.components[ci].name.clone(), n.clone(), *s));
            }
        }
        out
    }

    #[inline]
    pub fn value(&self, s: Slot) -> f64 {
        match s {
            Slot::Real(i) => self.real[i],
            Slot::Integer(i) => self.int[i] as f64,
            Slot::Boolean(i) => self.boolean[i] as f64,
        }
    }

    /// Apply the system's parameters plus `extra` values to component `c` (before
    /// initialization).
    pub fn apply_parameters(&mut self, c: usize, extra: &[(&str, Value)], t: f64) -> Result<()> {
        let params = self.params[c].clone();
        for (n, v) in &params {
            self.comps[c]
                .set_value(n, v, t)
                .with_context(|| format!("setting parameter {}.{n}", self.comps[c].name))?;
        }
        for (n, v) in extra {
            self.comps[c]
                .set_value(n, v, t)
                .with_context(|| format!("setting {}.{n}", self.comps[c].name))?;
        }
        Ok(())
    }

    /// Initialize component `c`: parameters and `extra`, fmi2SetupExperiment(t0),
    /// Enter/ExitInitializationMode, then read its outputs.
    pub fn initialize(&mut self, c: usize, t0: f64, extra: &[(&str, Value)]) -> Result<()> {
        self.comps[c].setup_experiment(None, t0, None)?;
        self.apply_parameters(c, extra, t0)?;
        self.comps[c].enter_initialization_mode(t0)?;
        self.comps[c].exit_initialization_mode(t0)?;
        self.read_outputs(c, t0)?;
        Ok(())
    }

    /// fmi2Reset then [`Self::initialize`].
    pub fn reinitialize(&mut self, c: usize, t0: f64, extra: &[(&str, Value)]) -> Result<()> {
        self.comps[c].reset(t0)?;
        self.initialize(c, t0, extra)
    }

    /// Copy the connected inputs of `c` from the store into its buffers.
    #[inline]
    pub fn gather(&mut self, c: usize) {
        let p = &mut self.plans[c];
        for (b, &s) in p.in_r_buf.iter_mut().zip(&p.in_r_src) {
            *b = self.real[s];
        }
        for (b, &s) in p.in_i_buf.iter_mut().zip(&p.in_i_src) {
            *b = self.int[s];
        }
        for (b, &s) in p.in_b_buf.iter_mut().zip(&p.in_b_src) {
            *b = self.boolean[s];
        }
    }

    /// fmi2Set* the gathered inputs of `c`.
    #[inline]
    pub fn set_inputs(&mut self, c: usize, t: f64) -> Result<(), FmuCallError> {
        let p = &self.plans[c];
        let f = &mut self.comps[c];
        if !p.in_r_vrs.is_empty() {
            f.set_real(&p.in_r_vrs, &p.in_r_buf, t)?;
        }
        if !p.in_i_vrs.is_empty() {
            f.set_integer(&p.in_i_vrs, &p.in_i_buf, t)?;
        }
        if !p.in_b_vrs.is_empty() {
            f.set_boolean(&p.in_b_vrs, &p.in_b_buf, t)?;
        }
        Ok(())
    }

    /// fmi2Get* everything `c` contributes to the store.
    #[inline]
    pub fn read_outputs(&mut self, c: usize, t: f64) -> Result<(), FmuCallError> {
        let p = &self.plans[c];
        let f = &mut self.comps[c];
        if !p.out_r_vrs.is_empty() {
            let n = p.out_r_vrs.len();
            f.get_real(
                &p.out_r_vrs,
                &mut self.real[p.out_r_off..p.out_r_off + n],
                t,
            )?;
        }
        if !p.out_i_vrs.is_empty() {
            let n = p.out_i_vrs.len();
            f.get_integer(&p.out_i_vrs, &mut self.int[p.out_i_off..p.out_i_off + n], t)?;
        }
        if !p.out_b_vrs.is_empty() {
            let n = p.out_b_vrs.len();
            f.get_boolean(
                &p.out_b_vrs,
                &mut self.boolean[p.out_b_off..p.out_b_off + n],
                t,
            )?;
        }
        Ok(())
    }

    /// One step of component `c` (Gauss-Seidel: inputs from the current store).
    #[inline]
    pub fn step(&mut self, c: usize, t: f64, h: f64) -> Result<(), FmuCallError> {
        self.gather(c);
        self.set_inputs(c, t)?;
        self.comps[c].do_step(t, h)?;
        self.read_outputs(c, t + h)
    }

    /// One step of `c` with inputs gathered earlier (Jacobi).
    #[inline]
    pub fn step_gathered(&mut self, c: usize, t: f64, h: f64) -> Result<(), FmuCallError> {
        self.set_inputs(c, t)?;
        self.comps[c].do_step(t, h)?;
        self.read_outputs(c, t + h)
    }

    /// Describe a variable for error messages.
    pub fn describe(&self, c: usize, var: &str) -> String {
        match self.comps[c].var(var) {
            Some(v) => format!("{}.{var} ({})", self.comps[c].name, v.describe()),
            None => format!("{}.{var} (missing)", self.comps[c].name),
        }
    }
}

/// One expected variable of a contract.
pub struct Expect {
    pub name: &'static str,
    pub causality: Causality,
    pub ty: VarType,
}

const fn ex(name: &'static str, causality: Causality, ty: VarType) -> Expect {
    Expect {
        name,
        causality,
        ty,
    }
}

/// The ArmPlant contract (DESIGN.md, "The interface contract").
pub fn plant_contract() -> Vec<Expect> {
    use Causality::*;
    use VarType::*;
    vec![
        ex("ep_shoulder", Input, Real),
        ex("ep_elbow", Input, Real),
        ex("shoulder", Output, Real),
        ex("elbow", Output, Real),
        ex("shoulder_velocity", Output, Real),
        ex("elbow_velocity", Output, Real),
        ex("gaze_pan", Output, Real),
        ex("gaze_tilt", Output, Real),
        ex("fingertip_x", Output, Real),
        ex("fingertip_y", Output, Real),
        ex("fingertip_z", Output, Real),
        ex("handle_contact", Output, Boolean),
        ex("cup_contact", Output, Boolean),
        ex("reward", Output, Real),
        ex("shoulder_start", Parameter, Real),
        ex("elbow_start", Parameter, Real),
        ex("kp", Parameter, Real),
        ex("kd", Parameter, Real),
    ]
}

/// What the master needs of the learner.
pub fn learner_contract() -> Vec<Expect> {
    use Causality::*;
    use VarType::*;
    vec![
        ex("shoulder", Input, Real),
        ex("elbow", Input, Real),
        ex("gaze_pan", Input, Real),
        ex("gaze_tilt", Input, Real),
        ex("reward", Input, Real),
        ex("trial_start", Input, Boolean),
        ex("ability", Input, Real),
        ex("learning", Input, Boolean),
        ex("ep_shoulder", Output, Real),
        ex("ep_elbow", Output, Real),
        ex("ep_desired_shoulder", Output, Real),
        ex("ep_desired_elbow", Output, Real),
        ex("value", Output, Real),
        ex("surprise", Output, Real),
    ]
}

/// Every mismatch between an FMU and a contract, one line each.
pub fn contract_mismatches(f: &Fmu, contract: &[Expect]) -> Vec<String> {
    let mut out = Vec::new();
    for e in contract {
        match f.var(e.name) {
            None => out.push(format!(
                "missing variable '{}' ({} {})",
                e.name,
                causality_str(&e.causality),
                e.ty.as_str()
            )),
            Some(v) => {
                if v.causality != e.causality || v.ty != e.ty {
                    out.push(format!(
                        "'{}' is {}, expected {} {}",
                        e.name,
                        v.describe(),
                        causality_str(&e.causality),
                        e.ty.as_str()
                    ));
                }
            }
        }
    }
    out
}
