"""Grid studies: the wind plant (the project's FMUs on the stepping API of hsspfc_cosim)
coupled with ANDES multi-machine grids step by step (andes_grid, plant, coupled), the
Storage FMU at the wind bus (in the plant's description, plant), and the report of
`cargo xtask grid` (report)."""
