"""The drillstring_sim physics core in Python.

Load a params file with overrides (the CLI's validation and error
messages), latch inputs as the node's topics would (the node's checks),
step or run, and read the samples as numpy arrays; compute the string's
natural modes; sweep a grid (``python -m drillsim.sweep`` spreads the
points over a Ray cluster). A run here gives the same numbers as
``drillstring_sim simulate``, bit for bit.

The import name is ``drillsim``: ``drillstring_sim`` is the interface
package rosidl generates (``drillstring_sim.msg``, ``drillstring_sim.srv``),
and both import side by side.

Example::

    import drillsim
    sim = drillsim.Simulator("params/default.yaml", ["top.surface_torque=5000"])
    out = sim.run(1.0, every=10)
    bit_speed = out["omega"][:, -1]  # rad/s, every 10 steps
"""

from ._core import InputError, ParamsError, SimulationError, Simulator, Sweep, modes

__all__ = ["Simulator", "Sweep", "modes", "ParamsError", "InputError", "SimulationError"]
