fn main() {
    fmu_codegen::generate("Storage");
}
