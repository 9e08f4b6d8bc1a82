//! `.ssp` archives through the crate's own API (reach's export-ssp tests reach them only
//! through the binary): recognising them, writing them deterministically, unpacking them,
//! and refusing what is not one. Also every connector kind of SSP 1.0 read back.

use std::io::Write;
use std::path::Path;

use ssp::archive::{is_archive, open, write};
use ssp::{Kind, SystemStructure, Value};

const SSD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="t">
  <ssd:System name="s">
    <ssd:Elements>
      <ssd:Component name="a" source="resources/a.fmu">
        <ssd:Connectors>
          <ssd:Connector name="i" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="o" kind="output"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="p" kind="parameter"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="c" kind="calculatedParameter"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="io" kind="inout"><ssc:Integer/></ssd:Connector>
          <ssd:Connector name="u" kind="unspecified"><ssc:Boolean/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding source="resources/a.ssv"/>
        </ssd:ParameterBindings>
      </ssd:Component>
    </ssd:Elements>
  </ssd:System>
</ssd:SystemStructureDescription>"#;

const SSV: &str = r#"<?xml version="1.0"?>
<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="a">
  <ssv:Parameters><ssv:Parameter name="p"><ssv:Real value="2.5"/></ssv:Parameter></ssv:Parameters>
</ssv:ParameterSet>"#;

#[test]
fn an_archive_is_named_by_its_extension_in_any_case() {
    for (p, want) in
        [("x.ssp", true), ("dir/X.SSP", true), ("a.Ssp", true), ("x.ssd", false), ("ssp", false), ("x.ssp.tmp", false)]
    {
        assert_eq!(is_archive(Path::new(p)), want, "{p}");
    }
}

fn write_example(dir: &Path, name: &str) -> std::path::PathBuf {
    let fmu = dir.join("a.fmu");
    std::fs::write(&fmu, b"PK not really an FMU, only bytes to carry").unwrap();
    let out = dir.join(name);
    write(&out, SSD, &[("resources/a.ssv".into(), SSV.into())], &[("resources/a.fmu".into(), fmu)]).unwrap();
    out
}

#[test]
fn written_archives_are_deterministic_and_leave_no_temporary_file() {
    let d = tempfile::tempdir().unwrap();
    let a = std::fs::read(write_example(d.path(), "one.ssp")).unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1100)); // another second of the clock
    let b = std::fs::read(write_example(d.path(), "two.ssp")).unwrap();
    assert_eq!(a, b);
    let names: Vec<String> =
        std::fs::read_dir(d.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(names.iter().all(|n| !n.ends_with(".tmp")), "{names:?}");
    // the entries: the ssd at the root, the text deflated, the FMU stored as it is
    let mut z = zip::ZipArchive::new(std::fs::File::open(d.path().join("one.ssp")).unwrap()).unwrap();
    let names: Vec<String> = (0..z.len()).map(|i| z.by_index(i).unwrap().name().to_owned()).collect();
    assert_eq!(names, ["SystemStructure.ssd", "resources/a.ssv", "resources/a.fmu"]);
    assert_eq!(z.by_name("resources/a.fmu").unwrap().compression(), zip::CompressionMethod::Stored);
    assert_eq!(z.by_name("resources/a.ssv").unwrap().compression(), zip::CompressionMethod::Deflated);
}

#[test]
fn an_opened_archive_reads_its_ssd_and_resources_from_the_unpacked_folder() {
    let d = tempfile::tempdir().unwrap();
    let ssp = write_example(d.path(), "x.ssp");
    let opened = open(&ssp).unwrap();
    let s = &opened.structure;
    assert!(s.path.ends_with("SystemStructure.ssd") && !s.path.starts_with(d.path()), "{}", s.path.display());
    let fmu = s.source_path(s.component("a").unwrap());
    assert_eq!(std::fs::read(&fmu).unwrap(), b"PK not really an FMU, only bytes to carry");
    assert_eq!(s.parameters_for("a"), vec![ssp::Parameter { name: "p".into(), value: Value::Real(2.5) }]);
    let unpacked = fmu.parent().unwrap().parent().unwrap().to_owned();
    drop(opened);
    assert!(!unpacked.exists(), "the unpacked folder outlives the system");
}

/// The example system as plain files in `dir`: its .ssd and its .ssv.
fn plain(dir: &Path) -> std::path::PathBuf {
    std::fs::create_dir_all(dir.join("resources")).unwrap();
    std::fs::write(dir.join("resources/a.ssv"), SSV).unwrap();
    let p = dir.join("SystemStructure.ssd");
    std::fs::write(&p, SSD).unwrap();
    p
}

#[test]
fn an_ssd_is_read_where_it_is() {
    let d = tempfile::tempdir().unwrap();
    let p = plain(d.path());
    let opened = open(&p).unwrap();
    assert_eq!(opened.structure.path, p);
}

#[test]
fn what_is_not_an_archive_is_refused_by_name() {
    let d = tempfile::tempdir().unwrap();
    let bad = d.path().join("bad.ssp");
    std::fs::write(&bad, "not a zip").unwrap();
    let e = open(&bad).unwrap_err().to_string();
    assert!(e.contains("bad.ssp") && e.contains("not a zip archive"), "{e}");
    let empty = d.path().join("empty.ssp");
    {
        let mut z = zip::ZipWriter::new(std::fs::File::create(&empty).unwrap());
        z.start_file("resources/a.ssv", zip::write::SimpleFileOptions::default()).unwrap();
        z.write_all(SSV.as_bytes()).unwrap();
        z.finish().unwrap();
    }
    let e = open(&empty).unwrap_err().to_string();
    assert!(e.contains("empty.ssp") && e.contains("no SystemStructure.ssd"), "{e}");
    let e = write(&d.path().join("no/such/dir/x.ssp"), SSD, &[], &[]).unwrap_err().to_string();
    assert!(e.contains("x.ssp"), "{e}");
}

#[test]
fn every_connector_kind_is_read_and_named_back() {
    let d = tempfile::tempdir().unwrap();
    let p = plain(d.path());
    let s = SystemStructure::read(&p).unwrap();
    let kinds: Vec<(String, Kind, &str)> =
        s.component("a").unwrap().connectors.iter().map(|c| (c.name.clone(), c.kind, c.kind.as_str())).collect();
    assert_eq!(
        kinds,
        [
            ("i".into(), Kind::Input, "input"),
            ("o".into(), Kind::Output, "output"),
            ("p".into(), Kind::Parameter, "parameter"),
            ("c".into(), Kind::CalculatedParameter, "calculatedParameter"),
            ("io".into(), Kind::InOut, "inout"),
            ("u".into(), Kind::Unspecified, "unspecified"),
        ]
    );
}
