fn main() {
    fmu_codegen::generate("WindTurbine");
}
