"""planners' modules import each other without a cycle and take no private name from another."""

import ast
import pathlib

PLANNERS = pathlib.Path(__file__).resolve().parents[1] / "planners"
MODULES = {p.stem for p in PLANNERS.glob("*.py")}


def _imports(module: str):
    """``(imported module, names or None, enclosing function)`` of every import of a
    planners module in ``module``, those inside functions included."""
    tree = ast.parse((PLANNERS / f"{module}.py").read_text())
    out = []

    def visit(node, func):
        for child in ast.iter_child_nodes(node):
            inner = child.name if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)) else func
            if isinstance(child, ast.ImportFrom):
                if child.level == 1 and child.module:
                    out.append((child.module.split(".")[0], [a.name for a in child.names], func))
                elif child.level == 1:  # from . import x
                    out.extend((a.name, None, func) for a in child.names)
                elif child.module and child.module.startswith("planners."):
                    out.append((child.module.split(".")[1], [a.name for a in child.names], func))
                elif child.module == "planners":
                    out.extend((a.name, None, func) for a in child.names if a.name in MODULES)
            elif isinstance(child, ast.Import):
                out.extend((a.name.split(".")[1], None, func) for a in child.names if a.name.startswith("planners."))
            visit(child, inner)

    visit(tree, None)
    return [(m, names, func) for m, names, func in out if m in MODULES and m != module], tree


def _graph():
    graph = {m: set() for m in MODULES}
    for m in MODULES:
        for target, _, _ in _imports(m)[0]:
            graph[m].add(target)
    return graph


def _cycle(graph):
    """One cycle of ``graph`` as a list of modules, or None."""
    state = {}

    def walk(m, trail):
        state[m] = "open"
        for n in sorted(graph[m]):
            if state.get(n) == "open":
                return trail[trail.index(n) :] + [n]
            if n not in state:
                found = walk(n, trail + [n])
                if found:
                    return found
        state[m] = "done"
        return None

    for m in sorted(graph):
        if m not in state:
            found = walk(m, [m])
            if found:
                return found
    return None


def test_no_import_cycle_among_planners_modules():
    assert _cycle(_graph()) is None
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]  # the search finds one


def test_no_module_takes_a_private_name_from_another():
    private = []
    for m in sorted(MODULES):
        imports, tree = _imports(m)
        modules = set()  # local names bound to planners modules (from . import batch)
        for target, names, _ in imports:
            if names is None:
                modules.add(target)
            else:
                private += [f"{m}: from {target} import {n}" for n in names if n.startswith("_")]
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in modules:
                if node.attr.startswith("_"):
                    private.append(f"{m}: {node.value.id}.{node.attr}")
    assert private == []
