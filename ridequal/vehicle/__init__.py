"""Vehicle model: component library, TOML definitions, assembly, static equilibrium, modes, response.

Public entry points::

    from ridequal.vehicle import load_vehicle, default_vehicle_path, Vehicle
    veh = load_vehicle(default_vehicle_path())
    asm = veh.assemble()            # M, C, K, dof_names, bodies, wheelsets, nonlinear, floor_jacobian, ...
    from ridequal.vehicle.analysis import modes, frequency_response, static_equilibrium

See docs/vehicle.md ("Interface for the simulator") for the exact meaning of every assembled quantity.
"""

from ridequal.vehicle.assembly import Assembly
from ridequal.vehicle.definition import Vehicle, default_vehicle_path, load_vehicle

__all__ = ["Vehicle", "Assembly", "load_vehicle", "default_vehicle_path"]
