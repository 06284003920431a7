"""The checkout's tools (``tools/*.py``), imported by their path: they write the checkout's files
and are not part of the package."""

import importlib.util
from pathlib import Path

TOOLS = Path(__file__).parents[1] / "tools"


def tool(name: str):
    """``tools/NAME.py`` as a module."""
    spec = importlib.util.spec_from_file_location(f"tools_{name}", TOOLS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
