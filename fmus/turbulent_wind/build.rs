fn main() {
    fmu_codegen::generate("TurbulentWind");
}
