fn main() {
    fmu_codegen::generate("OmibUpfc");
}
