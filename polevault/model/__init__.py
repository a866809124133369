"""The model and its solvers: the generated kernels, parameter space, RK4, marching, takeoff, trajectories."""
