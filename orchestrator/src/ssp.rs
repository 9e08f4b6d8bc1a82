//! SSP 1.0 system files: `SystemStructure.ssd` (components, connectors, connections,
//! parameter bindings inline or from `.ssv` files) read with quick-xml, and written back
//! (for `.ssp` archives).
//!
//! Only the subset this project needs is modelled: one flat system of FMU components.
//! Unknown elements (geometry, annotations, signal dictionaries, ...) are skipped.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

/// Errors reading a system file. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum SspError {
    #[error("cannot read {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: malformed XML near byte {pos}: {msg}")]
    Xml {
        path: PathBuf,
        pos: u64,
        msg: String,
    },
    #[error("{path}: {msg}")]
    Invalid { path: PathBuf, msg: String },
}

/// A typed parameter or connector value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i64),
    Boolean(bool),
    String(String),
}

impl Value {
    pub fn type_name(&self) -> &'static str {
        match self {
            Value::Real(_) => "Real",
            Value::Integer(_) => "Integer",
            Value::Boolean(_) => "Boolean",
            Value::String(_) => "String",
        }
    }
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Real(v) => Some(*v),
            Value::Integer(v) => Some(*v as f64),
            _ => None,
        }
    }
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Real(v) => write!(f, "{v}"),
            Value::Integer(v) => write!(f, "{v}"),
            Value::Boolean(v) => write!(f, "{v}"),
            Value::String(v) => write!(f, "{v}"),
        }
    }
}

/// Connector kind (SSP 1.0 `kind` attribute).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Input,
    Output,
    Parameter,
    CalculatedParameter,
    InOut,
    Unspecified,
}

impl Kind {
    fn parse(s: &str) -> Option<Kind> {
        Some(match s {
            "input" => Kind::Input,
            "output" => Kind::Output,
            "parameter" => Kind::Parameter,
            "calculatedParameter" => Kind::CalculatedParameter,
            "inout" => Kind::InOut,
            "unspecified" => Kind::Unspecified,
            _ => return None,
        })
    }
    pub fn as_str(&self) -> &'static str {
        match self {
            Kind::Input => "input",
            Kind::Output => "output",
            Kind::Parameter => "parameter",
            Kind::CalculatedParameter => "calculatedParameter",
            Kind::InOut => "inout",
            Kind::Unspecified => "unspecified",
        }
    }
}

/// Connector type (`ssc:Real` etc.).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConnectorType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
    Binary,
}

impl ConnectorType {
    pub fn as_str(&self) -> &'static str {
        match self {
            ConnectorType::Real => "Real",
            ConnectorType::Integer => "Integer",
            ConnectorType::Boolean => "Boolean",
            ConnectorType::String => "String",
            ConnectorType::Enumeration => "Enumeration",
            ConnectorType::Binary => "Binary",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Connector {
    pub name: String,
    pub kind: Kind,
    /// `None` when the connector declares no type element.
    pub ty: Option<ConnectorType>,
    pub unit: Option<String>,
}

/// A `--set COMPONENT.NAME=VALUE` argument: (component, variable, value). The value is
/// typed by its spelling: `true`/`false` Boolean, an integer literal Integer, any other
/// number Real, anything else String; the FMU's variable type then decides (an Integer
/// or integral Real sets an Integer variable, an Integer sets a Real, 0/1 a Boolean).
pub fn parse_set(arg: &str) -> Result<(String, String, Value), String> {
    let bad = |why: &str| {
        format!("--set {arg}: {why} (expected COMPONENT.NAME=VALUE, e.g. learner.eta=0.05)")
    };
    let (lhs, rhs) = arg.split_once('=').ok_or_else(|| bad("no '='"))?;
    let (component, name) = lhs
        .trim()
        .split_once('.')
        .ok_or_else(|| bad("no '.' between component and variable"))?;
    if component.is_empty() || name.is_empty() {
        return Err(bad("empty component or variable name"));
    }
    let v = rhs.trim();
    let value = match v {
        "true" | "True" => Value::Boolean(true),
        "false" | "False" => Value::Boolean(false),
        _ => {
            if let Ok(i) = v.parse::<i64>() {
                Value::Integer(i)
            } else if let Ok(x) = v.parse::<f64>() {
                if !x.is_finite() {
                    return Err(bad("the value is not finite"));
                }
                Value::Real(x)
            } else if v.is_empty() {
                return Err(bad("empty value"));
            } else {
                Value::String(rhs.to_owned())
            }
        }
    };
    Ok((component.to_owned(), name.to_owned(), value))
}

/// One parameter of a parameter set.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    pub name: String,
    pub value: Value,
}

/// A `ssd:ParameterBinding`: either inline values or a `.ssv` file, with an optional prefix.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterBinding {
    /// The `source` attribute as written (relative to the .ssd), if any.
    pub source: Option<String>,
    pub prefix: String,
    /// The parameters after loading the source (or the inline `ParameterValues`).
    pub parameters: Vec<Parameter>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    pub name: String,
    /// The `source` attribute (an FMU, relative to the .ssd's folder).
    pub source: String,
    pub component_type: String,
    pub connectors: Vec<Connector>,
    pub bindings: Vec<ParameterBinding>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Endpoint {
    /// `None`: a connector of the system itself.
    pub element: Option<String>,
    pub connector: String,
}

impl std::fmt::Display for Endpoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.element {
            Some(e) => write!(f, "{e}.{}", self.connector),
            None => write!(f, "{}", self.connector),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Connection {
    pub start: Endpoint,
    pub end: Endpoint,
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
}

/// A parsed SystemStructure.ssd (one flat system).
#[derive(Debug, Clone, PartialEq)]
pub struct SystemStructure {
    /// The file it was read from (for messages) and the folder sources are relative to.
    pub path: PathBuf,
    pub name: String,
    pub system_name: String,
    pub system_connectors: Vec<Connector>,
    pub system_bindings: Vec<ParameterBinding>,
    pub components: Vec<Component>,
    pub connections: Vec<Connection>,
    pub default_experiment: Option<DefaultExperiment>,
}

fn attrs(path: &Path, e: &BytesStart) -> Result<BTreeMap<String, String>, SspError> {
    let mut map = BTreeMap::new();
    for a in e.attributes() {
        let a = a.map_err(|err| SspError::Xml {
            path: path.to_owned(),
            pos: 0,
            msg: err.to_string(),
        })?;
        let key = String::from_utf8_lossy(a.key.local_name().as_ref()).into_owned();
        let val = a
            .unescape_value()
            .map_err(|err| SspError::Xml {
                path: path.to_owned(),
                pos: 0,
                msg: err.to_string(),
            })?
            .into_owned();
        map.insert(key, val);
    }
    Ok(map)
}

fn invalid(path: &Path, msg: impl Into<String>) -> SspError {
    SspError::Invalid {
        path: path.to_owned(),
        msg: msg.into(),
    }
}

/// A tiny owned XML tree: easier to validate than a streaming state machine.
#[derive(Debug, Clone)]
struct Node {
    name: String,
    attrs: BTreeMap<String, String>,
    children: Vec<Node>,
}

impl Node {
    fn child(&self, name: &str) -> Option<&Node> {
        self.children.iter().find(|c| c.name == name)
    }
    fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Node> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }
    fn attr(&self, name: &str) -> Option<&str> {
        self.attrs.get(name).map(|s| s.as_str())
    }
}

fn parse_tree(path: &Path, text: &str) -> Result<Node, SspError> {
    let mut reader = Reader::from_str(text);
    let mut stack: Vec<Node> = Vec::new();
    let mut root: Option<Node> = None;
    loop {
        let pos = reader.buffer_position();
        let ev = reader.read_event().map_err(|e| SspError::Xml {
            path: path.to_owned(),
            pos,
            msg: e.to_string(),
        })?;
        match ev {
            Event::Start(e) => {
                let name = String::from_utf8_lossy(e.local_name().as_ref()).into_owned();
                stack.push(Node {
                    name,
                    attrs: attrs(path, &e)?,
                    children: Vec::new(),
                });
            }
            Event::Empty(e) => {
                let name = String::from_utf8_lossy(e.local_name().as_ref()).into_owned();
                let node = Node {
                    name,
                    attrs: attrs(path, &e)?,
                    children: Vec::new(),
                };
                match stack.last_mut() {
                    Some(parent) => parent.children.push(node),
                    None => {
                        if root.is_some() {
                            return Err(invalid(path, "more than one root element"));
                        }
                        root = Some(node)
                    }
                }
            }
            Event::End(_) => {
                let node = stack.pop().ok_or_else(|| SspError::Xml {
                    path: path.to_owned(),
                    pos,
                    msg: "unexpected closing tag".into(),
                })?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(node),
                    None => {
                        if root.is_some() {
                            return Err(invalid(path, "more than one root element"));
                        }
                        root = Some(node)
                    }
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if !stack.is_empty() {
        return Err(SspError::Xml {
            path: path.to_owned(),
            pos: text.len() as u64,
            msg: format!(
                "unexpected end of file inside <{}>",
                stack.last().unwrap().name
            ),
        });
    }
    root.ok_or_else(|| invalid(path, "empty document"))
}

fn read_text(path: &Path) -> Result<String, SspError> {
    std::fs::read_to_string(path).map_err(|source| SspError::Io {
        path: path.to_owned(),
        source,
    })
}

fn parse_f64(path: &Path, what: &str, s: &str) -> Result<f64, SspError> {
    s.trim()
        .parse::<f64>()
        .map_err(|_| invalid(path, format!("{what}: '{s}' is not a number")))
}

fn parse_bool(path: &Path, what: &str, s: &str) -> Result<bool, SspError> {
    match s.trim() {
        "true" | "1" => Ok(true),
        "false" | "0" => Ok(false),
        _ => Err(invalid(path, format!("{what}: '{s}' is not a Boolean"))),
    }
}

/// Parse the `ssv:Parameters` content of a `ParameterSet` node.
fn parse_parameter_set(path: &Path, set: &Node) -> Result<Vec<Parameter>, SspError> {
    if set.name != "ParameterSet" {
        return Err(invalid(
            path,
            format!("expected <ssv:ParameterSet>, found <{}>", set.name),
        ));
    }
    let mut out = Vec::new();
    let Some(params) = set.child("Parameters") else {
        return Ok(out);
    };
    for p in params.children_named("Parameter") {
        let name = p
            .attr("name")
            .ok_or_else(|| invalid(path, "<ssv:Parameter> without a name"))?
            .to_owned();
        let what = format!("parameter '{name}'");
        let v = p
            .children
            .iter()
            .find(|c| {
                matches!(
                    c.name.as_str(),
                    "Real" | "Integer" | "Boolean" | "String" | "Enumeration"
                )
            })
            .ok_or_else(|| invalid(path, format!("{what} has no value element")))?;
        let raw = v
            .attr("value")
            .ok_or_else(|| invalid(path, format!("{what}: <ssv:{}> without value", v.name)))?;
        let value = match v.name.as_str() {
            "Real" => Value::Real(parse_f64(path, &what, raw)?),
            "Integer" | "Enumeration" => Value::Integer(
                raw.trim()
                    .parse::<i64>()
                    .map_err(|_| invalid(path, format!("{what}: '{raw}' is not an integer")))?,
            ),
            "Boolean" => Value::Boolean(parse_bool(path, &what, raw)?),
            _ => Value::String(raw.to_owned()),
        };
        out.push(Parameter { name, value });
    }
    Ok(out)
}

/// Read a `.ssv` parameter-values file.
pub fn read_ssv(path: &Path) -> Result<Vec<Parameter>, SspError> {
    let text = read_text(path)?;
    parse_ssv(path, &text)
}

/// Parse the text of a `.ssv` parameter-values file (`path` is only used in messages).
pub fn parse_ssv(path: &Path, text: &str) -> Result<Vec<Parameter>, SspError> {
    let root = parse_tree(path, text)?;
    parse_parameter_set(path, &root)
}

fn parse_connectors(path: &Path, node: Option<&Node>) -> Result<Vec<Connector>, SspError> {
    let mut out = Vec::new();
    let Some(node) = node else { return Ok(out) };
    for c in node.children_named("Connector") {
        let name = c
            .attr("name")
            .ok_or_else(|| invalid(path, "<ssd:Connector> without a name"))?
            .to_owned();
        let kind_s = c
            .attr("kind")
            .ok_or_else(|| invalid(path, format!("connector '{name}' has no kind")))?;
        let kind = Kind::parse(kind_s)
            .ok_or_else(|| invalid(path, format!("connector '{name}': unknown kind '{kind_s}'")))?;
        let mut ty = None;
        let mut unit = None;
        for t in &c.children {
            let tt = match t.name.as_str() {
                "Real" => ConnectorType::Real,
                "Integer" => ConnectorType::Integer,
                "Boolean" => ConnectorType::Boolean,
                "String" => ConnectorType::String,
                "Enumeration" => ConnectorType::Enumeration,
                "Binary" => ConnectorType::Binary,
                _ => continue,
            };
            ty = Some(tt);
            unit = t.attr("unit").map(|s| s.to_owned());
        }
        out.push(Connector {
            name,
            kind,
            ty,
            unit,
        });
    }
    Ok(out)
}

fn parse_bindings(
    path: &Path,
    base: &Path,
    node: Option<&Node>,
) -> Result<Vec<ParameterBinding>, SspError> {
    let mut out = Vec::new();
    let Some(node) = node else { return Ok(out) };
    for b in node.children_named("ParameterBinding") {
        if let Some(t) = b.attr("type") {
            if t != "application/x-ssp-parameter-set" {
                return Err(invalid(
                    path,
                    format!("ParameterBinding of unsupported type '{t}'"),
                ));
            }
        }
        let prefix = b.attr("prefix").unwrap_or("").to_owned();
        let source = b.attr("source").map(|s| s.to_owned());
        let parameters = match (&source, b.child("ParameterValues")) {
            (Some(src), None) => {
                let p = resolve_uri(base, src);
                read_ssv(&p)?
            }
            (None, Some(values)) => match values.children.first() {
                Some(set) => parse_parameter_set(path, set)?,
                None => Vec::new(),
            },
            (Some(_), Some(_)) => {
                return Err(invalid(
                    path,
                    "ParameterBinding has both a source and inline ParameterValues",
                ))
            }
            (None, None) => {
                return Err(invalid(
                    path,
                    "ParameterBinding has neither a source nor inline ParameterValues",
                ))
            }
        };
        if b.child("ParameterMapping").is_some() {
            return Err(invalid(path, "ParameterMapping is not supported"));
        }
        out.push(ParameterBinding {
            source,
            prefix,
            parameters,
        });
    }
    Ok(out)
}

/// Resolve a relative URI (or `file:` URI) against a folder.
pub fn resolve_uri(base: &Path, uri: &str) -> PathBuf {
    let s = uri.strip_prefix("file://").unwrap_or(uri);
    let s = s.strip_prefix("file:").unwrap_or(s);
    let p = Path::new(s);
    if p.is_absolute() {
        p.to_owned()
    } else {
        base.join(p)
    }
}

impl SystemStructure {
    /// Read a `SystemStructure.ssd` (and the `.ssv` files it references).
    pub fn read(path: &Path) -> Result<SystemStructure, SspError> {
        let text = read_text(path)?;
        Self::parse(path, &text)
    }

    /// Parse .ssd text; `path` names the file in messages and is the base for sources.
    pub fn parse(path: &Path, text: &str) -> Result<SystemStructure, SspError> {
        let base = path.parent().unwrap_or(Path::new(".")).to_owned();
        let root = parse_tree(path, text)?;
        if root.name != "SystemStructureDescription" {
            return Err(invalid(
                path,
                format!(
                    "not an SSP system structure: root element is <{}>, expected <ssd:SystemStructureDescription>",
                    root.name
                ),
            ));
        }
        match root.attr("version") {
            Some(v) if v.starts_with("1.") => {}
            Some(v) => {
                return Err(invalid(
                    path,
                    format!("unsupported SSP version '{v}' (need 1.0)"),
                ))
            }
            None => return Err(invalid(path, "missing version attribute")),
        }
        let name = root.attr("name").unwrap_or("").to_owned();
        let system = root
            .child("System")
            .ok_or_else(|| invalid(path, "no <ssd:System> element"))?;
        let system_name = system.attr("name").unwrap_or("").to_owned();
        let system_connectors = parse_connectors(path, system.child("Connectors"))?;
        let system_bindings = parse_bindings(path, &base, system.child("ParameterBindings"))?;
        let mut components = Vec::new();
        if let Some(elements) = system.child("Elements") {
            for e in &elements.children {
                match e.name.as_str() {
                    "Component" => {
                        let cname = e
                            .attr("name")
                            .ok_or_else(|| invalid(path, "<ssd:Component> without a name"))?
                            .to_owned();
                        let source = e
                            .attr("source")
                            .ok_or_else(|| {
                                invalid(path, format!("component '{cname}' has no source"))
                            })?
                            .to_owned();
                        let component_type = e
                            .attr("type")
                            .unwrap_or("application/x-fmu-sharedlibrary")
                            .to_owned();
                        if component_type != "application/x-fmu-sharedlibrary" {
                            return Err(invalid(
                                path,
                                format!(
                                    "component '{cname}': type '{component_type}' is not supported (only FMUs)"
                                ),
                            ));
                        }
                        if components.iter().any(|c: &Component| c.name == cname) {
                            return Err(invalid(
                                path,
                                format!("two components are named '{cname}'"),
                            ));
                        }
                        let connectors = parse_connectors(path, e.child("Connectors"))?;
                        let bindings = parse_bindings(path, &base, e.child("ParameterBindings"))?;
                        components.push(Component {
                            name: cname,
                            source,
                            component_type,
                            connectors,
                            bindings,
                        });
                    }
                    "System" => {
                        return Err(invalid(path, "nested systems are not supported"));
                    }
                    "SignalDictionaryReference" => {
                        return Err(invalid(path, "signal dictionaries are not supported"));
                    }
                    _ => {}
                }
            }
        }
        let mut connections = Vec::new();
        if let Some(conns) = system.child("Connections") {
            for c in conns.children_named("Connection") {
                let get = |a: &str| {
                    c.attr(a)
                        .map(|s| s.to_owned())
                        .ok_or_else(|| invalid(path, format!("<ssd:Connection> without {a}")))
                };
                let start = Endpoint {
                    element: c.attr("startElement").map(|s| s.to_owned()),
                    connector: get("startConnector")?,
                };
                let end = Endpoint {
                    element: c.attr("endElement").map(|s| s.to_owned()),
                    connector: get("endConnector")?,
                };
                if c.child("LinearTransformation").is_some()
                    || c.child("BooleanMappingTransformation").is_some()
                    || c.child("IntegerMappingTransformation").is_some()
                    || c.child("EnumerationMappingTransformation").is_some()
                {
                    return Err(invalid(
                        path,
                        format!("connection {start} -> {end}: transformations are not supported"),
                    ));
                }
                connections.push(Connection { start, end });
            }
        }
        let default_experiment = match root.child("DefaultExperiment") {
            Some(d) => Some(DefaultExperiment {
                start_time: d
                    .attr("startTime")
                    .map(|s| parse_f64(path, "DefaultExperiment startTime", s))
                    .transpose()?,
                stop_time: d
                    .attr("stopTime")
                    .map(|s| parse_f64(path, "DefaultExperiment stopTime", s))
                    .transpose()?,
            }),
            None => None,
        };
        let ss = SystemStructure {
            path: path.to_owned(),
            name,
            system_name,
            system_connectors,
            system_bindings,
            components,
            connections,
            default_experiment,
        };
        ss.check()?;
        Ok(ss)
    }

    /// Structural checks that need no FMU: connection ends exist and are declared.
    fn check(&self) -> Result<(), SspError> {
        for conn in &self.connections {
            for (end, which) in [(&conn.start, "start"), (&conn.end, "end")] {
                match &end.element {
                    Some(el) => {
                        let Some(c) = self.component(el) else {
                            return Err(invalid(
                                &self.path,
                                format!(
                                    "connection {} -> {}: {which} element '{el}' is not a component of the system",
                                    conn.start, conn.end
                                ),
                            ));
                        };
                        if !c.connectors.is_empty()
                            && !c.connectors.iter().any(|k| k.name == end.connector)
                        {
                            return Err(invalid(
                                &self.path,
                                format!(
                                    "connection {} -> {}: component '{el}' declares no connector '{}'",
                                    conn.start, conn.end, end.connector
                                ),
                            ));
                        }
                    }
                    None => {
                        if !self
                            .system_connectors
                            .iter()
                            .any(|k| k.name == end.connector)
                        {
                            return Err(invalid(
                                &self.path,
                                format!(
                                    "connection {} -> {}: the system has no connector '{}'",
                                    conn.start, conn.end, end.connector
                                ),
                            ));
                        }
                    }
                }
            }
        }
        // one driver per input
        for (i, a) in self.connections.iter().enumerate() {
            for b in &self.connections[i + 1..] {
                if a.end == b.end {
                    return Err(invalid(
                        &self.path,
                        format!(
                            "input {} is driven by two connections ({} and {})",
                            a.end, a.start, b.start
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    pub fn component(&self, name: &str) -> Option<&Component> {
        self.components.iter().find(|c| c.name == name)
    }

    pub fn component_mut(&mut self, name: &str) -> Option<&mut Component> {
        self.components.iter_mut().find(|c| c.name == name)
    }

    /// Folder that relative sources are resolved against.
    pub fn base_dir(&self) -> PathBuf {
        self.path.parent().unwrap_or(Path::new(".")).to_owned()
    }

    /// The FMU file of a component.
    pub fn source_path(&self, component: &Component) -> PathBuf {
        resolve_uri(&self.base_dir(), &component.source)
    }

    /// The effective parameters of one component, in application order.
    ///
    /// Precedence (later wins): the component's own bindings in document order, then
    /// the system's bindings in document order (SSP: bindings at a higher level override
    /// those at a lower level). In a system binding a parameter named
    /// `<prefix><component>.<variable>` applies to that component.
    pub fn parameters_for(&self, component: &str) -> Vec<Parameter> {
        let mut map: Vec<Parameter> = Vec::new();
        let mut put = |name: &str, value: &Value| {
            if let Some(p) = map.iter_mut().find(|p| p.name == name) {
                p.value = value.clone();
            } else {
                map.push(Parameter {
                    name: name.to_owned(),
                    value: value.clone(),
                });
            }
        };
        if let Some(c) = self.component(component) {
            for b in &c.bindings {
                for p in &b.parameters {
                    let n = p.name.strip_prefix(b.prefix.as_str()).unwrap_or(&p.name);
                    put(n, &p.value);
                }
            }
        }
        let dotted = format!("{component}.");
        for b in &self.system_bindings {
            for p in &b.parameters {
                let n = p.name.strip_prefix(b.prefix.as_str()).unwrap_or(&p.name);
                if let Some(v) = n.strip_prefix(&dotted) {
                    put(v, &p.value);
                }
            }
        }
        map
    }

    /// Apply `--set COMPONENT.NAME=VALUE` arguments in order (see [`parse_set`] and
    /// [`SystemStructure::set_parameter`]).
    pub fn apply_set_args(&mut self, args: &[String]) -> Result<(), SspError> {
        for arg in args {
            let (component, name, value) = parse_set(arg).map_err(|m| invalid(&self.path, m))?;
            self.set_parameter(&component, &name, value)?;
        }
        Ok(())
    }

    /// Override one parameter from the command line (`--set component.name=value`): a
    /// system-level binding appended after every other, so it takes precedence over the
    /// component's and the system's own bindings. The component must exist; whether its
    /// FMU has the variable is checked when the system is built.
    pub fn set_parameter(
        &mut self,
        component: &str,
        name: &str,
        value: Value,
    ) -> Result<(), SspError> {
        if self.component(component).is_none() {
            let names: Vec<&str> = self.components.iter().map(|c| c.name.as_str()).collect();
            return Err(invalid(
                &self.path,
                format!("--set {component}.{name}: the system has no component '{component}' (it has: {})", names.join(", ")),
            ));
        }
        self.system_bindings.push(ParameterBinding {
            source: None,
            prefix: String::new(),
            parameters: vec![Parameter {
                name: format!("{component}.{name}"),
                value,
            }],
        });
        Ok(())
    }

    /// Parameters of system bindings that name no component of the system.
    pub fn dangling_parameters(&self) -> Vec<String> {
        let mut out = Vec::new();
        for b in &self.system_bindings {
            for p in &b.parameters {
                let n = p.name.strip_prefix(b.prefix.as_str()).unwrap_or(&p.name);
                let known = self
                    .components
                    .iter()
                    .any(|c| n.starts_with(&format!("{}.", c.name)));
                if !known {
                    out.push(p.name.clone());
                }
            }
        }
        out
    }

    /// Write the .ssd as SSP 1.0 XML. `sources` maps component names to the `source`
    /// to write (for .ssp archives); `ssv_source` replaces every system-level binding by
    /// one reference to that .ssv (holding [`Self::all_parameters`]).
    pub fn to_xml(&self, sources: &BTreeMap<String, String>, ssv_source: Option<&str>) -> String {
        let mut s = String::new();
        s.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
        let _ = writeln!(
            s,
            "<ssd:SystemStructureDescription xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" version=\"1.0\" name=\"{}\">",
            esc(&self.name)
        );
        let _ = writeln!(s, "  <ssd:System name=\"{}\">", esc(&self.system_name));
        write_connectors(&mut s, "    ", &self.system_connectors);
        if let Some(src) = ssv_source {
            let _ = writeln!(s, "    <ssd:ParameterBindings>");
            let _ = writeln!(s, "      <ssd:ParameterBinding source=\"{}\"/>", esc(src));
            let _ = writeln!(s, "    </ssd:ParameterBindings>");
        } else {
            write_bindings(&mut s, "    ", &self.system_bindings);
        }
        let _ = writeln!(s, "    <ssd:Elements>");
        for c in &self.components {
            let src = sources.get(&c.name).unwrap_or(&c.source);
            let _ = writeln!(
                s,
                "      <ssd:Component name=\"{}\" type=\"{}\" source=\"{}\">",
                esc(&c.name),
                esc(&c.component_type),
                esc(src)
            );
            write_connectors(&mut s, "        ", &c.connectors);
            if ssv_source.is_none() {
                write_bindings(&mut s, "        ", &c.bindings);
            }
            let _ = writeln!(s, "      </ssd:Component>");
        }
        let _ = writeln!(s, "    </ssd:Elements>");
        if !self.connections.is_empty() {
            let _ = writeln!(s, "    <ssd:Connections>");
            for c in &self.connections {
                let mut line = String::from("      <ssd:Connection");
                if let Some(e) = &c.start.element {
                    let _ = write!(line, " startElement=\"{}\"", esc(e));
                }
                let _ = write!(line, " startConnector=\"{}\"", esc(&c.start.connector));
                if let Some(e) = &c.end.element {
                    let _ = write!(line, " endElement=\"{}\"", esc(e));
                }
                let _ = write!(line, " endConnector=\"{}\"/>", esc(&c.end.connector));
                s.push_str(&line);
                s.push('\n');
            }
            let _ = writeln!(s, "    </ssd:Connections>");
        }
        let _ = writeln!(s, "  </ssd:System>");
        if let Some(d) = &self.default_experiment {
            let mut line = String::from("  <ssd:DefaultExperiment");
            if let Some(t) = d.start_time {
                let _ = write!(line, " startTime=\"{t}\"");
            }
            if let Some(t) = d.stop_time {
                let _ = write!(line, " stopTime=\"{t}\"");
            }
            line.push_str("/>\n");
            s.push_str(&line);
        }
        s.push_str("</ssd:SystemStructureDescription>\n");
        s
    }

    /// Every effective parameter as `component.variable` (for one flat .ssv).
    pub fn all_parameters(&self) -> Vec<Parameter> {
        let mut out = Vec::new();
        for c in &self.components {
            for p in self.parameters_for(&c.name) {
                out.push(Parameter {
                    name: format!("{}.{}", c.name, p.name),
                    value: p.value,
                });
            }
        }
        out
    }
}

fn esc(s: &str) -> String {
    quick_xml::escape::escape(s).into_owned()
}

fn write_connectors(s: &mut String, indent: &str, conns: &[Connector]) {
    if conns.is_empty() {
        return;
    }
    let _ = writeln!(s, "{indent}<ssd:Connectors>");
    for c in conns {
        match c.ty {
            Some(t) => {
                let unit = match &c.unit {
                    Some(u) => format!(" unit=\"{}\"", esc(u)),
                    None => String::new(),
                };
                let _ = writeln!(
                    s,
                    "{indent}  <ssd:Connector name=\"{}\" kind=\"{}\"><ssc:{}{unit}/></ssd:Connector>",
                    esc(&c.name),
                    c.kind.as_str(),
                    t.as_str()
                );
            }
            None => {
                let _ = writeln!(
                    s,
                    "{indent}  <ssd:Connector name=\"{}\" kind=\"{}\"/>",
                    esc(&c.name),
                    c.kind.as_str()
                );
            }
        }
    }
    let _ = writeln!(s, "{indent}</ssd:Connectors>");
}

fn write_bindings(s: &mut String, indent: &str, bindings: &[ParameterBinding]) {
    if bindings.is_empty() {
        return;
    }
    let _ = writeln!(s, "{indent}<ssd:ParameterBindings>");
    for b in bindings {
        let prefix = if b.prefix.is_empty() {
            String::new()
        } else {
            format!(" prefix=\"{}\"", esc(&b.prefix))
        };
        match &b.source {
            Some(src) => {
                let _ = writeln!(
                    s,
                    "{indent}  <ssd:ParameterBinding source=\"{}\"{prefix}/>",
                    esc(src)
                );
            }
            None => {
                let _ = writeln!(s, "{indent}  <ssd:ParameterBinding{prefix}>");
                let _ = writeln!(s, "{indent}    <ssd:ParameterValues>");
                s.push_str(&ssv_body(
                    &format!("{indent}      "),
                    "inline",
                    &b.parameters,
                ));
                let _ = writeln!(s, "{indent}    </ssd:ParameterValues>");
                let _ = writeln!(s, "{indent}  </ssd:ParameterBinding>");
            }
        }
    }
    let _ = writeln!(s, "{indent}</ssd:ParameterBindings>");
}

fn ssv_body(indent: &str, name: &str, params: &[Parameter]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{indent}<ssv:ParameterSet xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" version=\"1.0\" name=\"{}\">",
        esc(name)
    );
    let _ = writeln!(s, "{indent}  <ssv:Parameters>");
    for p in params {
        let (tag, v) = match &p.value {
            Value::Real(v) => ("Real", format!("{v:?}")),
            Value::Integer(v) => ("Integer", v.to_string()),
            Value::Boolean(v) => ("Boolean", v.to_string()),
            Value::String(v) => ("String", esc(v)),
        };
        let _ = writeln!(
            s,
            "{indent}    <ssv:Parameter name=\"{}\"><ssv:{tag} value=\"{v}\"/></ssv:Parameter>",
            esc(&p.name)
        );
    }
    let _ = writeln!(s, "{indent}  </ssv:Parameters>");
    let _ = writeln!(s, "{indent}</ssv:ParameterSet>");
    s
}

/// A complete .ssv document.
pub fn ssv_xml(name: &str, params: &[Parameter]) -> String {
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{}",
        ssv_body("", name, params)
    )
}

#[cfg(test)]
mod set_tests {
    use super::*;

    const SSD: &str = r#"<?xml version="1.0"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="t">
  <ssd:System name="s">
    <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
      <ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>
        <ssv:Parameter name="plant.kp"><ssv:Real value="800.0"/></ssv:Parameter>
        <ssv:Parameter name="plant.kd"><ssv:Real value="40.0"/></ssv:Parameter>
      </ssv:Parameters></ssv:ParameterSet>
    </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
    <ssd:Elements>
      <ssd:Component name="plant" source="p.fmu"/>
    </ssd:Elements>
  </ssd:System>
</ssd:SystemStructureDescription>"#;

    #[test]
    fn set_values_are_typed_by_their_spelling() {
        let p = |s: &str| parse_set(s).unwrap();
        assert_eq!(
            p("learner.eta=0.05"),
            ("learner".into(), "eta".into(), Value::Real(0.05))
        );
        assert_eq!(
            p("plant.finger_joints=4"),
            ("plant".into(), "finger_joints".into(), Value::Integer(4))
        );
        assert_eq!(
            p(" learner.dense_updates = true"),
            (
                "learner".into(),
                "dense_updates".into(),
                Value::Boolean(true)
            )
        );
        assert_eq!(
            p("plant.kp=-1e3"),
            ("plant".into(), "kp".into(), Value::Real(-1000.0))
        );
        assert_eq!(
            p("a.b=hello world"),
            ("a".into(), "b".into(), Value::String("hello world".into()))
        );
        // The variable name keeps its own dots (only the first separates the component).
        assert_eq!(p("a.b.c=1").1, "b.c");
        for (bad, why) in [
            ("learner.eta", "no '='"),
            ("eta=0.1", "no '.'"),
            (".eta=1", "empty component"),
            ("learner.=1", "empty component"),
            ("learner.eta=", "empty value"),
            ("learner.eta=inf", "not finite"),
            ("learner.eta=NaN", "not finite"),
        ] {
            let e = parse_set(bad).unwrap_err();
            assert!(e.contains(why) && e.contains(bad), "{bad}: {e}");
        }
    }

    #[test]
    fn set_parameter_overrides_the_systems_binding() {
        let mut ss = SystemStructure::parse(Path::new("t.ssd"), SSD).unwrap();
        let get = |ss: &SystemStructure, n: &str| {
            ss.parameters_for("plant")
                .into_iter()
                .find(|p| p.name == n)
                .map(|p| p.value)
        };
        assert_eq!(get(&ss, "kp"), Some(Value::Real(800.0)));
        ss.set_parameter("plant", "kp", Value::Real(100.0)).unwrap();
        ss.set_parameter("plant", "finger_joints", Value::Integer(0))
            .unwrap();
        assert_eq!(get(&ss, "kp"), Some(Value::Real(100.0)));
        assert_eq!(get(&ss, "kd"), Some(Value::Real(40.0)));
        assert_eq!(get(&ss, "finger_joints"), Some(Value::Integer(0)));
        // The last of two overrides of the same parameter wins.
        ss.set_parameter("plant", "kp", Value::Real(5.0)).unwrap();
        assert_eq!(get(&ss, "kp"), Some(Value::Real(5.0)));
        assert!(ss.dangling_parameters().is_empty());
        let e = ss
            .set_parameter("learner", "eta", Value::Real(0.1))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("no component 'learner'") && e.contains("it has: plant"),
            "{e}"
        );
    }
}
