//! `modelDescription.xml` of the arm's FMU (FMI 2.0, Model Exchange and Co-Simulation), written
//! with quick-xml from [`super::variables`]: the variables with their units, and the model
//! structure (the outputs, the state derivatives in the order of the state vector
//! `x = [Q; Q̇]`, the initial unknowns). The spec's values that are not parameters are fixed
//! at export and listed in the description attribute.

use std::io;

use model_spec::Spec;
use quick_xml::events::{BytesDecl, Event};
use quick_xml::Writer;

use super::variables::{self, variables, Causality, Quantity, Variable};

/// The name of the shared library inside the FMU (`binaries/<platform>/flexarm_arm.so`) and
/// the `modelIdentifier` of both interfaces.
pub const MODEL_IDENTIFIER: &str = "flexarm_arm";

/// Every unit the variables use, with its exponents of the SI base units (kg, m, s) and,
/// for angles, rad.
const UNITS: [(&str, [i32; 4]); 11] = [
    ("N.m", [1, 2, -2, 0]),
    ("kg", [1, 0, 0, 0]),
    ("kg.m2", [1, 2, 0, 0]),
    ("m/s2", [0, 1, -2, 0]),
    ("s", [0, 0, 1, 0]),
    ("rad", [0, 0, 0, 1]),
    ("rad/s", [0, 0, -1, 1]),
    ("rad/s2", [0, 0, -2, 1]),
    ("m", [0, 1, 0, 0]),
    ("m/s", [0, 1, -1, 0]),
    ("J", [1, 2, -2, 0]),
];

/// The one-line statement of the values fixed at export (of a two-link spec, the one arm an
/// FMU holds).
pub fn fixed_values(spec: &Spec) -> String {
    let [link1, link2] = spec.links.as_slice() else {
        return format!(
            "Spec \"{}\" of {} links: an FMU holds the two-link closed form",
            spec.name,
            spec.links.len()
        );
    };
    format!(
        "Planar two-link flexible arm, closed form of {n} assumed modes per link (tip loads \
         {tips}, {kinematics} kinematics), spec \"{name}\". Fixed at export: link 1 rho = {} \
         kg/m, EI = {} N m2, l = {} m; link 2 rho = {} kg/m, EI = {} N m2, l = {} m; hub \
         inertias {:?} kg m2, gear ratios {:?}, motor 2 mass {} kg, gravity direction {:?}; \
         mode shapes for the payload set at initialisation.",
        link1.rho,
        link1.ei,
        link1.length,
        link2.rho,
        link2.ei,
        link2.length,
        spec.hub.inertia,
        spec.hub.gear_ratio,
        spec.hub.motor_mass[0],
        spec.gravity.direction,
        n = spec.modes_per_link,
        tips = spec.tip_loads.as_str(),
        kinematics = if spec.foreshortening {
            "foreshortened"
        } else {
            "the paper's"
        },
        name = spec.name,
    )
}

/// `modelDescription.xml` for `spec` with `guid`.
pub fn model_description(spec: &Spec, guid: &str) -> String {
    let list = variables(spec);
    let mut writer = Writer::new_with_indent(Vec::new(), b' ', 2);
    write_document(&mut writer, spec, guid, &list).expect("writing to memory cannot fail");
    String::from_utf8(writer.into_inner()).expect("quick-xml writes UTF-8")
}

/// The document, element by element.
fn write_document(
    writer: &mut Writer<Vec<u8>>,
    spec: &Spec,
    guid: &str,
    list: &[Variable],
) -> io::Result<()> {
    writer.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let description = fixed_values(spec);
    let version = env!("CARGO_PKG_VERSION");
    let state_count = 2 * variables::coordinate_count(spec);
    writer
        .create_element("fmiModelDescription")
        .with_attributes([
            ("fmiVersion", "2.0"),
            ("modelName", "flexarm"),
            ("guid", guid),
            ("description", description.as_str()),
            ("generationTool", &format!("flexarm {version}")),
            ("version", version),
            ("variableNamingConvention", "flat"),
            ("numberOfEventIndicators", "0"),
        ])
        .write_inner_content(|writer| {
            writer
                .create_element("ModelExchange")
                .with_attributes([
                    ("modelIdentifier", MODEL_IDENTIFIER),
                    ("canNotUseMemoryManagementFunctions", "true"),
                    ("providesDirectionalDerivative", "true"),
                ])
                .write_empty()?;
            writer
                .create_element("CoSimulation")
                .with_attributes([
                    ("modelIdentifier", MODEL_IDENTIFIER),
                    ("canHandleVariableCommunicationStepSize", "true"),
                    ("canNotUseMemoryManagementFunctions", "true"),
                    ("providesDirectionalDerivative", "true"),
                ])
                .write_empty()?;
            write_units(writer)?;
            writer
                .create_element("DefaultExperiment")
                .with_attributes([("startTime", "0"), ("stopTime", "5"), ("stepSize", "0.001")])
                .write_empty()?;
            writer
                .create_element("ModelVariables")
                .write_inner_content(|writer| {
                    for (index, variable) in list.iter().enumerate() {
                        write_variable(writer, index, variable)?;
                    }
                    Ok(())
                })?;
            write_structure(writer, list, state_count)
        })?;
    Ok(())
}

/// `UnitDefinitions`: every unit of [`UNITS`].
fn write_units(writer: &mut Writer<Vec<u8>>) -> io::Result<()> {
    writer
        .create_element("UnitDefinitions")
        .write_inner_content(|writer| {
            for (name, [kg, m, s, rad]) in UNITS {
                writer
                    .create_element("Unit")
                    .with_attribute(("name", name))
                    .write_inner_content(|writer| {
                        let mut base = writer.create_element("BaseUnit");
                        for (key, exponent) in [("kg", kg), ("m", m), ("s", s), ("rad", rad)] {
                            if exponent != 0 {
                                base = base.with_attribute((key, exponent.to_string().as_str()));
                            }
                        }
                        base.write_empty()?;
                        Ok(())
                    })?;
            }
            Ok(())
        })?;
    Ok(())
}

/// One `ScalarVariable` (index from 0; the file numbers them from 1).
fn write_variable(
    writer: &mut Writer<Vec<u8>>,
    index: usize,
    variable: &Variable,
) -> io::Result<()> {
    let reference = index.to_string();
    let variability = match variable.causality {
        Causality::Parameter => "fixed",
        _ => "continuous",
    };
    let mut element = writer.create_element("ScalarVariable").with_attributes([
        ("name", variable.name.as_str()),
        ("valueReference", reference.as_str()),
        ("description", variable.description.as_str()),
        ("causality", variable.causality.as_str()),
        ("variability", variability),
    ]);
    let exact = variable.start.is_some() && variable.causality != Causality::Input;
    if exact {
        element = element.with_attribute(("initial", "exact"));
    }
    element.write_inner_content(|writer| {
        let mut real = writer.create_element("Real");
        if let Some(unit) = variable.unit {
            real = real.with_attribute(("unit", unit));
        }
        if let Some(of) = variable.derivative_of {
            real = real.with_attribute(("derivative", (of + 1).to_string().as_str()));
        }
        if let Some(start) = variable.start {
            real = real.with_attribute(("start", format!("{start:?}").as_str()));
        }
        real.write_empty()?;
        Ok(())
    })?;
    Ok(())
}

/// `ModelStructure`: the outputs, the derivatives of `x = [Q; Q̇]` in order and the initial
/// unknowns (the calculated outputs and the accelerations).
fn write_structure(
    writer: &mut Writer<Vec<u8>>,
    list: &[Variable],
    state_count: usize,
) -> io::Result<()> {
    let index_of = |wanted: &dyn Fn(&Quantity) -> bool| -> Vec<usize> {
        list.iter()
            .enumerate()
            .filter(|(_, variable)| wanted(&variable.quantity))
            .map(|(index, _)| index + 1)
            .collect()
    };
    let outputs: Vec<usize> = list
        .iter()
        .enumerate()
        .filter(|(_, variable)| variable.causality == Causality::Output)
        .map(|(index, _)| index + 1)
        .collect();
    let mut derivatives = index_of(&|q| matches!(q, Quantity::Rate(_)));
    derivatives.extend(index_of(&|q| matches!(q, Quantity::Acceleration(_))));
    debug_assert_eq!(derivatives.len(), state_count);
    let mut initial: Vec<usize> = list
        .iter()
        .enumerate()
        .filter(|(_, variable)| variable.causality == Causality::Output && variable.start.is_none())
        .map(|(index, _)| index + 1)
        .collect();
    initial.extend(index_of(&|q| matches!(q, Quantity::Acceleration(_))));
    initial.sort_unstable();
    writer
        .create_element("ModelStructure")
        .write_inner_content(|writer| {
            for (element, indices) in [
                ("Outputs", &outputs),
                ("Derivatives", &derivatives),
                ("InitialUnknowns", &initial),
            ] {
                writer
                    .create_element(element)
                    .write_inner_content(|writer| {
                        for index in indices {
                            writer
                                .create_element("Unknown")
                                .with_attribute(("index", index.to_string().as_str()))
                                .write_empty()?;
                        }
                        Ok(())
                    })?;
            }
            Ok(())
        })?;
    Ok(())
}
