"""The package's import graph: layers run one way and no module imports itself back.

The layer contract lives in pyproject.toml ([tool.importlinter]) and is checked here and by
`lint-imports` in .ci/run; this test also refuses cycles inside a layer, which a layers
contract does not see (e.g. two modules of ``stickslip.studies`` importing each other).
"""

import grimp
import pytest
from importlinter.cli import lint_imports


@pytest.fixture(scope="module")
def graph():
    return grimp.build_graph("stickslip", include_external_packages=False)


def test_layer_contract_is_kept():
    assert lint_imports(config_filename="pyproject.toml", no_cache=True) == 0


def test_no_import_cycle(graph):
    cycles = []
    for module in sorted(graph.modules):
        if module == "stickslip":  # the public namespace re-exports from every layer
            continue
        for imported in graph.find_modules_directly_imported_by(module):
            if imported == "stickslip":
                cycles.append((module, "stickslip"))
                continue
            if graph.find_shortest_chain(importer=imported, imported=module):
                cycles.append((module, imported))
    assert not cycles, f"import cycles between modules: {cycles}"


def test_a_cycle_would_be_found():
    """The cycle check itself works: a graph with a two-module cycle is caught."""
    g = grimp.ImportGraph()
    g.add_import(importer="pkg.a", imported="pkg.b")
    g.add_import(importer="pkg.b", imported="pkg.a")
    assert g.find_shortest_chain(importer="pkg.b", imported="pkg.a") == ("pkg.b", "pkg.a")
