"""A RotorPy-style estimator (``step(state, control, imu, mocap)``) run during the flight, in the master.

RotorPy's ``simulate`` calls the estimator once per point, in this order:

- t_0: the controller's ``update`` (command u_0), the IMU (imu_0), then
  ``step(state_0, u_0, imu_0, mocap_0)``;
- t_k, k >= 1: ``step(state_k, u_k-1, imu_k-1, mocap_k)`` *before* the controller's
  ``update`` at t_k, so a controller holding the estimator object reads the estimate of
  t_k when it computes u_k.

Two in-process components of the master (:mod:`rotorfmu.cosim.inprocess`) share one
:class:`OnlineEstimator` and reproduce that timing on the master's Gauss-Seidel visits:

``estimator`` (visited after ``wind`` and ``mocap``, before ``controller``)
    inputs: the recorded state (vehicle x, v, w, q, the wind, the rotor speeds) and the
    mocap measurement. At t_k, k >= 1, it calls ``step`` with the command and the IMU
    sample the other component latched at t_k-1.
``estimator_inputs`` (visited last)
    inputs: the controller's commands and the IMU measurement. When it steps from t_k it
    latches them for t_k+1; from t_0 it first makes the call of t_0.

Neither has outputs (nothing an estimate could be wired to exists in RotorPy's loop);
the dicts ``step`` returns are stacked as RotorPy's ``merge_dicts`` stacks them. The
estimator sees exactly the samples the results dict records (the same columns), so the
estimates equal those of :meth:`rotorfmu.estimators.StepEstimator.replay` over the
recorded flight, bit for bit; the components read only what the flight produces, so the
flight itself is unchanged.
"""

from pathlib import Path

import numpy as np
from fmpy.model_description import CoSimulation, ModelDescription, ScalarVariable

from ..cosim.inprocess import InProcessComponent
from ..cosim.system import ComponentInfo, Link
from ..systems.quadrotor import command_sizes, recorded

BEFORE, AFTER = "estimator", "estimator_inputs"
GROUPS = {BEFORE: ("state", "mocap_measurements"), AFTER: ("control", "imu_measurements")}
MOCAP_ORDER = ("x", "q", "v", "w")  # RotorPy's key order of a mocap measurement


def stack(outputs):
    """``{key: (N, ...) array}`` from the N dicts ``step`` returned (RotorPy's ``merge_dicts``)."""
    return {key: np.array([o[key] for o in outputs]) for key in outputs[0]} if outputs else {}


def _description(name, inputs):
    md = ModelDescription()
    md.fmiVersion = "2.0"
    md.modelName = name
    md.guid = f"rotorfmu-inprocess-{name}"
    md.coSimulation = CoSimulation(modelIdentifier=name)
    for vr, input_name in enumerate(inputs):
        md.modelVariables.append(
            ScalarVariable(name=input_name, valueReference=vr, type="Real", causality="input", variability="continuous")
        )
    return md


def _columns(layout, groups):
    """``{group: {key: [(component, variable)]}}`` of the recorded columns of ``groups``."""
    result = {group: {} for group in groups}
    for (group, key), names in recorded(layout):
        if group in result:
            result[group][key] = [tuple(name.split(".", 1)) for name in names]
    return result


class _Part(InProcessComponent):
    """One of the two components: its inputs are recorded columns, sampled as RotorPy's dicts."""

    def __init__(self, name, columns, runner):
        self.columns = columns
        self.input_names = {
            (group, key): [f"{group}.{key}[{j + 1}]" for j in range(len(sources))]
            for group, keys in columns.items()
            for key, sources in keys.items()
        }
        super().__init__(_description(name, [n for names in self.input_names.values() for n in names]))
        self.runner = runner

    def sample(self, group):
        """The current inputs of ``group`` as the dict RotorPy's loop would pass (one recorded row)."""
        out = {}
        for key in self.columns[group]:
            values = [self.get(n) for n in self.input_names[(group, key)]]
            out[key] = np.array(values[0] if len(values) == 1 else values)
        return out

    def initialize(self, start_time):
        self.start = start_time


class _Before(_Part):
    def set_values(self, type_, vrs, values):
        super().set_values(type_, vrs, values)
        if self.time is None:  # before initialisation
            return
        state, mocap = self.sample("state"), self.sample("mocap_measurements")
        mocap = {key: mocap[key] for key in MOCAP_ORDER if key in mocap}
        if self.time == self.start:  # t_0: the call waits for the command and the IMU sample
            self.runner.first = (state, mocap)
        elif self.time != self.runner.stepped_at:
            self.runner.call(self.time, state, *self.runner.latched, mocap)


class _After(_Part):
    def control_sample(self):
        return self.runner.control(self.sample("control"))

    def do_step(self, t, h):
        control, imu = self.control_sample(), self.sample("imu_measurements")
        if self.runner.stepped_at is None:
            self.runner.call_first(control, imu)
        self.runner.latched = (control, imu)
        super().do_step(t, h)


class OnlineEstimator:
    """``obj.step`` called during a run on RotorPy's schedule; :meth:`components` host it in the master.

    Parameters
    ----------
    obj : object
        Has RotorPy's ``step(ground_truth_state, controller_command, imu_measurement,
        mocap_measurement)`` returning a dict of arrays.
    layout : rotorfmu.systems.quadrotor.Layout
        The system's layout (which columns the results dict records).
    control_keys : callable, optional
        Returns the command keys to pass (those a user-written controller returned), or
        None for all of them.
    """

    def __init__(self, obj, layout, control_keys=None):
        self.obj = obj
        self.layout = layout
        self.control_keys = control_keys or (lambda: None)
        self.outputs = []
        self.first = None
        self.latched = None
        self.stepped_at = None
        self.parts = {
            name: cls(name, _columns(layout, GROUPS[name]), self) for name, cls in ((BEFORE, _Before), (AFTER, _After))
        }

    def control(self, commands):
        """RotorPy's ``results['control']`` row: absent commands NaN, only a user controller's own keys."""
        for base, size in command_sizes(self.layout.num_rotors).items():
            commands.setdefault(base, np.array(np.nan) if size == 1 else np.full(size, np.nan))
        keys = self.control_keys()
        return commands if keys is None else {k: v for k, v in commands.items() if k in keys}

    def call(self, t, state, control, imu, mocap):
        """``obj.step(state, control, imu, mocap)``, its dict kept (once per point)."""
        self.outputs.append(self.obj.step(state, control, imu, mocap))
        self.stepped_at = t

    def call_first(self, control, imu):
        """The call of t_0, once the command and the IMU sample of t_0 exist."""
        state, mocap = self.first
        self.call(self.parts[BEFORE].start, state, control, imu, mocap)

    def finish(self):
        """After the run: the call of t_0 if the run ended at t_0 (no step was taken)."""
        if self.stepped_at is None and self.first is not None:
            after = self.parts[AFTER]
            self.call_first(after.control_sample(), after.sample("imu_measurements"))

    def state_estimate(self, n_points):
        """The stacked estimates of the first ``n_points`` points, or None if fewer were made."""
        self.finish()
        if len(self.outputs) < n_points:
            return None
        return stack(self.outputs[:n_points])

    def system(self, system):
        """``system`` with the two components, their connections and RotorPy's visiting order."""
        infos = {}
        for name, part in self.parts.items():
            md = part.model_description
            infos[name] = ComponentInfo(
                name, Path(f"<in-process {name}>"), None, md, {v.name: v for v in md.modelVariables}, {}
            )
        by_name = {c.name: c for c in system.components}
        links = list(system.links)
        for name, part in self.parts.items():
            for (group, key), inputs in part.input_names.items():
                for (component, variable), input_name in zip(part.columns[group][key], inputs):
                    source = by_name[component]
                    links.append(
                        Link(source, source.variables[variable], infos[name], infos[name].variables[input_name])
                    )
        components = list(system.components) + list(infos.values())
        order = visiting_order(system.order, components, links)
        return type(system)(
            system.path,
            system.structure,
            components,
            links,
            system.start_time,
            system.stop_time,
            system.step_size,
            order,
        )

    def components(self):
        """``{name: in-process component}`` for ``Master(components=...)``."""
        return dict(self.parts)


def visiting_order(order, components, links):
    """The Gauss-Seidel order with ``estimator`` before ``controller`` and ``estimator_inputs`` last.

    Each component still follows every component whose feedthrough outputs it reads,
    and a component visited before one it reads reads only state outputs (no declared
    dependencies), which the master reads right after the step. If no such order puts
    ``estimator`` before ``controller``, it goes just before ``estimator_inputs``: the
    estimates are the same, a controller holding the estimator reads the previous one.
    """
    by_name = {c.name: c for c in components}
    before = {name: set() for name in by_name}
    for link in links:
        if link.source is not link.target and link.source.feedthrough.get(link.output.name):
            before[link.target.name].add(link.source.name)
    before[AFTER] |= set(by_name) - {AFTER}
    base = [name for name in order if name in by_name and name not in (BEFORE, AFTER)]
    if "controller" in base:
        constrained = {**before, "controller": before["controller"] | {BEFORE}}
        preference = base[: base.index("controller")] + [BEFORE] + base[base.index("controller") :] + [AFTER]
        found = _sorted(preference, constrained)
        if found is not None and _reads_ahead_are_states(found, links):
            return found
    return _sorted(base + [BEFORE, AFTER], before)


def _sorted(preference, before):
    """Kahn's topological order, taking the first ready name of ``preference`` each time; None on a cycle."""
    done, order = set(), []
    while len(order) < len(preference):
        ready = next((n for n in preference if n not in done and before[n] <= done), None)
        if ready is None:
            return None
        done.add(ready)
        order.append(ready)
    return order


def _reads_ahead_are_states(order, links):
    position = {name: i for i, name in enumerate(order)}
    return all(
        not link.source.feedthrough.get(link.output.name)
        for link in links
        if position[link.target.name] <= position[link.source.name]
    )


__all__ = ["OnlineEstimator", "stack", "visiting_order"]
