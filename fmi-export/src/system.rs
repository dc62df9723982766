//! Systems of FMUs as the open masters read them: an SSP 1.0 package (SystemStructure.ssd
//! with the FMUs under resources/, for fmpy.ssp, libcosim and ecos) and an OSP system
//! structure (OspSystemStructure.xml with an `<model>_OspModelDescription.xml` per FMU that
//! declares its ports, for libcosim). One [`System`] value describes both, so they cannot
//! disagree.

use std::fmt::Write as _;
use std::io;
use std::path::Path;

use crate::package::{zip_stored, Entry};
use crate::variables::{Causality, Kind};

/// A variable of a component that the system exposes (connected, or recorded: fmpy records
/// connectors only).
#[derive(Clone, Copy, Debug)]
pub struct Connector<'a> {
    pub name: &'a str,
    /// Input or output.
    pub causality: Causality,
    pub kind: Kind,
}

/// A parameter value bound in the system.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i64),
    Boolean(bool),
}

/// An OSP angular mechanical port (a power bond): the torque one side imposes and the angular
/// velocity the other side returns, as variables of the component.
#[derive(Clone, Copy, Debug)]
pub struct AngularMechanicalPort<'a> {
    pub name: &'a str,
    pub torque: &'a str,
    pub angular_velocity: &'a str,
}

/// One FMU in the system.
#[derive(Clone, Debug)]
pub struct Component<'a> {
    /// The instance name.
    pub name: &'a str,
    /// The FMU's file name (resources/<fmu> in the SSP).
    pub fmu: &'a str,
    /// The modelName of its model description (libcosim finds `<model_name>_OspModelDescription.xml`).
    pub model_name: &'a str,
    pub connectors: Vec<Connector<'a>>,
    /// Start values the system gives the component (the SSP's parameter binding, the OSP's
    /// initial values).
    pub parameters: Vec<(&'a str, Value)>,
    pub ports: Vec<AngularMechanicalPort<'a>>,
}

/// A variable or a port of a component: (component, name).
pub type Endpoint<'a> = (&'a str, &'a str);

/// A connection from an output to an input.
#[derive(Clone, Copy, Debug)]
pub struct Connection<'a> {
    pub from: Endpoint<'a>,
    pub to: Endpoint<'a>,
}

#[derive(Clone, Debug)]
pub struct System<'a> {
    pub name: &'a str,
    pub description: &'a str,
    pub components: Vec<Component<'a>>,
    pub connections: Vec<Connection<'a>>,
    /// The OSP connections: port to port, (component, port) each.
    pub port_connections: Vec<(Endpoint<'a>, Endpoint<'a>)>,
    /// The name of the SSP's parameter set (ecos applies a set only when it is named).
    pub parameter_set: &'a str,
    pub start_time: f64,
    pub stop_time: f64,
    /// The communication step the system is meant for (SSP: libcosim's annotation; OSP: the
    /// base step size).
    pub step_size: f64,
}

/// Text for an XML attribute value.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn type_name(kind: Kind) -> &'static str {
    match kind {
        Kind::Real => "Real",
        Kind::Integer => "Integer",
        Kind::Boolean => "Boolean",
        Kind::String => "String",
    }
}

impl Value {
    fn type_and_text(self) -> (&'static str, String) {
        match self {
            Value::Real(v) => ("Real", format!("{v:?}")),
            Value::Integer(v) => ("Integer", v.to_string()),
            Value::Boolean(v) => ("Boolean", v.to_string()),
        }
    }
}

impl System<'_> {
    fn component(&self, name: &str) -> Option<&Component<'_>> {
        self.components.iter().find(|c| c.name == name)
    }

    /// Every connection end and port is a declared connector or port of a component, and each
    /// connection runs from an output to an input.
    pub fn check(&self) -> Result<(), String> {
        let connector = |(component, name): (&str, &str), causality: Causality| {
            let c = self.component(component).ok_or(format!("no component `{component}`"))?;
            match c.connectors.iter().find(|k| k.name == name) {
                Some(k) if k.causality == causality => Ok(()),
                Some(k) => Err(format!("`{component}.{name}` is {:?}, not {causality:?}", k.causality)),
                None => Err(format!("`{component}` has no connector `{name}`")),
            }
        };
        for c in &self.connections {
            connector(c.from, Causality::Output)?;
            connector(c.to, Causality::Input)?;
        }
        for &(a, b) in &self.port_connections {
            for (component, port) in [a, b] {
                let c = self.component(component).ok_or(format!("no component `{component}`"))?;
                c.ports.iter().find(|p| p.name == port).ok_or(format!("`{component}` has no port `{port}`"))?;
            }
        }
        Ok(())
    }

    /// SystemStructure.ssd (SSP 1.0).
    pub fn ssd(&self) -> String {
        let mut x = String::new();
        let w = &mut x;
        writeln!(w, r#"<?xml version="1.0" encoding="UTF-8"?>"#).unwrap();
        writeln!(
            w,
            r#"<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations" version="1.0" name="{}">"#,
            escape(self.name)
        )
        .unwrap();
        writeln!(w, r#"  <ssd:System name="{}" description="{}">"#, escape(self.name), escape(self.description))
            .unwrap();
        writeln!(w, "    <ssd:Elements>").unwrap();
        for c in &self.components {
            writeln!(
                w,
                r#"      <ssd:Component name="{}" type="application/x-fmu-sharedlibrary" source="resources/{}">"#,
                c.name, c.fmu
            )
            .unwrap();
            writeln!(w, "        <ssd:Connectors>").unwrap();
            for k in &c.connectors {
                let kind = if k.causality == Causality::Input { "input" } else { "output" };
                writeln!(
                    w,
                    r#"          <ssd:Connector name="{}" kind="{kind}"><ssc:{}/></ssd:Connector>"#,
                    k.name,
                    type_name(k.kind)
                )
                .unwrap();
            }
            writeln!(w, "        </ssd:Connectors>").unwrap();
            if !c.parameters.is_empty() {
                writeln!(w, "        <ssd:ParameterBindings>\n          <ssd:ParameterBinding>\n            <ssd:ParameterValues>").unwrap();
                writeln!(w, r#"              <ssv:ParameterSet version="1.0" name="{}">"#, escape(self.parameter_set))
                    .unwrap();
                writeln!(w, "                <ssv:Parameters>").unwrap();
                for (name, value) in &c.parameters {
                    let (kind, text) = value.type_and_text();
                    writeln!(
                        w,
                        r#"                  <ssv:Parameter name="{name}"><ssv:{kind} value="{text}"/></ssv:Parameter>"#
                    )
                    .unwrap();
                }
                writeln!(w, "                </ssv:Parameters>\n              </ssv:ParameterSet>").unwrap();
                writeln!(w, "            </ssd:ParameterValues>\n          </ssd:ParameterBinding>\n        </ssd:ParameterBindings>").unwrap();
            }
            writeln!(w, "      </ssd:Component>").unwrap();
        }
        writeln!(w, "    </ssd:Elements>").unwrap();
        writeln!(w, "    <ssd:Connections>").unwrap();
        for c in &self.connections {
            writeln!(
                w,
                r#"      <ssd:Connection startElement="{}" startConnector="{}" endElement="{}" endConnector="{}"/>"#,
                c.from.0, c.from.1, c.to.0, c.to.1
            )
            .unwrap();
        }
        writeln!(w, "    </ssd:Connections>").unwrap();
        writeln!(w, "  </ssd:System>").unwrap();
        // libcosim reads its base step from this annotation; the others ignore it.
        writeln!(w, r#"  <ssd:DefaultExperiment startTime="{:?}" stopTime="{:?}">"#, self.start_time, self.stop_time)
            .unwrap();
        writeln!(w, r#"    <ssd:Annotations>"#).unwrap();
        writeln!(w, r#"      <ssc:Annotation type="com.opensimulationplatform">"#).unwrap();
        writeln!(
            w,
            r#"        <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="{:?}"/></osp:Algorithm>"#,
            self.step_size
        )
        .unwrap();
        writeln!(w, "      </ssc:Annotation>\n    </ssd:Annotations>\n  </ssd:DefaultExperiment>").unwrap();
        writeln!(w, "</ssd:SystemStructureDescription>").unwrap();
        x
    }

    /// Writes the SSP `ssp` with the FMUs read from `fmu_dir`.
    pub fn write_ssp(&self, fmu_dir: &Path, ssp: &Path) -> io::Result<()> {
        self.check().map_err(io::Error::other)?;
        let ssd = self.ssd();
        let fmus: Vec<(String, Vec<u8>)> = self
            .components
            .iter()
            .map(|c| {
                let path = fmu_dir.join(c.fmu);
                let bytes =
                    std::fs::read(&path).map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", path.display())))?;
                Ok((format!("resources/{}", c.fmu), bytes))
            })
            .collect::<io::Result<_>>()?;
        let mut entries = vec![Entry { name: "SystemStructure.ssd".into(), data: ssd.as_bytes(), mode: 0o644 }];
        entries.extend(fmus.iter().map(|(name, data)| Entry { name: name.clone(), data, mode: 0o644 }));
        write_whole(ssp, &zip_stored(&entries)?)
    }

    /// OspSystemStructure.xml, with the FMUs at `<fmu_prefix><fmu>` relative to it.
    pub fn osp_system_structure(&self, fmu_prefix: &str) -> String {
        let mut x = String::new();
        let w = &mut x;
        writeln!(w, r#"<?xml version="1.0" encoding="UTF-8"?>"#).unwrap();
        writeln!(w, "<!-- {} -->", self.description.replace("--", "-")).unwrap();
        writeln!(
            w,
            r#"<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">"#
        )
        .unwrap();
        writeln!(w, "  <StartTime>{:?}</StartTime>", self.start_time).unwrap();
        writeln!(w, "  <BaseStepSize>{:?}</BaseStepSize>", self.step_size).unwrap();
        writeln!(w, "  <Algorithm>fixedStep</Algorithm>").unwrap();
        writeln!(w, "  <Simulators>").unwrap();
        for c in &self.components {
            writeln!(w, r#"    <Simulator name="{}" source="{}{}">"#, c.name, escape(fmu_prefix), c.fmu).unwrap();
            if !c.parameters.is_empty() {
                writeln!(w, "      <InitialValues>").unwrap();
                for (name, value) in &c.parameters {
                    let (kind, text) = value.type_and_text();
                    writeln!(w, r#"        <InitialValue variable="{name}"><{kind} value="{text}"/></InitialValue>"#)
                        .unwrap();
                }
                writeln!(w, "      </InitialValues>").unwrap();
            }
            writeln!(w, "    </Simulator>").unwrap();
        }
        writeln!(w, "  </Simulators>").unwrap();
        writeln!(w, "  <Connections>").unwrap();
        for ((a, port_a), (b, port_b)) in &self.port_connections {
            writeln!(w, "    <VariableGroupConnection>").unwrap();
            writeln!(w, r#"      <VariableGroup simulator="{a}" name="{port_a}"/>"#).unwrap();
            writeln!(w, r#"      <VariableGroup simulator="{b}" name="{port_b}"/>"#).unwrap();
            writeln!(w, "    </VariableGroupConnection>").unwrap();
        }
        writeln!(w, "  </Connections>").unwrap();
        writeln!(w, "</OspSystemStructure>").unwrap();
        x
    }

    /// Writes OspSystemStructure.xml and each component's OspModelDescription into `dir`.
    pub fn write_osp(&self, dir: &Path, fmu_prefix: &str) -> io::Result<()> {
        self.check().map_err(io::Error::other)?;
        std::fs::create_dir_all(dir)?;
        write_whole(&dir.join("OspSystemStructure.xml"), self.osp_system_structure(fmu_prefix).as_bytes())?;
        for c in &self.components {
            write_whole(
                &dir.join(format!("{}_OspModelDescription.xml", c.model_name)),
                c.osp_model_description().as_bytes(),
            )?;
        }
        Ok(())
    }
}

impl Component<'_> {
    /// `<model_name>_OspModelDescription.xml`: the component's ports as OSP variable groups
    /// (the torque first, then the angular velocity: libcosim pairs nested groups in order).
    pub fn osp_model_description(&self) -> String {
        let mut x = String::new();
        let w = &mut x;
        writeln!(w, r#"<?xml version="1.0" encoding="UTF-8"?>"#).unwrap();
        writeln!(w, r#"<OspModelDescription xmlns="https://open-simulation-platform.com/OspModelDescription/1.0.0" version="1.0">"#).unwrap();
        writeln!(w, "  <UnitDefinitions>").unwrap();
        writeln!(w, r#"    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>"#).unwrap();
        writeln!(w, r#"    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>"#).unwrap();
        writeln!(w, "  </UnitDefinitions>").unwrap();
        writeln!(w, "  <VariableGroups>").unwrap();
        for p in &self.ports {
            writeln!(w, r#"    <AngularMechanicalPort name="{}">"#, p.name).unwrap();
            writeln!(w, r#"      <Torque name="{}.torque"><Variable ref="{}" unit="N.m"/></Torque>"#, p.name, p.torque)
                .unwrap();
            writeln!(w, r#"      <AngularVelocity name="{}.angular_velocity"><Variable ref="{}" unit="rad/s"/></AngularVelocity>"#, p.name, p.angular_velocity)
                .unwrap();
            writeln!(w, "    </AngularMechanicalPort>").unwrap();
        }
        writeln!(w, "  </VariableGroups>").unwrap();
        writeln!(w, "</OspModelDescription>").unwrap();
        x
    }
}

/// Written beside and renamed, so that a reader never sees half a file.
fn write_whole(path: &Path, bytes: &[u8]) -> io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let partial = path.with_extension("partial");
    std::fs::write(&partial, bytes)?;
    std::fs::rename(&partial, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn system() -> System<'static> {
        let real = |name, causality| Connector { name, causality, kind: Kind::Real };
        System {
            name: "Pair",
            description: "a & b",
            components: vec![
                Component {
                    name: "a",
                    fmu: "A.fmu",
                    model_name: "A",
                    connectors: vec![real("tau", Causality::Input), real("w", Causality::Output)],
                    parameters: vec![("k", Value::Real(0.1)), ("mode", Value::Integer(1))],
                    ports: vec![AngularMechanicalPort { name: "flange", torque: "tau", angular_velocity: "w" }],
                },
                Component {
                    name: "b",
                    fmu: "B.fmu",
                    model_name: "B",
                    connectors: vec![real("w_in", Causality::Input), real("tau_out", Causality::Output)],
                    parameters: vec![],
                    ports: vec![AngularMechanicalPort { name: "flange", torque: "tau_out", angular_velocity: "w_in" }],
                },
            ],
            connections: vec![
                Connection { from: ("a", "w"), to: ("b", "w_in") },
                Connection { from: ("b", "tau_out"), to: ("a", "tau") },
            ],
            port_connections: vec![(("a", "flange"), ("b", "flange"))],
            parameter_set: "set",
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 2f64.powi(-11),
        }
    }

    #[test]
    fn the_documents_name_what_the_system_holds() {
        let s = system();
        s.check().unwrap();
        let ssd = s.ssd();
        assert!(ssd.contains(r#"description="a &amp; b""#));
        assert!(
            ssd.contains(r#"<ssd:Component name="a" type="application/x-fmu-sharedlibrary" source="resources/A.fmu">"#)
        );
        assert!(ssd.contains(r#"<ssd:Connector name="tau" kind="input"><ssc:Real/></ssd:Connector>"#));
        assert!(ssd.contains(r#"<ssv:ParameterSet version="1.0" name="set">"#));
        assert!(ssd.contains(r#"<ssv:Parameter name="mode"><ssv:Integer value="1"/></ssv:Parameter>"#));
        assert!(ssd.contains(r#"startElement="b" startConnector="tau_out" endElement="a" endConnector="tau""#));
        assert!(ssd.contains(r#"baseStepSize="0.00048828125""#));
        assert_eq!(ssd.matches("<ssd:ParameterBindings>").count(), 1, "b has no parameters");
        let osp = s.osp_system_structure("../");
        assert!(osp.contains(r#"<Simulator name="a" source="../A.fmu">"#));
        assert!(osp.contains(r#"<InitialValue variable="k"><Real value="0.1"/></InitialValue>"#));
        assert!(osp.contains(r#"<VariableGroup simulator="b" name="flange"/>"#));
        let md = s.components[1].osp_model_description();
        assert!(md.contains(r#"<Torque name="flange.torque"><Variable ref="tau_out" unit="N.m"/></Torque>"#));
    }

    #[test]
    fn connections_must_join_declared_outputs_to_inputs() {
        let mut s = system();
        s.connections.push(Connection { from: ("a", "tau"), to: ("b", "w_in") });
        assert!(s.check().unwrap_err().contains("a.tau"));
        let mut s = system();
        s.connections.push(Connection { from: ("a", "w"), to: ("c", "x") });
        assert!(s.check().unwrap_err().contains("no component `c`"));
        let mut s = system();
        s.port_connections.push((("a", "shaft"), ("b", "flange")));
        assert!(s.check().unwrap_err().contains("no port `shaft`"));
    }
}
