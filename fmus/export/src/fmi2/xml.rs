//! `modelDescription.xml` for FMI 2.0, from the shared table and sections.

use crate::description::{ModelInfo, Xml};

impl ModelInfo {
    /// The FMI 2.0 `modelDescription.xml`, generated from the variable table.
    pub fn model_description_xml(&self) -> String {
        let mut w = Xml::new();
        let s = |x: &str| x.to_string();
        w.start(
            "fmiModelDescription",
            &[
                ("fmiVersion", s("2.0")),
                ("modelName", s(self.model_identifier)),
                ("guid", self.guid()),
                ("description", s(self.description)),
                ("version", s(self.version)),
                ("generationTool", Self::generation_tool()),
                ("variableNamingConvention", s("flat")),
                ("numberOfEventIndicators", s("0")),
            ],
        );
        w.empty(
            "CoSimulation",
            &[
                ("modelIdentifier", s(self.model_identifier)),
                ("canHandleVariableCommunicationStepSize", s("true")),
                ("canInterpolateInputs", s("false")),
                ("maxOutputDerivativeOrder", s("0")),
                ("canRunAsynchronuously", s("false")),
                ("canBeInstantiatedOnlyOncePerProcess", s("false")),
                ("canNotUseMemoryManagementFunctions", s("true")),
                ("canGetAndSetFMUstate", s("true")),
                ("canSerializeFMUstate", s("true")),
                ("providesDirectionalDerivative", s("false")),
            ],
        );
        self.write_common_sections(&mut w, &[]);

        w.start("ModelVariables", &[]);
        for (vr, v) in self.variables.iter().enumerate() {
            w.comment(&format!(" index {} ", vr + 1));
            w.start("ScalarVariable", &v.common_attributes(vr as u32));
            w.empty(v.kind.type_name(), &v.type_attributes());
            w.end("ScalarVariable");
        }
        w.end("ModelVariables");

        // ModelStructure refers to variables by their 1-based index in ModelVariables.
        w.start("ModelStructure", &[]);
        let outputs = self.output_vrs();
        for section in ["Outputs", "InitialUnknowns"] {
            if outputs.is_empty() {
                continue;
            }
            w.start(section, &[]);
            for vr in &outputs {
                w.empty("Unknown", &[("index", (vr + 1).to_string())]);
            }
            w.end(section);
        }
        w.end("ModelStructure");
        w.end("fmiModelDescription");
        w.finish()
    }
}
