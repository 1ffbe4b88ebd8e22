"""The wiring: one set of rules over port groups, expanded against the FMUs' own ports.

A :class:`Rule` connects a group of ports of one component to the same-named (or
renamed) ports of another. It applies when both components are in the system and its
``when`` / ``unless`` flags hold; the flags of a system are the names of its components
plus its options (e.g. ``mocap_feedback``). The elements come from the FMUs
(:class:`rotorfmu.systems.ports.Ports`), per-rotor vectors cut to the rotor count, or,
with ``unused_slots``, every slot both FMUs have: the unused slots' inputs then read the
source's unused slots, which every rotorfmu FMU holds at 0, so no input of the system is
left unconnected (container tools report unconnected inputs as errors).
"""

from dataclasses import dataclass

from ..errors import UserError

SENSORS = "<each sensor>"


@dataclass(frozen=True)
class Rule:
    """Connect ``source.<source_name>`` to ``target.<target_name>`` for each base name of ``group``.

    ``source_name`` and ``target_name`` are format strings of the group's base name
    (``"flat_{}"``; a string without ``{}`` renames). ``target`` :data:`SENSORS` means
    every sensor of the system. ``optional`` (implied for sensors) connects only the
    ports the target FMU has as inputs, and the source as outputs.
    """

    source: str
    target: str
    group: tuple
    source_name: str = "{}"
    target_name: str = "{}"
    when: tuple = ()
    unless: tuple = ()
    optional: bool = False

    def applies(self, flags):
        """True if every ``when`` flag and no ``unless`` flag is set."""
        return all(f in flags for f in self.when) and not any(f in flags for f in self.unless)


def connect(rules, ports, flags=(), num_rotors=None, sensors=(), unused_slots=False):
    """The connections of a system as ``(source, output, target, input)`` tuples, in rule order.

    Parameters
    ----------
    rules : sequence of Rule
    ports : dict
        ``{component name: Ports}`` of the system's components.
    flags : iterable of str
        The system's options; the component names are added.
    num_rotors : int, optional
        Per-rotor vectors use elements 1..num_rotors.
    sensors : iterable of str
        The components a :data:`SENSORS` rule targets.
    unused_slots : bool
        Also connect the per-rotor slots above ``num_rotors`` where source and target
        have the same slots (an FMU with fewer, e.g. an exported user controller, keeps
        ``num_rotors``).

    Raises
    ------
    UserError
        If a rule that is not optional names a port an FMU lacks, or an input is
        connected twice.
    """
    flags = set(flags) | set(ports)
    links, taken = [], {}
    for rule in rules:
        if rule.source not in ports or not rule.applies(flags):
            continue
        targets = [s for s in sensors if s in ports] if rule.target == SENSORS else [rule.target]
        for target in targets:
            if target not in ports:
                continue
            optional = rule.optional or rule.target == SENSORS
            for base in rule.group:
                out_base, in_base = rule.source_name.format(base), rule.target_name.format(base)
                src, dst = ports[rule.source], ports[target]
                if optional and not (src.has(out_base, "output") and dst.has(in_base, "input")):
                    continue
                try:
                    outs, ins = src.elements(out_base, num_rotors), dst.elements(in_base, num_rotors)
                    if unused_slots:
                        every_out, every_in = src.elements(out_base), dst.elements(in_base)
                        if len(every_out) == len(every_in) > len(outs):
                            outs, ins = every_out, every_in
                except KeyError as error:
                    raise UserError(f"wiring {rule.source} -> {target} ({base}): {error.args[0]}") from None
                if len(outs) != len(ins):
                    raise UserError(
                        f"wiring {rule.source}.{out_base} ({len(outs)}) -> {target}.{in_base} "
                        f"({len(ins)}): the sizes differ"
                    )
                for o, i in zip(outs, ins):
                    if (target, i) in taken:
                        raise UserError(
                            f"{target}.{i} is connected twice: from {taken[target, i]} and {rule.source}.{o}"
                        )
                    taken[target, i] = f"{rule.source}.{o}"
                    links.append((rule.source, o, target, i))
    return links
