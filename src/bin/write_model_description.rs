//! Prints modelDescription.xml, generated from the variable table; `cargo xtask fmu` writes
//! it to modelDescription/ and into the FMU.
fn main() {
    print!("{}", oscillatable_pack_chassis::model_description());
}
