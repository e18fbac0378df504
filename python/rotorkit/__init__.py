"""Rotorkit from Python: read a model, set parameters, run it, get its tables in memory.

    import rotorkit
    model = rotorkit.Model.from_file("examples/rotating_beam/rotating_beam.toml")
    model.set("rotor.omega", 8.0)
    results = model.run()
    results.table("modes")["omega_rad_per_s"]     # numpy array
    results.frame("modes")                         # pandas DataFrame

The compiled module (_rotorkit) finds the kernel library through its RPATH, and the kernel loads
the plugins from lib/rotorkit/ beside that library (then ROTORKIT_PLUGIN_PATH, when set): no
environment variable is needed. API: python/README.md.
"""
from ._rotorkit import Error, Model, Results, plugins

__all__ = ["Error", "Model", "Results", "plugins"]
for _name in __all__:  # rotorkit.Error in tracebacks, not rotorkit._rotorkit.Error
    globals()[_name].__module__ = __name__
del _name
