//! The variable table from modelDescription.xml (see `fmi_export::build`).

fn main() {
    fmi_export::build::variable_table("modelDescription.xml");
}
