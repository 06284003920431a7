"""The model: the mechanism's kinematics, the path and stage metrics, the goal functions and
constraints, the acceptance criteria, the dynamics, and their compiled twins (``kernel``,
``kernel_dynamics``); ``units`` and ``records`` turn core units into the columns people read.

numpy and numba only, core units inside (mm, rad, s; the dynamics SI), no I/O: the layer
contracts in ``pyproject.toml`` forbid pandas, Dask, plotting and the optimiser here.
"""
