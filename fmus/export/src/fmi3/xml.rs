//! `modelDescription.xml` for FMI 3.0, from the shared table and sections.

use crate::description::{ModelInfo, Xml};
use crate::variables::Kind;

/// The capability flags of `<CoSimulation>` in the FMI 3.0 description: what the layer
/// provides (variable step sizes, FMU state get/set and serialization, several instances
/// per process) and, written out although they are the defaults, what it does not.
pub const FMI3_CS_CAPABILITIES: &[(&str, &str)] = &[
    ("canHandleVariableCommunicationStepSize", "true"),
    ("canGetAndSetFMUState", "true"),
    ("canSerializeFMUState", "true"),
    ("canBeInstantiatedOnlyOncePerProcess", "false"),
    ("needsExecutionTool", "false"),
    ("providesDirectionalDerivatives", "false"),
    ("providesAdjointDerivatives", "false"),
    ("providesPerElementDependencies", "false"),
    ("maxOutputDerivativeOrder", "0"),
    ("providesIntermediateUpdate", "false"),
    ("mightReturnEarlyFromDoStep", "false"),
    ("canReturnEarlyAfterIntermediateUpdate", "false"),
    ("hasEventMode", "false"),
    ("providesEvaluateDiscreteStates", "false"),
];

impl ModelInfo {
    /// The FMI 3.0 `modelDescription.xml`, generated from the same variable table as the
    /// FMI 2.0 one: the same value references, plus the independent variable `time`
    /// ([`ModelInfo::time_vr`]); `instantiationToken` is the FMI 2.0 GUID.
    pub fn model_description_xml_fmi3(&self) -> String {
        let mut w = Xml::new();
        let s = |x: &str| x.to_string();
        w.start(
            "fmiModelDescription",
            &[
                ("fmiVersion", s("3.0")),
                ("modelName", s(self.model_identifier)),
                ("instantiationToken", self.guid()),
                ("description", s(self.description)),
                ("version", s(self.version)),
                ("generationTool", Self::generation_tool()),
                ("variableNamingConvention", s("flat")),
            ],
        );
        let mut cs = vec![("modelIdentifier", s(self.model_identifier))];
        cs.extend(FMI3_CS_CAPABILITIES.iter().map(|(k, v)| (*k, v.to_string())));
        w.empty("CoSimulation", &cs);
        self.write_common_sections(&mut w, &["s"]);

        w.start("ModelVariables", &[]);
        w.empty(
            "Float64",
            &[
                ("name", s("time")),
                ("valueReference", self.time_vr().to_string()),
                ("description", s("Simulation time")),
                ("causality", s("independent")),
                ("variability", s("continuous")),
                ("unit", s("s")),
            ],
        );
        for (vr, v) in self.variables.iter().enumerate() {
            let element = match v.kind {
                Kind::Real { .. } => "Float64",
                Kind::Integer { .. } => "Int32",
                Kind::Boolean { .. } => "Boolean",
            };
            let mut attrs = v.common_attributes(vr as u32);
            attrs.extend(v.type_attributes());
            w.empty(element, &attrs);
        }
        w.end("ModelVariables");

        // ModelStructure refers to variables by value reference in FMI 3.0.
        w.start("ModelStructure", &[]);
        let outputs = self.output_vrs();
        for section in ["Output", "InitialUnknown"] {
            for vr in &outputs {
                w.empty(section, &[("valueReference", vr.to_string())]);
            }
        }
        w.end("ModelStructure");
        w.end("fmiModelDescription");
        w.finish()
    }
}
