fn main() {
    fmu_codegen::generate("GridConverter");
}
