fn main() {
    fmu_build::generate("GridConverter");
}
