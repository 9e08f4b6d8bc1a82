//! A system of FMUs wired from an SSP system structure.
//!
//! Connections are resolved once into value references and slots of a typed value
//! store; one master step of a component is then: gather its inputs from the store,
//! fmi2Set*, fmi2DoStep, fmi2Get* of its outputs into the store. No allocation, no
//! string lookup.

use anyhow::{anyhow, Context, Result};

use crate::fmu::{Fmu, FmuCallError};
use crate::store::Plan;
pub use crate::store::{Params, Slot, Sources};
use crate::wiring;
use ssp::{SystemStructure, Value};

/// A Real slot of the store, resolved once by name ([`System::real_slot`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RealSlot(usize);

/// A Boolean slot of the store, resolved once by name ([`System::bool_slot`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BoolSlot(usize);

/// The FMUs of a system, their resolved parameters and the value store. The store is
/// read and written through slots resolved once ([`System::real_slot`],
/// [`System::bool_slot`]); an FMU's own calls through [`System::fmu_mut`].
pub struct System {
    structure: SystemStructure,
    comps: Vec<Fmu>,
    params: Vec<Params>,
    real: Vec<f64>,
    int: Vec<i32>,
    boolean: Vec<i32>,
    plans: Vec<Plan>,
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
        wiring::check_structure(&structure, sources)?;
        let mut comps = Vec::new();
        for c in &structure.components {
            let path = sources.resolve(&structure, &c.name)?;
            let fmu = Fmu::load(&path, &c.name, logging_on)
                .with_context(|| format!("component '{}' of {}", c.name, structure.path.display()))?;
            precheck(&c.name, &fmu)?;
            comps.push(fmu);
        }
        wiring::check_connectors(&structure, &comps)?;
        let params = wiring::parameters(&structure, &comps)?;
        let conns = wiring::connections(&structure, &comps)?;
        let reads = wiring::reads(&structure, &comps, &conns, monitor)?;
        let (plans, sizes) = wiring::plans(&comps, &conns, &reads);
        Ok(System {
            structure,
            comps,
            params,
            real: vec![0.0; sizes.0],
            int: vec![0; sizes.1],
            boolean: vec![0; sizes.2],
            plans,
        })
    }

    /// The system structure the system was built from (after any overrides).
    pub fn structure(&self) -> &SystemStructure {
        &self.structure
    }

    /// The FMUs, in the order of the structure's components.
    pub fn fmus(&self) -> &[Fmu] {
        &self.comps
    }

    /// The FMU of component `c`.
    pub fn fmu(&self, c: usize) -> &Fmu {
        &self.comps[c]
    }

    /// The FMU of component `c`, for its own calls (states, values by reference).
    pub fn fmu_mut(&mut self, c: usize) -> &mut Fmu {
        &mut self.comps[c]
    }

    /// The parameters the structure binds for component `c`, resolved and checked
    /// against its FMU: (variable, value).
    pub fn params(&self, c: usize) -> &[(String, Value)] {
        &self.params[c]
    }

    /// A parameter of component `c`: the structure's binding, else the FMU's start value.
    pub fn parameter(&self, c: usize, name: &str) -> Option<Value> {
        match self.params[c].iter().find(|(n, _)| n == name) {
            Some((_, v)) => Some(v.clone()),
            None => self.comps[c].var(name).and_then(|v| v.start.clone()),
        }
    }

    /// The Real slot of a variable that is read (connected output or monitored).
    pub fn real_slot(&self, comp: usize, var: &str) -> Result<RealSlot> {
        match self.slot(comp, var) {
            Some(Slot::Real(i)) => Ok(RealSlot(i)),
            _ => Err(anyhow!("{} must be Real", self.describe(comp, var))),
        }
    }

    /// The Boolean slot of a variable that is read (connected output or monitored).
    pub fn bool_slot(&self, comp: usize, var: &str) -> Result<BoolSlot> {
        match self.slot(comp, var) {
            Some(Slot::Boolean(i)) => Ok(BoolSlot(i)),
            _ => Err(anyhow!("{} must be Boolean", self.describe(comp, var))),
        }
    }

    #[inline]
    pub fn real(&self, s: RealSlot) -> f64 {
        self.real[s.0]
    }

    /// Write a Real slot: the next step of a component whose input it feeds sees `x`.
    #[inline]
    pub fn set_real(&mut self, s: RealSlot, x: f64) {
        self.real[s.0] = x;
    }

    #[inline]
    pub fn boolean(&self, s: BoolSlot) -> bool {
        self.boolean[s.0] != 0
    }

    /// A slot's value as text: Real as Rust's shortest round trip, Integer and
    /// Boolean (0 or 1) as integers.
    pub(crate) fn fmt_slot(&self, s: Slot, out: &mut String) {
        use std::fmt::Write as _;
        let _ = match s {
            Slot::Real(i) => write!(out, "{:?}", self.real[i]),
            Slot::Integer(i) => write!(out, "{}", self.int[i]),
            Slot::Boolean(i) => write!(out, "{}", self.boolean[i]),
        };
    }

    pub fn index(&self, comp: &str) -> Option<usize> {
        self.structure.components.iter().position(|c| c.name == comp)
    }

    /// The store slot of a variable that is read (connected output or monitored).
    pub fn slot(&self, comp: usize, var: &str) -> Option<Slot> {
        self.plans[comp].read.iter().find(|(n, _)| n == var).map(|(_, s)| *s)
    }

    /// The store slot feeding a connected input.
    pub fn source_slot(&self, comp: usize, input: &str) -> Option<Slot> {
        self.plans[comp].sources.iter().find(|(n, _)| n == input).map(|(_, s)| *s)
    }

    /// Set every store value to zero.
    pub fn zero_store(&mut self) {
        self.real.iter_mut().for_each(|x| *x = 0.0);
        self.int.iter_mut().for_each(|x| *x = 0);
        self.boolean.iter_mut().for_each(|x| *x = 0);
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
            self.comps[c].set_value(n, v, t).with_context(|| format!("setting {}.{n}", self.comps[c].name))?;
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
            f.get_real(&p.out_r_vrs, &mut self.real[p.out_r_off..p.out_r_off + n], t)?;
        }
        if !p.out_i_vrs.is_empty() {
            let n = p.out_i_vrs.len();
            f.get_integer(&p.out_i_vrs, &mut self.int[p.out_i_off..p.out_i_off + n], t)?;
        }
        if !p.out_b_vrs.is_empty() {
            let n = p.out_b_vrs.len();
            f.get_boolean(&p.out_b_vrs, &mut self.boolean[p.out_b_off..p.out_b_off + n], t)?;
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
