fn main() {
    fmu_codegen::generate("FirstOrderLag");
}
