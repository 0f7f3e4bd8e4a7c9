"""The function of a Python controller, named ``"package.module:function"`` in the scenario
(``controller.function``); see ``python_controller.py``."""

from __future__ import annotations

import importlib
from collections.abc import Callable


def load_function(spec: str) -> Callable:
    """The function named ``"package.module:function"``; ValueError naming the problem otherwise."""
    module_name, _, name = str(spec).partition(":")
    if not module_name or not name:
        raise ValueError(f"controller.function = {spec!r}: expected \"module:function\" (e.g. "
                         "\"mycontrollers.qf:step\")")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise ValueError(f"controller.function = {spec!r}: cannot import {module_name!r} ({exc}); put the module "
                         "on PYTHONPATH") from None
    function = getattr(module, name, None)
    if not callable(function):
        raise ValueError(f"controller.function = {spec!r}: {module_name!r} has no function {name!r}")
    return function
