"""Two tiny pythonfmu FMUs for testing the master's plumbing, with known answers.

``ToyLag``: y' = (k u - y) / tau, integrated exactly over each step; output ``ydot``
depends on input ``u`` (direct feedthrough). A parameter ``fail_at`` >= 0 makes
``doStep`` log an error and fail once the step reaches that time; ``fail_status``
chooses fmi2Error (return False) or fmi2Fatal (raise). A Gaussian draw per step
(``noise_std``, seeded by ``seed``) makes the RNG part of the state.

``ToyIntegrator``: p' = a (exact for a held input), output ``d = b`` (feedthrough),
Integer output ``count`` of steps taken.

They are test fixtures, not models of the project: the plant FMUs are built by
``rotorfmu.build``.
"""

import shutil
import zipfile
from pathlib import Path

LAG_SOURCE = r"""
import json
import math
import random

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real
from pythonfmu.enums import Fmi2Status


class ToyLag(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.tau = 0.5
        self.k = 1.0
        self.y0 = 0.0
        self.fail_at = -1.0
        self.fail_status = 3
        self.noise_std = 0.0
        self.seed = 0
        self.u = 0.0
        self.y = 0.0
        self.steps = 0
        self._rng = random.Random(0)
        par = Fmi2Causality.parameter
        fixed = Fmi2Variability.fixed
        self.register_variable(Real("tau", causality=par, variability=fixed, description="time constant"))
        self.register_variable(Real("k", causality=par, variability=fixed, description="gain"))
        self.register_variable(Real("y0", causality=par, variability=fixed, description="initial y"))
        self.register_variable(Real("fail_at", causality=par, variability=fixed, description="fail from this time"))
        self.register_variable(Integer("fail_status", causality=par, variability=fixed, description="3 error, 4 fatal"))
        self.register_variable(Real("noise_std", causality=par, variability=fixed, description="noise"))
        self.register_variable(Integer("seed", causality=par, variability=fixed, description="RNG seed"))
        self.register_variable(Real("u", causality=Fmi2Causality.input, description="input"))
        self.register_variable(Real("y", causality=Fmi2Causality.output, description="state"))
        self.register_variable(Real("ydot", causality=Fmi2Causality.output, description="rate",
                                    getter=lambda: (self.k * self.u - self.y) / self.tau))

    def exit_initialization_mode(self):
        self.y = self.y0
        self._rng = random.Random(self.seed)

    def do_step(self, current_time, step_size):
        if self.fail_at >= 0 and current_time + step_size > self.fail_at + 1e-12:
            if self.fail_status == 4:
                raise RuntimeError(f"lag blew up at t={current_time:g}")
            self.log(f"lag diverged at t={current_time:g}", Fmi2Status.error)
            return False
        target = self.k * self.u
        self.y = target + (self.y - target) * math.exp(-step_size / self.tau)
        if self.noise_std > 0:
            self.y += self._rng.gauss(0.0, self.noise_std)
        self.steps += 1
        return True

    def _get_fmu_state(self):
        return {"y": self.y, "u": self.u, "steps": self.steps, "rng": json.dumps(self._rng.getstate())}

    def _set_fmu_state(self, state):
        self.y, self.u, self.steps = state["y"], state["u"], state["steps"]
        version, internal, gauss = json.loads(state["rng"])
        self._rng.setstate((version, tuple(internal), gauss))
"""

INTEGRATOR_SOURCE = r"""
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real


class ToyIntegrator(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.p0 = 0.0
        self.a = 0.0
        self.b = 0.0
        self.p = 0.0
        self.count = 0
        self.register_variable(Real("p0", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed,
                                    description="initial p"))
        self.register_variable(Real("a", causality=Fmi2Causality.input, description="rate"))
        self.register_variable(Real("b", causality=Fmi2Causality.input, description="pass-through"))
        self.register_variable(Real("p", causality=Fmi2Causality.output, description="integral"))
        self.register_variable(Real("d", causality=Fmi2Causality.output, description="b passed through",
                                    getter=lambda: self.b))
        self.register_variable(Integer("count", causality=Fmi2Causality.output,
                                       variability=Fmi2Variability.discrete, description="steps taken"))

    def exit_initialization_mode(self):
        self.p = self.p0

    def do_step(self, current_time, step_size):
        self.p += self.a * step_size
        self.count += 1
        return True

    def _get_fmu_state(self):
        return {"p": self.p, "a": self.a, "b": self.b, "count": self.count}

    def _set_fmu_state(self, state):
        self.p, self.a, self.b, self.count = state["p"], state["a"], state["b"], state["count"]
"""

TOYS = {
    "ToyLag": ("toy_lag_fmu.py", LAG_SOURCE, {"ydot": ["u"], "y": []}),
    "ToyIntegrator": ("toy_integrator_fmu.py", INTEGRATOR_SOURCE, {"p": [], "d": ["b"], "count": []}),
}

UNITS = {
    "tau": "s",
    "y0": "m",
    "fail_at": "s",
    "noise_std": "m",
    "u": "m",
    "y": "m",
    "ydot": "m/s",
    "p0": "m",
    "a": "m/s",
    "p": "m",
}  # b and d have no unit
BASE_UNITS = {"m": {"m": "1"}, "s": {"s": "1"}, "m/s": {"m": "1", "s": "-1"}}


def _patch_model_description(fmu, dependencies):
    """Make pythonfmu's XML valid and declare the outputs' dependencies."""
    from lxml import etree

    with zipfile.ZipFile(fmu) as z:
        entries = {name: z.read(name) for name in z.namelist()}
    root = etree.fromstring(entries["modelDescription.xml"])
    index = {}
    definitions = etree.Element("UnitDefinitions")
    for unit, exponents in BASE_UNITS.items():
        etree.SubElement(etree.SubElement(definitions, "Unit", name=unit), "BaseUnit", exponents)
    root.find("CoSimulation").addnext(definitions)
    for i, sv in enumerate(root.find("ModelVariables"), start=1):
        index[sv.get("name")] = i
        if sv[0].tag != "Real" and sv.get("variability") in (None, "continuous"):
            sv.set("variability", "discrete")
        if sv.get("name") in UNITS:
            sv[0].set("unit", UNITS[sv.get("name")])
        if sv.get("causality") == "output":
            sv.set("initial", "exact")
            if sv[0].get("start") is None:
                sv[0].set("start", "0")
    structure = root.find("ModelStructure")
    for child in list(structure):
        structure.remove(child)
    outputs = etree.SubElement(structure, "Outputs")
    for name, deps in dependencies.items():
        attrs = {"index": str(index[name]), "dependencies": " ".join(str(index[d]) for d in deps)}
        etree.SubElement(outputs, "Unknown", attrs)
    entries["modelDescription.xml"] = etree.tostring(root, xml_declaration=True, encoding="UTF-8")
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in entries.items():
            z.writestr(name, data)


def build_toy(name, dest):
    """Build the toy FMU ``name`` into folder ``dest``; return its path."""
    from pythonfmu.builder import FmuBuilder

    script, source, dependencies = TOYS[name]
    dest = Path(dest)
    work = dest / f"_{name}_src"
    work.mkdir(parents=True, exist_ok=True)
    (work / script).write_text(source)
    fmu = Path(
        FmuBuilder.build_FMU(
            work / script, dest=dest, needsExecutionTool=False, canGetAndSetFMUstate=True, canSerializeFMUstate=True
        )
    )
    shutil.rmtree(work)
    _patch_model_description(fmu, dependencies)
    return fmu
