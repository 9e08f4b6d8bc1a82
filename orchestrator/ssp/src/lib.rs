//! SSP 1.0 system structures: `SystemStructure.ssd` (components, connectors,
//! connections, parameter bindings inline or from `.ssv` files) and `.ssp` archives,
//! read with quick-xml, checked, and written back.
//!
//! Only the subset a flat co-simulation of FMUs needs is modelled: one system of FMU
//! components, no nested systems, signal dictionaries, transformations or parameter
//! mappings (each refused with a message naming the file). Unknown elements (geometry,
//! annotations, ...) are skipped. The crate knows nothing of FMI: whether a component's
//! FMU has a connector or parameter is checked by the importer that loads it.
//!
//! | module | concept |
//! | --- | --- |
//! | [`value`] | typed values and `--set COMPONENT.NAME=VALUE` arguments |
//! | [`model`] | the system: components, connectors, connections, bindings, parameter precedence |
//! | [`read`] | parsing `.ssd` / `.ssv` text, structural checks |
//! | [`mod@write`] | writing `.ssd` / `.ssv` XML |
//! | [`archive`] | `.ssp` zip archives |
//! | [`error`] | [`SspError`], naming the file in every message |

pub mod archive;
pub mod error;
pub mod model;
pub mod read;
pub mod value;
pub mod write;
mod xml;

pub use archive::OpenedSystem;
pub use error::SspError;
pub use model::{
    resolve_uri, Component, Connection, Connector, ConnectorType, DefaultExperiment, Endpoint, Kind, Parameter,
    ParameterBinding, SystemStructure,
};
pub use read::{parse_ssv, read_ssv};
pub use value::{parse_set, SetArg, Value};
pub use write::{ssv_xml, Bindings};
