//! SSP 1.0 parsing: the default system, inline and .ssv parameter bindings,
//! precedence, writing back, and errors that name the file and the problem.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use ssp::{ConnectorType, Kind, SystemStructure, Value};

/// The repository root: the ancestor of this crate holding `systems/`.
fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .find(|a| a.join("systems").is_dir())
        .expect("the repository root above the crate")
        .to_owned()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const HEAD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="t">"#;

fn err_of(dir: &Path, body: &str) -> String {
    let p = write(dir, "SystemStructure.ssd", &format!("{HEAD}{body}"));
    match SystemStructure::read(&p) {
        Ok(_) => panic!("expected an error for {body}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn default_system_parses() {
    let p = repo_root().join("systems/paper/SystemStructure.ssd");
    let ss = SystemStructure::read(&p).unwrap();
    assert_eq!(ss.system_name, "reach");
    let names: Vec<&str> = ss.components.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["learner", "plant"]);
    let plant = ss.component("plant").unwrap();
    assert!(plant.source.ends_with("target/fmu/ArmPlant.fmu"));
    assert!(ss.source_path(plant).ends_with("systems/paper/../../target/fmu/ArmPlant.fmu"));
    let hc = plant.connectors.iter().find(|c| c.name == "handle_contact").unwrap();
    assert_eq!(hc.kind, Kind::Output);
    assert_eq!(hc.ty, Some(ConnectorType::Boolean));
    // name-to-name connections both ways
    assert_eq!(ss.connections.len(), 7);
    for c in &ss.connections {
        assert_eq!(c.start.connector, c.end.connector);
    }
    // parameters from the .ssv
    let pp = ss.parameters_for("plant");
    assert_eq!(pp.iter().find(|p| p.name == "kp").unwrap().value, Value::Real(800.0));
    assert_eq!(pp.iter().find(|p| p.name == "kd").unwrap().value, Value::Real(40.0));
    let lp = ss.parameters_for("learner");
    let get = |n: &str| lp.iter().find(|p| p.name == n).unwrap().value.as_f64().unwrap();
    assert_eq!(get("eta"), 0.06);
    assert_eq!(get("gamma"), 0.99);
    assert_eq!(get("lambda"), 0.94);
    assert_eq!(get("sigma"), 0.05);
    assert_eq!(get("noise_max"), 10.0);
    assert_eq!(get("actor_weight_start"), 0.001);
    assert_eq!(get("critic_weight_start"), 0.0);
    assert!((get("shoulder_max") - std::f64::consts::PI).abs() < 1e-15);
    assert!((get("elbow_max") - 160f64.to_radians()).abs() < 1e-15);
    assert!(ss.dangling_parameters().is_empty());
}

#[test]
fn inline_bindings_ssv_and_precedence() {
    let d = tempfile::tempdir().unwrap();
    write(
        d.path(),
        "sys.ssv",
        r#"<?xml version="1.0"?>
<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="s">
  <ssv:Parameters>
    <ssv:Parameter name="a.k"><ssv:Real value="2.5"/></ssv:Parameter>
    <ssv:Parameter name="a.n"><ssv:Integer value="7"/></ssv:Parameter>
    <ssv:Parameter name="b.flag"><ssv:Boolean value="true"/></ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>"#,
    );
    let body = r#"
  <ssd:System name="s">
    <ssd:ParameterBindings>
      <ssd:ParameterBinding source="sys.ssv"/>
    </ssd:ParameterBindings>
    <ssd:Elements>
      <ssd:Component name="a" source="a.fmu">
        <ssd:Connectors>
          <ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="k" kind="parameter"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding prefix="a_">
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="inline">
                <ssv:Parameters>
                  <ssv:Parameter name="a_k"><ssv:Real value="1.0"/></ssv:Parameter>
                  <ssv:Parameter name="a_m"><ssv:String value="x &amp; y"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="b" source="sub/b.fmu">
        <ssd:Connectors>
          <ssd:Connector name="u" kind="input"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="2"/>
</ssd:SystemStructureDescription>"#;
    let p = write(d.path(), "SystemStructure.ssd", &format!("{HEAD}{body}"));
    let ss = SystemStructure::read(&p).unwrap();
    let a = ss.parameters_for("a");
    // the system's .ssv (higher level) overrides the component's inline value
    assert_eq!(a.iter().find(|p| p.name == "k").unwrap().value, Value::Real(2.5));
    assert_eq!(a.iter().find(|p| p.name == "n").unwrap().value, Value::Integer(7));
    assert_eq!(a.iter().find(|p| p.name == "m").unwrap().value, Value::String("x & y".into()));
    let b = ss.parameters_for("b");
    assert_eq!(b, vec![ssp::Parameter { name: "flag".into(), value: Value::Boolean(true) }]);
    assert_eq!(ss.source_path(ss.component("b").unwrap()), d.path().join("sub/b.fmu"));
    assert_eq!(ss.default_experiment.as_ref().unwrap().stop_time, Some(2.0));

    // Round trip through the writer (inline bindings kept).
    let xml = ss.to_xml(&BTreeMap::new(), ssp::Bindings::AsRead);
    let p2 = write(d.path(), "again.ssd", &xml);
    let ss2 = SystemStructure::read(&p2).unwrap();
    assert_eq!(ss2.components, ss.components);
    assert_eq!(ss2.connections, ss.connections);
    assert_eq!(ss2.parameters_for("a"), ss.parameters_for("a"));

    // One .ssv per component with the FMU's names, bound at component level (the form
    // libcosim and OMSimulator apply): the same effective parameters, no system binding.
    let mut src = BTreeMap::new();
    src.insert("a".to_owned(), "resources/a.fmu".to_owned());
    let mut files = BTreeMap::new();
    for (c, doc) in ss.component_parameter_sets() {
        write(d.path(), &format!("{c}.ssv"), &doc);
        files.insert(c.clone(), format!("{c}.ssv"));
    }
    let per = ss.to_xml(&src, ssp::Bindings::PerComponent(&files));
    let p3 = write(d.path(), "per.ssd", &per);
    let ss3 = SystemStructure::read(&p3).unwrap();
    assert_eq!(ss3.component("a").unwrap().source, "resources/a.fmu");
    assert!(ss3.system_bindings.is_empty());
    assert_eq!(ss3.component("a").unwrap().bindings.len(), 1);
    assert_eq!(ss3.component("a").unwrap().bindings[0].source.as_deref(), Some("a.ssv"));
    assert_eq!(ss3.parameters_for("a"), ss.parameters_for("a"));
    assert_eq!(ss3.parameters_for("b"), ss.parameters_for("b"));
    assert!(ss3.component("a").unwrap().bindings[0].parameters.iter().all(|p| !p.name.contains('.')));
}

#[test]
fn read_ssv_file() {
    let p = repo_root().join("systems/paper/plant.ssv");
    let ps = ssp::read_ssv(&p).unwrap();
    assert!(ps.iter().any(|p| p.name == "kp" && p.value == Value::Real(800.0)));
    let p = repo_root().join("systems/paper/learner.ssv");
    assert!(ssp::read_ssv(&p).unwrap().iter().any(|p| p.name == "eta" && p.value == Value::Real(0.06)));
}

#[test]
fn errors_name_the_file_and_the_problem() {
    let d = tempfile::tempdir().unwrap();
    let file = d.path().join("SystemStructure.ssd");
    let fname = file.display().to_string();

    let e = err_of(d.path(), "<ssd:System name=\"s\"><ssd:Elements></ssd:System>");
    assert!(e.contains(&fname) && e.contains("malformed XML"), "{e}");

    let e = err_of(
        d.path(),
        r#"<ssd:System name="s"><ssd:Elements>
        <ssd:Component name="a" source="a.fmu"/>
        </ssd:Elements><ssd:Connections>
        <ssd:Connection startElement="a" startConnector="y" endElement="zz" endConnector="u"/>
        </ssd:Connections></ssd:System></ssd:SystemStructureDescription>"#,
    );
    assert!(e.contains("a.y -> zz.u") && e.contains("'zz' is not a component"), "{e}");

    let e = err_of(
        d.path(),
        r#"<ssd:System name="s"><ssd:Elements>
        <ssd:Component name="a" source="a.fmu"><ssd:Connectors>
          <ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector></ssd:Connectors></ssd:Component>
        <ssd:Component name="b" source="b.fmu"/>
        </ssd:Elements><ssd:Connections>
        <ssd:Connection startElement="a" startConnector="nope" endElement="b" endConnector="u"/>
        </ssd:Connections></ssd:System></ssd:SystemStructureDescription>"#,
    );
    assert!(e.contains("a.nope -> b.u") && e.contains("declares no connector 'nope'"), "{e}");

    let e = err_of(
        d.path(),
        r#"<ssd:System name="s"><ssd:Elements>
        <ssd:Component name="a"/></ssd:Elements></ssd:System></ssd:SystemStructureDescription>"#,
    );
    assert!(e.contains("component 'a' has no source"), "{e}");

    let e = err_of(
        d.path(),
        r#"<ssd:System name="s"><ssd:ParameterBindings>
        <ssd:ParameterBinding source="missing.ssv"/></ssd:ParameterBindings>
        </ssd:System></ssd:SystemStructureDescription>"#,
    );
    assert!(e.contains("missing.ssv"), "{e}");

    let e = err_of(
        d.path(),
        r#"<ssd:System name="s"><ssd:Elements>
        <ssd:Component name="a" source="a.fmu"><ssd:Connectors>
          <ssd:Connector name="y" kind="sideways"/></ssd:Connectors></ssd:Component>
        </ssd:Elements></ssd:System></ssd:SystemStructureDescription>"#,
    );
    assert!(e.contains("unknown kind 'sideways'"), "{e}");

    // bad value in a .ssv: names the .ssv
    let ssv = write(
        d.path(),
        "bad.ssv",
        r#"<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="s"><ssv:Parameters>
        <ssv:Parameter name="a.k"><ssv:Real value="fast"/></ssv:Parameter></ssv:Parameters></ssv:ParameterSet>"#,
    );
    let e = ssp::read_ssv(&ssv).unwrap_err().to_string();
    assert!(e.contains("bad.ssv") && e.contains("'fast' is not a number"), "{e}");

    // wrong root
    let p = write(d.path(), "other.xml", "<fmiModelDescription fmiVersion=\"2.0\"/>");
    let e = SystemStructure::read(&p).unwrap_err().to_string();
    assert!(e.contains("not an SSP system structure"), "{e}");

    // missing file
    let e = SystemStructure::read(&d.path().join("nothing.ssd")).unwrap_err().to_string();
    assert!(e.contains("nothing.ssd"), "{e}");

    // two drivers for one input
    let e = err_of(
        d.path(),
        r#"<ssd:System name="s"><ssd:Elements>
        <ssd:Component name="a" source="a.fmu"/><ssd:Component name="b" source="b.fmu"/>
        </ssd:Elements><ssd:Connections>
        <ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u"/>
        <ssd:Connection startElement="a" startConnector="z" endElement="b" endConnector="u"/>
        </ssd:Connections></ssd:System></ssd:SystemStructureDescription>"#,
    );
    assert!(e.contains("driven by two connections"), "{e}");
}

/// A system with components `a` and `b` and a system-level binding for `a.k` and for a
/// component the system does not have.
fn two_components(dir: &Path) -> SystemStructure {
    let body = r#"
  <ssd:System name="s">
    <ssd:ParameterBindings>
      <ssd:ParameterBinding>
        <ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="sys">
            <ssv:Parameters>
              <ssv:Parameter name="a.k"><ssv:Real value="1.0"/></ssv:Parameter>
              <ssv:Parameter name="ghost.k"><ssv:Real value="3.0"/></ssv:Parameter>
              <ssv:Parameter name="ab.k"><ssv:Real value="4.0"/></ssv:Parameter>
            </ssv:Parameters>
          </ssv:ParameterSet>
        </ssd:ParameterValues>
      </ssd:ParameterBinding>
    </ssd:ParameterBindings>
    <ssd:Elements>
      <ssd:Component name="a" source="a.fmu"/>
      <ssd:Component name="b" source="b.fmu"/>
    </ssd:Elements>
  </ssd:System>
</ssd:SystemStructureDescription>"#;
    SystemStructure::read(&write(dir, "SystemStructure.ssd", &format!("{HEAD}{body}"))).unwrap()
}

#[test]
fn set_args_apply_in_order_after_the_bindings_and_name_what_is_wrong() {
    let d = tempfile::tempdir().unwrap();
    let mut ss = two_components(d.path());
    ss.apply_set_args(&["a.k=2.0".into(), "b.on=true".into(), "a.k=5.5".into()]).unwrap();
    assert_eq!(ss.parameters_for("a"), vec![ssp::Parameter { name: "k".into(), value: Value::Real(5.5) }]);
    assert_eq!(ss.parameters_for("b"), vec![ssp::Parameter { name: "on".into(), value: Value::Boolean(true) }]);
    let e = ss.apply_set_args(&["c.k=1".into()]).unwrap_err().to_string();
    assert!(e.contains("no component 'c'") && e.contains("a, b"), "{e}");
    let e = ss.apply_set_args(&["a.k".into()]).unwrap_err().to_string();
    assert!(e.contains("SystemStructure.ssd") && e.contains("a.k"), "{e}");
}

#[test]
fn system_bindings_for_missing_components_are_dangling() {
    let d = tempfile::tempdir().unwrap();
    let ss = two_components(d.path());
    // `ab.k` names no component either: `a` is only a prefix of it
    assert_eq!(ss.dangling_parameters(), ["ghost.k", "ab.k"]);
}

#[test]
fn boolean_values_are_true_false_1_or_0_and_nothing_else() {
    let d = tempfile::tempdir().unwrap();
    let ssv = |v: &str| {
        format!(
            r#"<?xml version="1.0"?>
<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="s">
  <ssv:Parameters><ssv:Parameter name="f"><ssv:Boolean value="{v}"/></ssv:Parameter></ssv:Parameters>
</ssv:ParameterSet>"#
        )
    };
    for (v, want) in [("true", true), ("1", true), (" true ", true), ("false", false), ("0", false)] {
        let p = write(d.path(), "b.ssv", &ssv(v));
        assert_eq!(ssp::read_ssv(&p).unwrap()[0].value, Value::Boolean(want), "{v:?}");
    }
    for v in ["yes", "TRUE", "2", ""] {
        let p = write(d.path(), "b.ssv", &ssv(v));
        let e = ssp::read_ssv(&p).unwrap_err().to_string();
        assert!(e.contains("b.ssv") && e.contains("is not a Boolean"), "{v:?}: {e}");
    }
}

#[test]
fn all_parameters_lists_every_effective_one_as_component_dot_variable() {
    let d = tempfile::tempdir().unwrap();
    let mut ss = two_components(d.path());
    ss.apply_set_args(&["b.on=true".into(), "a.k=2.5".into()]).unwrap();
    let flat: Vec<(String, Value)> = ss.all_parameters().into_iter().map(|p| (p.name, p.value)).collect();
    assert_eq!(flat, [("a.k".to_string(), Value::Real(2.5)), ("b.on".to_string(), Value::Boolean(true))]);
}

/// A one-component system whose `<ssd:System>` holds `system_extra` (before its Elements)
/// and whose component holds `component_extra`, with `connections`.
fn system_with(system_extra: &str, component_extra: &str, connections: &str) -> String {
    format!(
        r#"{HEAD}
  <ssd:System name="s">{system_extra}
    <ssd:Elements>
      <ssd:Component name="a" source="a.fmu">
        <ssd:Connectors>
          <ssd:Connector name="x" kind="input"><ssc:Real unit="m"/></ssd:Connector>
          <ssd:Connector name="n" kind="input"><ssc:Integer/></ssd:Connector>
          <ssd:Connector name="b" kind="output"><ssc:Boolean/></ssd:Connector>
          <ssd:Connector name="s" kind="output"><ssc:String/></ssd:Connector>
          <ssd:Connector name="e" kind="output"><ssc:Enumeration name="E"/></ssd:Connector>
          <ssd:Connector name="bin" kind="output"><ssc:Binary/></ssd:Connector>
          <ssd:Connector name="none" kind="output"/>
        </ssd:Connectors>{component_extra}
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>{connections}</ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>"#
    )
}

#[test]
fn connector_types_units_and_system_connectors() {
    let d = tempfile::tempdir().unwrap();
    let sys_conn = r#"
    <ssd:Connectors><ssd:Connector name="out" kind="output"><ssc:Real/></ssd:Connector></ssd:Connectors>"#;
    let conn = r#"<ssd:Connection startElement="a" startConnector="b" endConnector="out"/>"#;
    let p = write(d.path(), "SystemStructure.ssd", &system_with(sys_conn, "", conn));
    let ss = SystemStructure::read(&p).unwrap();
    let types: Vec<(&str, Option<ConnectorType>, Option<&str>)> =
        ss.component("a").unwrap().connectors.iter().map(|c| (c.name.as_str(), c.ty, c.unit.as_deref())).collect();
    assert_eq!(
        types,
        [
            ("x", Some(ConnectorType::Real), Some("m")),
            ("n", Some(ConnectorType::Integer), None),
            ("b", Some(ConnectorType::Boolean), None),
            ("s", Some(ConnectorType::String), None),
            ("e", Some(ConnectorType::Enumeration), None),
            ("bin", Some(ConnectorType::Binary), None),
            ("none", None, None),
        ]
    );
    assert_eq!(ss.connections.len(), 1);
    assert_eq!(ss.connections[0].end.element, None);
    // a connection to a system connector that does not exist
    let conn = r#"<ssd:Connection startElement="a" startConnector="b" endConnector="nope"/>"#;
    let p = write(d.path(), "SystemStructure.ssd", &system_with(sys_conn, "", conn));
    let e = SystemStructure::read(&p).unwrap_err().to_string();
    assert!(e.contains("the system has no connector 'nope'"), "{e}");
}

#[test]
fn unsupported_ssp_features_are_refused_by_name() {
    let d = tempfile::tempdir().unwrap();
    let read = |text: String| {
        SystemStructure::read(&write(d.path(), "SystemStructure.ssd", &text)).map(|_| ()).map_err(|e| e.to_string())
    };
    // the parameter-set binding type is the one SSP 1.0 defines; another is refused
    let binding = |t: &str| {
        format!(
            r#"<ssd:ParameterBindings><ssd:ParameterBinding type="{t}"><ssd:ParameterValues><ssv:ParameterSet version="1.0" name="p"><ssv:Parameters/></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>"#
        )
    };
    read(system_with("", &binding("application/x-ssp-parameter-set"), "")).unwrap();
    let e = read(system_with("", &binding("text/plain"), "")).unwrap_err();
    assert!(e.contains("ParameterBinding of unsupported type 'text/plain'"), "{e}");
    // SSP versions: 1.x is read, 2.0 refused
    read(system_with("", "", "").replace(r#"version="1.0" name="t""#, r#"version="1.0.1" name="t""#)).unwrap();
    let e =
        read(system_with("", "", "").replace(r#"version="1.0" name="t""#, r#"version="2.0" name="t""#)).unwrap_err();
    assert!(e.contains("unsupported SSP version '2.0'"), "{e}");
    // nested systems and signal dictionaries
    let nested = r#"<ssd:Elements><ssd:System name="inner"/></ssd:Elements>"#;
    let text = system_with("", "", "").replace("<ssd:Elements>", &nested.replace("</ssd:Elements>", ""));
    assert!(read(text).unwrap_err().contains("nested systems are not supported"));
    let dict = r#"<ssd:Elements><ssd:SignalDictionaryReference name="d" dictionary="x"/>"#;
    let text = system_with("", "", "").replace("<ssd:Elements>", dict);
    assert!(read(text).unwrap_err().contains("signal dictionaries are not supported"));
    // every transformation of a connection
    for t in [
        "LinearTransformation",
        "BooleanMappingTransformation",
        "IntegerMappingTransformation",
        "EnumerationMappingTransformation",
    ] {
        let conn = format!(
            r#"<ssd:Connection startElement="a" startConnector="b" endElement="a" endConnector="x"><ssc:{t}/></ssd:Connection>"#
        );
        let e = read(system_with("", "", &conn)).unwrap_err();
        assert!(e.contains("transformations are not supported"), "{t}: {e}");
    }
}

#[test]
fn values_name_their_type_convert_and_print() {
    assert_eq!(
        [Value::Real(1.5), Value::Integer(3), Value::Boolean(false), Value::String("s".into())].map(|v| (
            v.type_name(),
            v.as_f64(),
            v.to_string()
        )),
        [
            ("Real", Some(1.5), "1.5".to_string()),
            ("Integer", Some(3.0), "3".into()),
            ("Boolean", None, "false".into()),
            ("String", None, "s".into())
        ]
    );
    for (arg, want) in [
        ("a.b=false", Value::Boolean(false)),
        ("a.b=False", Value::Boolean(false)),
        ("a.b=True", Value::Boolean(true)),
        ("a.b=-2", Value::Integer(-2)),
        ("a.b=0.25", Value::Real(0.25)),
        ("a.b=x y", Value::String("x y".into())),
    ] {
        assert_eq!(ssp::parse_set(arg).unwrap().2, want, "{arg}");
    }
}

#[test]
fn a_document_with_two_root_elements_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let text = format!("{}\n<ssd:SystemStructureDescription/>", system_with("", "", ""));
    let e = SystemStructure::read(&write(d.path(), "SystemStructure.ssd", &text)).unwrap_err().to_string();
    assert!(e.contains("more than one root element"), "{e}");
}
