fn main() {
    fmu_build::generate("Storage");
}
