//! Building a [`System`](crate::System): every check between the system structure and
//! the loaded FMUs (replaced components exist, parameters name real variables that can
//! be set, declared connectors match the FMU's variables, connections run from an output
//! to an input of the same type), then the plan of the value store.

use std::collections::BTreeMap;

use crate::var::Causality;
use anyhow::{anyhow, bail, Result};

use ssp::{ConnectorType, Kind, Parameter, SystemStructure};

use crate::fmu::Fmu;
use crate::store::{Params, Plan, Slot, Sources};
use crate::var::VarType;

/// Map an SSP connector type to the FMI storage type it must match.
pub(crate) fn connector_matches(ct: ConnectorType, vt: VarType) -> bool {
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

pub(crate) fn kind_matches(k: Kind, c: &Causality) -> bool {
    match k {
        Kind::Input => *c == Causality::Input,
        Kind::Output => *c == Causality::Output,
        Kind::Parameter => *c == Causality::Parameter,
        Kind::CalculatedParameter => *c == Causality::CalculatedParameter,
        Kind::InOut | Kind::Unspecified => true,
    }
}

/// Checks that need no FMU: `--plant`-style replacements name components of the system,
/// and system-level parameters name components.
pub(crate) fn check_structure(structure: &SystemStructure, sources: &Sources) -> Result<()> {
    for name in sources.overrides.keys() {
        if structure.component(name).is_none() {
            bail!(
                "{}: the system has no component '{name}' to replace (components: {})",
                structure.path.display(),
                structure.components.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", ")
            );
        }
    }
    let dangling = structure.dangling_parameters();
    if !dangling.is_empty() {
        bail!("{}: parameter(s) {} name no component of the system", structure.path.display(), dangling.join(", "));
    }
    Ok(())
}

/// Declared connectors must exist in the FMU with a matching kind and type.
pub(crate) fn check_connectors(structure: &SystemStructure, comps: &[Fmu]) -> Result<()> {
    for (c, f) in structure.components.iter().zip(comps) {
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
            let declared = if !kind_matches(k.kind, &v.causality) {
                Some(k.kind.as_str())
            } else {
                k.ty.filter(|t| !connector_matches(*t, v.ty)).map(|t| t.as_str())
            };
            if let Some(declared) = declared {
                bail!(
                    "{}: connector {}.{} is declared {declared} but {} has it as {}",
                    structure.path.display(),
                    c.name,
                    k.name,
                    f.file,
                    v.describe()
                );
            }
        }
    }
    Ok(())
}

/// The effective parameters of each component, checked against its FMU.
pub(crate) fn parameters(structure: &SystemStructure, comps: &[Fmu]) -> Result<Vec<Params>> {
    let mut params = Vec::new();
    for (c, f) in structure.components.iter().zip(comps) {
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
            v.check(&value)
                .map_err(|e| anyhow!("{}: parameter {}.{e} ({})", structure.path.display(), c.name, f.file))?;
            ps.push((name, value));
        }
        params.push(ps);
    }
    Ok(params)
}

/// A connection between two components: (component, variable index) at each end.
pub(crate) struct Conn {
    pub from: (usize, usize),
    pub to: (usize, usize),
}

fn index(structure: &SystemStructure, name: &str) -> Option<usize> {
    structure.components.iter().position(|c| c.name == name)
}

/// The connections between components, each from an output to an input of the same
/// storage type (connections to the system's own connectors carry no data here).
pub(crate) fn connections(structure: &SystemStructure, comps: &[Fmu]) -> Result<Vec<Conn>> {
    let mut conns = Vec::new();
    for conn in &structure.connections {
        let (Some(se), Some(ee)) = (&conn.start.element, &conn.end.element) else {
            continue;
        };
        let what = || format!("{}: connection {} -> {}", structure.path.display(), conn.start, conn.end);
        let ends = |el: &String, var: &str| -> Result<(usize, usize)> {
            let ci = index(structure, el).ok_or_else(|| anyhow!("no component '{el}'"))?;
            let f = &comps[ci];
            let vi = f
                .vars
                .iter()
                .position(|v| v.name == var)
                .ok_or_else(|| anyhow!("{}: {el} ({}) has no variable '{var}'", what(), f.file))?;
            Ok((ci, vi))
        };
        let from = ends(se, &conn.start.connector)?;
        let to = ends(ee, &conn.end.connector)?;
        let fv = &comps[from.0].vars[from.1];
        let tv = &comps[to.0].vars[to.1];
        for (end, v, file, want, label) in [
            (&conn.start, fv, &comps[from.0].file, Causality::Output, "start"),
            (&conn.end, tv, &comps[to.0].file, Causality::Input, "end"),
        ] {
            if v.causality != want {
                bail!(
                    "{}: the {label} {end} is {} in {file}, expected an {}",
                    what(),
                    v.describe(),
                    crate::var::causality_str(&want)
                );
            }
        }
        if fv.ty.storage() != tv.ty.storage() || matches!(fv.ty, VarType::String | VarType::Other(_)) {
            bail!("{}: type mismatch ({} {} to {} {})", what(), conn.start, fv.ty.as_str(), conn.end, tv.ty.as_str());
        }
        conns.push(Conn { from, to });
    }
    Ok(conns)
}

/// Which variables each component reads into the store: connected outputs, then the
/// monitored (component, variable) pairs.
pub(crate) fn reads(
    structure: &SystemStructure,
    comps: &[Fmu],
    conns: &[Conn],
    monitor: &[(&str, &str)],
) -> Result<Vec<Vec<usize>>> {
    let mut reads: Vec<Vec<usize>> = vec![Vec::new(); comps.len()];
    for c in conns {
        if !reads[c.from.0].contains(&c.from.1) {
            reads[c.from.0].push(c.from.1);
        }
    }
    for (cname, vname) in monitor {
        let ci =
            index(structure, cname).ok_or_else(|| anyhow!("{}: no component '{cname}'", structure.path.display()))?;
        let vi = comps[ci]
            .vars
            .iter()
            .position(|v| v.name == *vname)
            .ok_or_else(|| anyhow!("{} ({}) has no variable '{vname}'", cname, comps[ci].file))?;
        let ty = comps[ci].vars[vi].ty;
        if matches!(ty, VarType::String | VarType::Other(_)) {
            bail!("{cname}.{vname} is a {} variable and cannot be recorded", ty.as_str());
        }
        if !reads[ci].contains(&vi) {
            reads[ci].push(vi);
        }
    }
    Ok(reads)
}

/// The store's plan: each component's outputs in consecutive slots per type, and its
/// connected inputs' sources. Returns the plans and the store's (Real, Integer, Boolean)
/// sizes.
pub(crate) fn plans(comps: &[Fmu], conns: &[Conn], reads: &[Vec<usize>]) -> (Vec<Plan>, (usize, usize, usize)) {
    let n = comps.len();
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
                _ => unreachable!("String variables are refused by `reads` and `connections`"),
            };
            slot_of.insert((ci, vi), slot);
            p.read.push((v.name.clone(), slot));
        }
    }
    for c in conns {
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
    (plans, (nr, ni, nb))
}
