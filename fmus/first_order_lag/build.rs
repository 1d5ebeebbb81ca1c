fn main() {
    fmu_build::generate("FirstOrderLag");
}
