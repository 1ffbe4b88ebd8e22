"""The variable table of a twin as casadi symbols, and C from casadi Functions.

Every generated function takes the FMU's whole value array ``v`` (one double per value
reference, as the C runtime keeps it) as its first argument, so the model file passes
``inst->v`` as it is; :class:`Values` reads a variable or a vector out of that symbol
by name, as ``TableSlave.value`` reads the Python list.
"""

import casadi as ca

CODEGEN_OPTIONS = {
    "main": False,
    "with_header": True,
    "casadi_real": "double",
    "casadi_int": "int",
    "with_export": False,
    "mex": False,
    "verbose": False,
}


class Values:
    """The symbol ``v`` of all the values of ``table``, addressed by name.

    Parameters
    ----------
    table : rotorfmu.fmu_runtime.Table
    """

    def __init__(self, table):
        self.table = table
        self.symbol = ca.SX.sym("v", len(table.variables))
        self.elements = [self.symbol[i] for i in range(len(table.variables))]

    def __call__(self, name):
        """A scalar's symbol, or the list of a vector's element symbols (base name)."""
        slot = self.table.slots[name]
        return self.elements[slot]

    def vr(self, name):
        """The value reference of a scalar, or the first of a vector."""
        slot = self.table.slots[name]
        return slot if isinstance(slot, int) else slot.start


def function(name, inputs, outputs, input_names, output_names):
    """A casadi Function of SX expressions, outputs densified (``0`` becomes a stored zero)."""
    outputs = [ca.densify(ca.vertcat(*o)) if isinstance(o, (list, tuple)) else ca.densify(o) for o in outputs]
    inputs = [ca.vertcat(*i) if isinstance(i, (list, tuple)) else i for i in inputs]
    return ca.Function(name, inputs, outputs, input_names, output_names)


def generate(functions, folder, basename):
    """Write ``<basename>.c`` and ``<basename>.h`` with ``functions`` into ``folder``.

    Returns
    -------
    (int, int)
        The largest integer and real work sizes the functions need (``sz_iw``, ``sz_w``),
        and the largest argument and result counts, as ``(iw, w, arg, res)``.
    """
    generator = ca.CodeGenerator(f"{basename}.c", CODEGEN_OPTIONS)
    for f in functions:
        generator.add(f)
    generator.generate(str(folder) + "/")
    return (
        max(f.sz_iw() for f in functions),
        max(f.sz_w() for f in functions),
        max(f.sz_arg() for f in functions),
        max(f.sz_res() for f in functions),
    )


def block(V, assignments):
    """The values of a contiguous run of the table's variables, as one list of expressions.

    ``assignments`` maps base names to their new expressions (a list for a vector; a
    shorter list fills the first elements). The run spans the lowest to the highest
    value reference named; elements not assigned keep their start value.

    Returns
    -------
    (int, list)
        The first value reference and the expressions, in value-reference order.
    """
    table = V.table
    slots = {}
    for base, expressions in assignments.items():
        slot = table.slots[base]
        first = slot if isinstance(slot, int) else slot.start
        expressions = expressions if isinstance(expressions, (list, tuple)) else [expressions]
        for k, e in enumerate(expressions):
            slots[first + k] = e
    first, last = min(slots), max(slots)
    return first, [slots.get(vr, table.variables[vr].start) for vr in range(first, last + 1)]
