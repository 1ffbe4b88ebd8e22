"""Export a user-written RotorPy component as an FMI 2.0 Co-Simulation FMU (pythonfmu), for other hosts.

In an :class:`~rotorfmu.Environment` a user-written trajectory, controller or wind runs
in-process (:mod:`.user_components`). To run the same system elsewhere (libcosim, OMSimulator,
``rotorfmu simulate`` on an exported ``.ssp``), export the object::

    from rotorfmu.frontend.export_component import export_component
    export_component(MyWind(), "wind", "build/")        # build/MyWind.fmu

The FMU has the ports of rotorfmu's FMU of that component (same names, so the exported
system's connections hold), holds the object pickled in its resources, and calls it as
the in-process adapter does: once per communication point, ``update(t)``,
``update(t, state, flat_output)`` or ``update(t + lead_time, x)``. The object's class must
live in an importable module file (not in ``__main__``): that file goes into the FMU's
resources. The host needs numpy and whatever that module imports.
"""

import inspect
import pickle
import shutil
import tempfile
from pathlib import Path

from ..errors import UserError
from .user_components import TEMPLATES

_SLAVE = '''"""FMU wrapping a user-written RotorPy {component} ({cls}), made by rotorfmu.frontend.export_component."""

import os
import pickle
import sys

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

PORTS = {ports!r}
COMPONENT = {component!r}
NUM_ROTORS = {num_rotors!r}


class {name}(Fmi2Slave):
    description = "User-written RotorPy {component}: {cls}"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        sys.path.insert(0, self.resources)
        with open(os.path.join(self.resources, "component.pickle"), "rb") as f:
            self.obj = pickle.load(f)
        self.values = {{}}
        for name, causality, start in PORTS:
            self.values[name] = start
            kind = {{"input": Fmi2Causality.input, "output": Fmi2Causality.output,
                     "parameter": Fmi2Causality.parameter}}[causality]
            extra = {{"variability": Fmi2Variability.fixed}} if causality == "parameter" else {{}}
            if causality != "output":
                extra["start"] = start
            self.register_variable(Real(name, causality=kind, **extra,
                                        getter=lambda n=name: self._get(n),
                                        setter=lambda value, n=name: self._set(n, value)))
        self.time, self.key, self.first = 0.0, None, True

    def _set(self, name, value):
        self.values[name] = float(value)

    def _vector(self, name, n):
        return [self.values["%s[%d]" % (name, i)] for i in range(1, n + 1)]

    def _get(self, name):
        self._outputs()
        return self.values[name]

    def _write(self, name, value, n):
        flat = [float(v) for v in (value if hasattr(value, "__len__") else [value])]
        flat = [float(c) for v in flat for c in (v if hasattr(v, "__len__") else [v])]
        if name in self.values:
            self.values[name] = flat[0]
        else:
            for i in range(n):
                self.values["%s[%d]" % (name, i + 1)] = flat[i]

    def _outputs(self):
        t = self.time
        if COMPONENT == "trajectory":
            key = (t,)
        elif COMPONENT == "wind":
            key = (t, tuple(self._vector("x", 3)))
        else:
            key = (t, tuple(v for n, c, _ in PORTS if c == "input" for v in [self.values[n]]))
        if key == self.key:
            return
        self.key = key
        if COMPONENT == "trajectory":
            flat = self.obj.update(t)
            for k in ("x", "x_dot", "x_ddot", "x_dddot", "x_ddddot"):
                self._write(k, flat.get(k, [0.0] * 3), 3)
            for k in ("yaw", "yaw_dot", "yaw_ddot"):
                self._write(k, flat.get(k, 0.0), 1)
        elif COMPONENT == "wind":
            x = self._vector("x", 3)
            lead = self.values.get("lead_time", 0.0)
            if self.first and lead > 0:
                self.obj.update(t, x)
            self.first = False
            self._write("wind", self.obj.update(t + lead, x), 3)
        else:
            import numpy as np

            state = {{k: np.array(self._vector(k, n)) for k, n in (("x", 3), ("v", 3), ("q", 4), ("w", 3))}}
            flat = {{k: np.array(self._vector("flat_" + k, 3)) for k in ("x", "x_dot", "x_ddot", "x_dddot",
                                                                       "x_ddddot")
                    if "flat_%s[1]" % k in self.values}}
            flat.update({{k: self.values["flat_" + k] for k in ("yaw", "yaw_dot", "yaw_ddot")
                         if "flat_" + k in self.values}})
            command = self.obj.update(t, state, flat)
            for k, n in (("cmd_motor_speeds", NUM_ROTORS), ("cmd_motor_thrusts", NUM_ROTORS), ("cmd_thrust", 1),
                         ("cmd_moment", 3), ("cmd_q", 4), ("cmd_w", 3), ("cmd_v", 3), ("cmd_acc", 3)):
                self._write(k, command.get(k, [0.0] * n), n)

    def do_step(self, current_time, step_size):
        self.time = current_time + step_size
        return True

    def to_xml(self, model_options=None):
        # pythonfmu lists the outputs but not the initial unknowns FMI 2.0 requires for calculated outputs
        from xml.etree.ElementTree import SubElement

        root = super().to_xml(model_options) if model_options is not None else super().to_xml()
        variables = list(root.find("ModelVariables"))
        outputs = [str(i) for i, v in enumerate(variables, start=1) if v.get("causality") == "output"]
        structure = root.find("ModelStructure")
        if structure.find("InitialUnknowns") is None:
            node = SubElement(structure, "InitialUnknowns")
            for index in outputs:
                SubElement(node, "Unknown", index=index)
        return root
'''


def _ports(component, num_rotors):
    """``[(name, causality, start)]`` of rotorfmu's FMU of ``component`` (Real inputs and outputs; the wind's
    ``lead_time``), rotor ports cut to ``num_rotors``."""
    from ..cosim.fmu import load_model_description
    from .system import fmu_paths

    md = load_model_description(fmu_paths([component])[component])[1]
    out = []
    for v in md.modelVariables:
        if v.type != "Real" or v.causality not in ("input", "output") and v.name != "lead_time":
            continue
        base, _, index = v.name.partition("[")
        if base in ("cmd_motor_speeds", "cmd_motor_thrusts") and int(index.rstrip("]")) > num_rotors:
            continue
        start = float(v.start) if v.start is not None else 0.0
        out.append((v.name, v.causality, start))
    return out


def export_component(obj, component, out_dir=".", num_rotors=4, name=None):
    """Build ``<out_dir>/<name>.fmu`` wrapping ``obj`` as rotorfmu's ``component``; returns its path.

    Parameters
    ----------
    obj : object
        A trajectory (``update(t)``), controller (``update(t, state, flat_output)``) or
        wind (``update(t, position)``), picklable, its class in a module file.
    component : {"trajectory", "controller", "wind"}
    out_dir : str or Path
    num_rotors : int
        The controller's motor command ports.
    name : str, optional
        Model identifier (default the object's class name).

    Raises
    ------
    UserError
        For an unknown component, an object without the template's method, a class
        defined in ``__main__``, or an object that does not pickle.
    """
    from pythonfmu.builder import FmuBuilder

    if component not in TEMPLATES:
        raise UserError(f"export_component: component {component!r}; expected one of {', '.join(TEMPLATES)}")
    if not callable(getattr(obj, "update", None)):
        raise UserError(f"export_component: {type(obj).__name__} has no method {TEMPLATES[component]}")
    cls = type(obj)
    source = inspect.getsourcefile(cls)
    if cls.__module__ == "__main__" or source is None:
        raise UserError(
            f"export_component: class {cls.__name__} is defined in __main__; put it in a module file "
            "so the FMU can import it"
        )
    name = name or cls.__name__
    if not name.isidentifier():
        raise UserError(f"export_component: name {name!r} is not a Python identifier")
    with tempfile.TemporaryDirectory(prefix="rotorfmu_export_") as tmp:
        tmp = Path(tmp)
        try:
            (tmp / "component.pickle").write_bytes(pickle.dumps(obj))
        except (pickle.PicklingError, TypeError, AttributeError) as error:
            raise UserError(f"export_component: {cls.__name__} does not pickle ({error})") from None
        module_file = tmp / Path(source).name
        shutil.copy(source, module_file)
        script = tmp / f"{name.lower()}_fmu.py"
        script.write_text(
            _SLAVE.format(
                component=component,
                cls=f"{cls.__module__}.{cls.__name__}",
                name=name,
                ports=_ports(component, int(num_rotors)),
                num_rotors=int(num_rotors),
            )
        )
        Path(out_dir).mkdir(parents=True, exist_ok=True)
        path = FmuBuilder.build_FMU(script, dest=out_dir, project_files=[module_file, tmp / "component.pickle"])
    return Path(path)


__all__ = ["export_component"]
