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
resources. The host needs numpy and whatever that module imports: the FMU records the
exporting environment's site folders (a venv's ``site-packages``,
``resources/rotorfmu_site.txt``) and adds them when it starts in a Python of the same
version, so a package installed only in the venv that exported it is found in a C host
too (whose gate starts the base interpreter). A package on ``PYTHONPATH`` alone is not
recorded; a host Python of another version sees only its own packages.

The FMU is made as rotorfmu's own FMUs are (:func:`rotorfmu.build.build_script`): a
:class:`~rotorfmu.fmu_runtime.TableSlave` behind the status gate. So a C or C++ host
(Ecos, a plain C importer) needs no ``LD_PRELOAD`` (the gate loads the Python that exported it,
``resources/rotorfmu_python.txt``; ``ROTORFMU_LIBPYTHON`` overrides it), the object's
exceptions reach the host's logger as fmi2Error with logging off, bad steps are refused
with fmi2Error, and FMU states (the object pickled in them) can be got, set and serialised.
"""

import inspect
import pickle
import shutil
import tempfile
from pathlib import Path

from .. import build
from ..errors import UserError
from .user_components import TEMPLATES

_SLAVE = '''"""FMU wrapping a user-written RotorPy {component} ({cls}), made by rotorfmu.frontend.export_component."""

import base64
import os
import pickle
import sys

from rotorfmu_fmu_runtime import INPUT, OUTPUT, PARAMETER, TableSlave, real

PORTS = {ports!r}
COMPONENT = {component!r}
NUM_ROTORS = {num_rotors!r}
CAUSALITY = {{"input": INPUT, "output": OUTPUT, "parameter": PARAMETER}}
INPUTS = tuple(name for name, causality, _, _, _ in PORTS if causality == "input")


def _add_exporters_packages(resources):
    # A C host's gate starts the base interpreter, not the venv that exported this FMU:
    # add that environment's site folders (after the host's own, .pth files honoured),
    # if this Python is of the exporter's version (a venv's packages fit no other).
    import site

    with open(os.path.join(resources, {site_record!r}), encoding="utf-8") as f:
        record = [line.rstrip("\\n").partition("=") for line in f if not line.startswith("#")]
    if any(k == "version" and v != "%d.%d" % sys.version_info[:2] for k, _, v in record):
        return
    for key, _, folder in record:
        if key == "site" and folder not in sys.path and os.path.isdir(folder):
            site.addsitedir(folder)


class {name}(TableSlave):
    description = "User-written RotorPy {component}: {cls}"
    VARIABLES = tuple(
        real(name, CAUSALITY[causality], description, unit, start=start,
             depends=INPUTS if causality == "output" else ())
        for name, causality, start, unit, description in PORTS
    )

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        if self.resources not in sys.path:
            sys.path.insert(0, self.resources)
        _add_exporters_packages(self.resources)
        with open(os.path.join(self.resources, "component.pickle"), "rb") as f:
            self.obj = pickle.load(f)
        self.key, self.first = None, True
        self.vr = {{v.name: vr for vr, v in enumerate(self.table().variables)}}

    def _value(self, name):
        return self.values[self.vr[name]]

    def _vector(self, name, n):
        return [self._value("%s[%d]" % (name, i)) for i in range(1, n + 1)]

    def _write(self, name, value, n):
        flat = [float(v) for v in (value if hasattr(value, "__len__") else [value])]
        flat = [float(c) for v in flat for c in (v if hasattr(v, "__len__") else [v])]
        if name in self.vr:
            self.values[self.vr[name]] = flat[0]
        else:
            for i in range(n):
                self.values[self.vr["%s[%d]" % (name, i + 1)]] = flat[i]

    def start(self):
        self._outputs()

    def step(self, t, h):
        if not INPUTS:  # a trajectory's outputs change with time alone
            self.time = t + h
            self._outputs()

    def update_outputs(self):
        self._outputs()

    def _outputs(self):
        # the object is called once per communication point and set of inputs, as in process
        t = self.time
        key = (t,) + tuple(self._value(n) for n in INPUTS)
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
            lead = self._value("lead_time") if "lead_time" in self.vr else 0.0
            if self.first and lead > 0:
                self.obj.update(t, x)
            self.first = False
            self._write("wind", self.obj.update(t + lead, x), 3)
        else:
            import numpy as np

            state = {{k: np.array(self._vector(k, n)) for k, n in (("x", 3), ("v", 3), ("q", 4), ("w", 3))}}
            flat = {{k: np.array(self._vector("flat_" + k, 3)) for k in ("x", "x_dot", "x_ddot", "x_dddot",
                                                                       "x_ddddot")
                    if "flat_%s[1]" % k in self.vr}}
            flat.update({{k: self._value("flat_" + k) for k in ("yaw", "yaw_dot", "yaw_ddot")
                         if "flat_" + k in self.vr}})
            command = self.obj.update(t, state, flat)
            for k, n in (("cmd_motor_speeds", NUM_ROTORS), ("cmd_motor_thrusts", NUM_ROTORS), ("cmd_thrust", 1),
                         ("cmd_moment", 3), ("cmd_q", 4), ("cmd_w", 3), ("cmd_v", 3), ("cmd_acc", 3)):
                self._write(k, command.get(k, [0.0] * n), n)

    def internal_state(self):
        # the object itself (it may integrate, count or draw noise), pickled
        return {{"object": base64.b64encode(pickle.dumps(self.obj)).decode("ascii"),
                "key": None if self.key is None else list(self.key), "first": self.first}}

    def restore_internal_state(self, data):
        self.obj = pickle.loads(base64.b64decode(data["object"]))
        self.key = None if data["key"] is None else tuple(data["key"])
        self.first = data["first"]
'''


SITE_RECORD = "rotorfmu_site.txt"


def site_record():
    """The text of the FMU's ``resources/rotorfmu_site.txt``: this environment's site folders.

    ``site.getsitepackages()`` (a venv's own ``site-packages`` first, then those it sees)
    and the user site if enabled, with the Python version they hold packages for. The
    exported FMU adds them when it starts in a Python of that version (the status gate
    starts the base interpreter, which would not see a venv's packages).

    Returns
    -------
    str
    """
    import site
    import sys

    folders = list(site.getsitepackages())
    if site.ENABLE_USER_SITE and site.getusersitepackages():
        folders.append(site.getusersitepackages())
    lines = [f"site={folder}" for folder in dict.fromkeys(folders)]
    return (
        "# The site folders of the Python that exported this FMU; added at start-up in a Python of this version.\n"
        f"version={sys.version_info[0]}.{sys.version_info[1]}\n" + "\n".join(lines) + "\n"
    )


def _ports(component, num_rotors):
    """``[(name, causality, start, unit, description)]`` of rotorfmu's FMU of ``component`` (Real inputs
    and outputs; the wind's ``lead_time``), rotor ports cut to ``num_rotors``."""
    from ..cosim.fmu import load_model_description
    from ..cosim.system import variable_unit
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
        out.append((v.name, v.causality, start, variable_unit(v), v.description or v.name))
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
                site_record=SITE_RECORD,
            )
        )
        (tmp / SITE_RECORD).write_text(site_record(), encoding="utf-8")
        files = [module_file, tmp / "component.pickle", tmp / SITE_RECORD]
        parts = [(f.name, f.read_bytes()) for f in files]
        return build.build_script(script, Path(out_dir) / f"{name}.fmu", name, files, parts)


__all__ = ["export_component", "site_record"]
