fn main() {
    fmu_codegen::generate("Gain");
}
