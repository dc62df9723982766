//! The variable table from ../modelDescription.xml and the FMI 3.0 model description generated
//! from it (see `fmi_export::build`).

fn main() {
    fmi_export::build::variable_table("../modelDescription.xml");
    // The corner locates every event: early return, Event Mode and the intermediate update; a
    // master may set the external torque at an event inside a step (docs/fmi3.md). The corner
    // holds that value from the event on, where its integrator restarts at the switch anyway:
    // it samples the master's approximation only there, so a smoother one (C¹, C²) gains it
    // nothing; continuous (0) is what it asks for (docs/model.md §8).
    let capabilities = fmi_export::model::Fmi3Capabilities {
        intermediate_inputs: &["T_ext"],
        intermediate_input_smoothness: 0,
        ..fmi_export::model::Fmi3Capabilities::EVENTS
    };
    fmi_export::fmi3::build::model_description("../modelDescription.xml", capabilities);
}
