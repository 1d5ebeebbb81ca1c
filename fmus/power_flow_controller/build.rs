fn main() {
    fmu_codegen::generate("PowerFlowController");
}
