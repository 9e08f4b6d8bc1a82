//! What the layer writes about a model, checked against hand-written expectations: the
//! whole FMI 2.0 `modelDescription.xml` of the toy model, the unit table against a
//! dimensional analysis of the unit names, the table checks of `ModelInfo::check`, the
//! documentation page and the number format of the XML.

use fmi_export_layer::description::fmt_f64;
use fmi_export_layer::variables::{unit, UNITS};
use fmi_export_layer::{Causality, FmiVersion, Kind, ModelInfo, Variable};
use std::collections::BTreeMap;

mod common;
use common::*;

/// The FMI 2.0 description of the toy model, written by hand from the standard (section
/// 2.2: attribute names and their order as the layer writes them, `initial` and
/// `variability` as the causality requires, ModelStructure indices 1-based). `GUID` and
/// `TOOL` are filled in: the GUID is a hash (tested for what enters it below).
const LAG_FMI2: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Lag" guid="GUID" description="y&apos; = (u - y) / tau" version="1" generationTool="TOOL" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Lag" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Calls that return Error or Fatal (always reported)"/>
    <Category name="logStatusWarning" description="Calls that return Warning"/>
    <Category name="logCalls" description="Every FMI function call and its status"/>
    <Category name="logEvents" description="Model events (contacts, trial starts)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1.0" stepSize="0.01"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="u" valueReference="0" description="input" causality="input" variability="continuous">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="y" valueReference="1" description="output" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="tau" valueReference="2" description="time constant" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="-10.0" max="10.0" start="0.5"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="flag" valueReference="3" description="y &gt; 0.5" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="n" valueReference="4" description="an integer" causality="parameter" variability="fixed" initial="exact">
      <Integer start="3"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="panic_at" valueReference="5" description="the model panics after this time" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="1000000000.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2"/>
      <Unknown index="4"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2"/>
      <Unknown index="4"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"#;

#[test]
fn the_fmi2_description_of_the_toy_model_is_the_hand_written_one() {
    let info = table();
    let tool = format!("fmi-export-layer {}", env!("CARGO_PKG_VERSION"));
    let want = LAG_FMI2.replace("GUID", &info.guid()).replace("TOOL", &tool);
    let got = info.model_description_xml();
    for (k, (g, w)) in got.lines().zip(want.lines()).enumerate() {
        assert_eq!(g, w, "line {}", k + 1);
    }
    assert_eq!(got, want);
}

/// SI exponents (kg, m, s, rad) of a unit name such as `N.m.s/rad`, derived from the
/// definitions N = kg.m/s2 and Hz = 1/s: an oracle independent of the layer's table.
fn dimension(name: &str) -> [i32; 4] {
    let base = |f: &str| -> [i32; 4] {
        match f {
            "kg" => [1, 0, 0, 0],
            "m" => [0, 1, 0, 0],
            "s" => [0, 0, 1, 0],
            "rad" => [0, 0, 0, 1],
            "N" => [1, 1, -2, 0],
            "Hz" => [0, 0, -1, 0],
            other => panic!("no definition of `{other}`"),
        }
    };
    let mut d = [0; 4];
    let (num, den) = name.split_once('/').unwrap_or((name, ""));
    for (part, sign) in [(num, 1), (den, -1)] {
        for f in part.split('.').filter(|f| !f.is_empty()) {
            for (x, e) in d.iter_mut().zip(base(f)) {
                *x += sign * e;
            }
        }
    }
    d
}

/// A table with one Real parameter in every unit the layer declares.
fn every_unit() -> ModelInfo {
    ModelInfo {
        model_identifier: "Units",
        description: "one variable per unit",
        version: "1",
        variables: UNITS.iter().map(|u| Variable::real_parameter(u.0, 1.0, Some(u.0), "a quantity")).collect(),
        default_stop_time: 1.0,
        default_step_size: 0.01,
        documentation: "",
    }
}

#[test]
fn every_declared_unit_has_the_exponents_of_its_name() {
    assert_eq!(UNITS.len(), 9);
    for u in UNITS {
        assert_eq!(u.1, dimension(u.0), "base units of `{}`", u.0);
        assert_eq!(unit(u.0), Some(u), "lookup of `{}`", u.0);
    }
    assert_eq!(unit("furlong"), None);
    // Angles are displayed in degrees: 180 / pi degrees per radian.
    let deg = 180.0 / std::f64::consts::PI;
    assert_eq!(unit("rad").unwrap().2, Some(("deg", deg)));
    assert_eq!(unit("rad/s").unwrap().2, Some(("deg/s", deg)));
    assert!(UNITS.iter().filter(|u| !u.0.starts_with("rad")).all(|u| u.2.is_none()));

    // The XML says the same: every used unit once, its non-zero exponents, the display unit.
    let info = every_unit();
    info.check().unwrap();
    for (version, xml) in [(2, info.model_description_xml()), (3, info.model_description_xml_fmi3())] {
        let units = elements(&xml, "Unit");
        let bases = elements(&xml, "BaseUnit");
        assert_eq!(
            units.iter().map(|u| u["name"].as_str()).collect::<Vec<_>>(),
            UNITS.iter().map(|u| u.0).collect::<Vec<_>>(),
            "FMI {version}"
        );
        for (u, b) in UNITS.iter().zip(&bases) {
            let want: BTreeMap<String, String> = ["kg", "m", "s", "rad"]
                .iter()
                .zip(dimension(u.0))
                .filter(|(_, e)| *e != 0)
                .map(|(k, e)| (k.to_string(), e.to_string()))
                .collect();
            assert_eq!(b, &want, "FMI {version}: BaseUnit of `{}`", u.0);
        }
        let display = elements(&xml, "DisplayUnit");
        assert_eq!(display.len(), 2, "FMI {version}");
        for d in &display {
            assert_eq!(d["factor"].parse::<f64>().unwrap(), deg);
        }
        assert_eq!(display[0]["name"], "deg");
        assert_eq!(display[1]["name"], "deg/s");
        // Variables in rad name their display unit.
        let ty = if version == 2 { "Real" } else { "Float64" };
        let rad = elements(&xml, ty).into_iter().find(|e| e.get("unit").map(String::as_str) == Some("rad")).unwrap();
        assert_eq!(rad["displayUnit"], "deg");
    }
}

#[test]
fn a_model_without_units_declares_none() {
    let mut info = every_unit();
    info.variables = vec![Variable::real_input("x", 0.0, None, "dimensionless")];
    let xml = info.model_description_xml();
    assert!(!xml.contains("UnitDefinitions"), "{xml}");
    // FMI 3.0 always declares `s` for `time`.
    let xml3 = info.model_description_xml_fmi3();
    assert_eq!(elements(&xml3, "Unit").len(), 1);
    assert_eq!(elements(&xml3, "BaseUnit")[0]["s"], "1");
}

#[test]
fn the_table_checks_name_what_is_wrong() {
    let with = |vars: Vec<Variable>| ModelInfo { variables: vars, ..every_unit() };
    table().check().unwrap();
    let cases: Vec<(Vec<Variable>, &str)> = vec![
        (
            vec![Variable::real_input("a", 0.0, None, ""), Variable::bool_input("a", false, "")],
            "variable `a` declared twice",
        ),
        (vec![Variable::real_parameter("a", 0.0, Some("furlong"), "")], "variable `a` uses undeclared unit `furlong`"),
        (vec![Variable::real_parameter("a", f64::NAN, Some("m"), "")], "variable `a` has a non-finite start value"),
        (
            vec![Variable::real_parameter("a", f64::INFINITY, Some("m"), "")],
            "variable `a` has a non-finite start value",
        ),
        (
            vec![Variable::real_parameter("a", 3.0, Some("m"), "").with_range(0.0, 2.0)],
            "variable `a`: start 3 outside [0, 2]",
        ),
        (
            vec![Variable::real_parameter("a", -1.0, Some("m"), "").with_range(0.0, 2.0)],
            "variable `a`: start -1 outside [0, 2]",
        ),
        (vec![Variable::real_output("a", Some("m"), "").with_range(2.0, 1.0)], "variable `a`: start 0 outside [2, 1]"),
        (
            vec![Variable::real_input("a", 0.5, Some("m"), "").with_range(f64::NAN, 1.0)],
            "variable `a`: start 0.5 outside [NaN, 1]",
        ),
    ];
    for (vars, want) in cases {
        assert_eq!(with(vars.clone()).check(), Err(want.to_string()), "{vars:?}");
    }
    // What is allowed: the range's ends, an empty range for a calculated output (its start
    // is not written, so it is not checked), a dimensionless Real.
    let fine = vec![
        Variable::real_parameter("lo", 0.0, Some("m"), "").with_range(0.0, 2.0),
        Variable::real_parameter("hi", 2.0, Some("m"), "").with_range(0.0, 2.0),
        Variable::real_output("out", Some("m"), "").with_range(1.0, 2.0),
        Variable::real_input("x", 7.0, None, ""),
        Variable::int_parameter("k", -3, ""),
    ];
    assert_eq!(with(fine).check(), Ok(()));
}

#[test]
fn value_references_are_positions_in_the_table() {
    let info = table();
    assert_eq!(info.vr("u"), Some(U));
    assert_eq!(info.vr("tau"), Some(TAU));
    assert_eq!(info.vr("panic_at"), Some(PANIC_AT));
    assert_eq!(info.vr("nope"), None);
    assert_eq!(info.time_vr(), 6);
}

#[test]
fn the_guid_changes_with_the_interface_only() {
    let base = table().clone();
    let g = base.guid();
    assert!(g.len() == 38 && g.starts_with('{') && g.ends_with('}'), "{g}");
    // What does not enter it: descriptions, the documentation, the default experiment.
    let mut same = base.clone();
    same.description = "other";
    same.documentation = "other";
    same.default_stop_time = 7.0;
    same.variables[0].description = "other";
    assert_eq!(same.guid(), g);
    // What does: identifier, names, order, causality, type, unit, start.
    type Change = Box<dyn Fn(&mut ModelInfo)>;
    let changes: Vec<(&str, Change)> = vec![
        ("identifier", Box::new(|i| i.model_identifier = "Lag2")),
        ("name", Box::new(|i| i.variables[0].name = "v")),
        ("order", Box::new(|i| i.variables.swap(0, 2))),
        ("causality", Box::new(|i| i.variables[0].causality = Causality::Parameter)),
        ("type", Box::new(|i| i.variables[4].kind = Kind::Real { start: 3.0, unit: None })),
        ("unit", Box::new(|i| i.variables[2].kind = Kind::Real { start: 0.5, unit: Some("m") })),
        ("Real start", Box::new(|i| i.variables[2].kind = Kind::Real { start: 0.25, unit: Some("s") })),
        ("Integer start", Box::new(|i| i.variables[4].kind = Kind::Integer { start: 4 })),
        ("Boolean start", Box::new(|i| i.variables[3].kind = Kind::Boolean { start: true })),
        ("a new variable", Box::new(|i| i.variables.push(Variable::real_input("w", 0.0, None, "")))),
    ];
    let mut seen = vec![g.clone()];
    for (what, change) in changes {
        let mut i = base.clone();
        change(&mut i);
        let h = i.guid();
        assert!(!seen.contains(&h), "changing the {what} gave a GUID seen before");
        seen.push(h);
    }
}

#[test]
fn the_documentation_page_lists_the_table_in_each_version() {
    let mut info = table().clone();
    info.description = "a < b & c";
    info.documentation = "First <paragraph>.\n\nSecond & last.";
    let v2 = info.documentation_html(FmiVersion::V2);
    let v3 = info.documentation_html(FmiVersion::V3);
    for h in [&v2, &v3] {
        assert!(h.starts_with("<!DOCTYPE html>\n"), "{h}");
        assert!(h.contains("<h1>Lag</h1>"));
        assert!(h.contains("<p>a &lt; b &amp; c</p>"), "{h}");
        assert!(h.contains("<p>First &lt;paragraph&gt;.</p>\n<p>Second &amp; last.</p>\n"), "{h}");
        assert!(h.contains(&info.guid()));
        assert!(h.ends_with("</table>\n</body></html>\n"));
    }
    assert!(v2.contains(&format!("GUID {}, version 1, FMI 2.0 co-simulation.", info.guid())), "{v2}");
    assert!(v3.contains(&format!("instantiationToken {}, version 1, FMI 3.0 co-simulation.", info.guid())), "{v3}");
    // One row per variable: start values of parameters and inputs only, units, type names
    // of the version.
    assert!(v2.contains("<tr><td>2</td><td>tau</td><td>parameter</td><td>Real</td><td>0.5</td><td>s</td><td>time constant</td></tr>"), "{v2}");
    assert!(v3.contains("<tr><td>2</td><td>tau</td><td>parameter</td><td>Float64</td><td>0.5</td><td>s</td><td>time constant</td></tr>"), "{v3}");
    assert!(
        v2.contains("<tr><td>1</td><td>y</td><td>output</td><td>Real</td><td></td><td></td><td>output</td></tr>"),
        "{v2}"
    );
    assert!(
        v2.contains(
            "<tr><td>3</td><td>flag</td><td>output</td><td>Boolean</td><td></td><td></td><td>y &gt; 0.5</td></tr>"
        ),
        "{v2}"
    );
    assert!(
        v2.contains(
            "<tr><td>4</td><td>n</td><td>parameter</td><td>Integer</td><td>3</td><td></td><td>an integer</td></tr>"
        ),
        "{v2}"
    );
    assert!(
        v3.contains(
            "<tr><td>4</td><td>n</td><td>parameter</td><td>Int32</td><td>3</td><td></td><td>an integer</td></tr>"
        ),
        "{v3}"
    );
    // FMI 3.0 adds `time` after the table; FMI 2.0 has no such variable.
    let time_row = "<tr><td>6</td><td>time</td><td>independent</td><td>Float64</td><td></td><td>s</td><td>Simulation time</td></tr>";
    assert!(v3.contains(time_row), "{v3}");
    assert!(!v2.contains("<td>time</td>"), "{v2}");
    assert_eq!(v2.matches("<tr>").count(), 1 + info.variables.len());
    assert_eq!(v3.matches("<tr>").count(), 2 + info.variables.len());
}

#[test]
fn numbers_are_written_as_the_shortest_round_trip_double() {
    let cases = [
        (0.0, "0.0"),
        (3.0, "3.0"),
        (-2.0, "-2.0"),
        (0.5, "0.5"),
        (0.01, "0.01"),
        (1e-7, "0.0000001"),
        (1e9, "1000000000.0"),
        (999_999_999_999_999.0, "999999999999999.0"),
        // From 1e15 on, integral values are written without the ".0" (Display's form).
        (1e15, "1000000000000000"),
        (1e300, &format!("{}", 1e300)),
        (57.295_779_513_082_32, "57.29577951308232"),
    ];
    for (x, want) in cases {
        let s = fmt_f64(x);
        assert_eq!(s, want, "{x:e}");
        assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "round trip of {x:e}");
    }
}

#[test]
fn an_integer_output_is_discrete_calculated_and_starts_at_zero() {
    let v = Variable::int_output("n", "a count");
    assert_eq!((v.causality, &v.kind, v.range), (Causality::Output, &Kind::Integer { start: 0 }, None));
    assert_eq!(v.variability().as_str(), "discrete");
    assert_eq!(v.initial(), Some("calculated"));
    assert!(!v.has_start());
    assert_eq!((v.name, v.description), ("n", "a count"));
}
