"""Load a script of ``tools/`` as a module, for the tests of its ``main``.

The scripts are not a package (they are run as ``python tools/<name>.py``), so
the tests load them from their files.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

#: The repository's ``tools/`` folder.
TOOLS = Path(__file__).resolve().parents[1] / "tools"


def load_tool(name: str) -> ModuleType:
    """``tools/<name>.py`` loaded as a fresh module named ``name``."""
    path = TOOLS / f"{name}.py"
    assert path.is_file(), f"no tools/{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod
